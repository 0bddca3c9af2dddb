"""Exported CSV keeps one field per label, whatever the user typed as a segment name."""

from __future__ import annotations

import numpy as np
import pytest

from tuktuk_tui.device.decoder import SampleBlock
from tuktuk_tui.recording.session import Session


@pytest.mark.parametrize("how", [{}, {"lap": 1}, {"segment": "curve, north\nside"}])
def test_segment_names_with_commas_and_newlines_stay_one_field(tmp_path, how):
    s = Session.create(tmp_path, "labels")
    n = 500
    seq = np.arange(n)
    s.write_samples(SampleBlock(seq=seq, t=seq * 0.004, seat=np.zeros((n, 3)),
                                diff=np.zeros((n, 3)), flags=np.full(n, 3, np.uint8)))
    s.start_lap(20, 1, t=0.0)
    s.mark_segment("straight", 0.0)
    s.mark_segment("curve, north\nside", 1.0)
    s.end_lap(2.0)
    s.close()
    out = tmp_path / "out.csv"
    rows = Session.open(s.path).export_csv(out, **how)
    import csv

    table = list(csv.reader(out.open(newline="")))
    assert len(table) == rows + 1 and rows > 0
    assert all(len(row) == 11 for row in table)
    # The name is kept whole (quoted), its line break as a space.
    assert any(row[-2:] == ["1", "curve, north side"] for row in table)


@pytest.mark.parametrize("name", ["samples.csv", "manifest.json", "raw.bin", "samples.csv.xz",
                                  "notes.txt"])
def test_export_never_overwrites_a_file_of_the_recording(tmp_path, name):
    from tuktuk_tui.errors import InputError

    s = Session.create(tmp_path, "own")
    n = 50
    seq = np.arange(n)
    s.write_samples(SampleBlock(seq=seq, t=seq * 0.004, seat=np.zeros((n, 3)),
                                diff=np.zeros((n, 3)), flags=np.full(n, 3, np.uint8)))
    s.close()
    (s.path / "notes.txt").write_text("driver: A\n")
    before = {p.name: p.read_bytes() for p in s.path.iterdir()}
    with pytest.raises(InputError, match="file of the recording"):
        Session.open(s.path).export_csv(s.path / name)
    assert {p.name: p.read_bytes() for p in s.path.iterdir()} == before
    assert len(Session.open(s.path).samples()) == n
    # Next to the data under a new name is fine.
    assert Session.open(s.path).export_csv(s.path / "lap-export.csv") == n


def test_export_never_overwrites_another_recordings_samples(tmp_path):
    from tuktuk_tui.errors import InputError

    a = Session.create(tmp_path, "a")
    b = Session.create(tmp_path, "b")
    for s in (a, b):
        s.write_samples(SampleBlock(seq=np.arange(5), t=np.arange(5) * 0.004,
                                    seat=np.zeros((5, 3)), diff=np.zeros((5, 3)),
                                    flags=np.full(5, 3, np.uint8)))
        s.close()
    before = (b.path / "samples.csv").read_bytes()
    with pytest.raises(InputError, match="file of the recording"):
        Session.open(a.path).export_csv(b.path / "samples.csv")
    assert (b.path / "samples.csv").read_bytes() == before
