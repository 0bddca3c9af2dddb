"""Session folders: manifest, laps and segments, reading back, export, damaged folders, disk full."""

from __future__ import annotations

import subprocess
import uuid
import warnings

import numpy as np
import pytest

from tuktuk_tui.acquire import events as ev
from tuktuk_tui.device import protocol as P
from tuktuk_tui.device.decoder import FrameDecoder, SampleBlock
from tuktuk_tui.errors import InputError
from tuktuk_tui.recording.folder import DiskFullError
from tuktuk_tui.recording.listing import list_sessions
from tuktuk_tui.recording.samples_csv import CSV_HEADER, read_samples_csv
from tuktuk_tui.recording.session import Session, SessionWarning

from tests.support import wait_until


def _bytes(n, start=0, seed=0):
    rng = np.random.default_rng(seed)
    counts = rng.integers(-3000, 3000, (n, 6)).astype(np.int16)
    seq = start + np.arange(n)
    return P.encode_sample_frames(seq, 1_000_000 + seq * 4000, counts, 3), counts


def _recorded(tmp_path, n=2500, name="laps"):
    data, counts = _bytes(n)
    s = Session.create(tmp_path, name, created="2026-01-05T10:00:00Z")
    dec = FrameDecoder()
    for i in range(0, len(data), 997):
        chunk = data[i : i + 997]
        s.write_raw(chunk)
        s.write_samples(dec.feed(chunk))
    return s, data, counts


def test_create_write_reopen_and_laps(tmp_path):
    s, data, counts = _recorded(tmp_path)
    assert s.path.name == "2026-01-05_tuk-tuk_laps"
    lap = s.start_lap(20, 1, t=2.0)
    with pytest.raises(InputError):
        s.start_lap(30, 1, t=2.5)
    s.mark_segment("straight 1", 2.0)
    s.mark_segment("left curve 1", 4.0)
    s.mark_segment("oops", 5.0)
    assert s.undo_last_mark()["name"] == "oops"
    s.end_lap(8.0)
    s.add_gap(3.0, 3.5, 125, "test")
    s.close()
    # No temp files left behind by the atomic writes.
    assert sorted(p.name for p in s.path.iterdir()) == ["manifest.json", "raw.bin", "samples.csv"]
    assert (s.path / "raw.bin").read_bytes() == data
    r = Session.open(s.path)
    assert r.manifest["status"] == "closed" and r.manifest["frames"] == len(counts)
    assert r.laps[0] == {"id": lap, "speed_kmh": 20.0, "run": 1, "distance_m": 700.0,
                         "t_start": 2.0, "t_end": 8.0,
                         "segments": [{"name": "straight 1", "t": 2.0},
                                      {"name": "left curve 1", "t": 4.0}]}
    assert r.gaps == [{"t_start": 3.0, "t_end": 3.5, "lost_frames": 125, "reason": "test"}]
    block = r.samples()
    scale = P.G0 * 2 / 32768
    np.testing.assert_allclose(block.seat, counts[:, :3] * scale, atol=6e-6)
    np.testing.assert_allclose(block.t, 1.0 + np.arange(len(counts)) * 0.004, atol=1e-6)
    # Re-decoding the raw log gives the same samples.
    again = r.redecode()
    assert np.array_equal(again.seq, block.seq)
    np.testing.assert_allclose(again.diff, block.diff, atol=6e-6)
    # Lap and segment selections.
    assert len(r.samples(lap=lap)) == 1500  # 2.0 <= t < 8.0 at 250 Hz
    seg = r.samples(lap=lap, segment="straight 1")
    assert len(seg) == 500 and seg.t[0] == pytest.approx(2.0) and seg.t[-1] < 4.0
    with pytest.raises(InputError, match="no segment"):
        r.samples(segment="nowhere")


def test_labels_editable_afterwards(tmp_path):
    s, _, _ = _recorded(tmp_path, n=500)
    lap = s.start_lap(20, 1, t=1.2)
    s.mark_segment("straight", 1.2)
    s.end_lap(2.5)
    s.close()
    r = Session.open(s.path)
    r.relabel_lap(lap, speed_kmh=30, run=2, segments=[{"name": "b", "t": 2.0},
                                                      {"name": "a", "t": 1.2}])
    r.rename_segment(lap, 0, "straight 1")
    r.update(notes="rain on lap 1")
    again = Session.open(s.path)
    assert again.laps[0]["speed_kmh"] == 30 and again.laps[0]["run"] == 2
    assert [m["name"] for m in again.laps[0]["segments"]] == ["straight 1", "b"]
    assert again.manifest["notes"] == "rain on lap 1"
    with pytest.raises(InputError):
        again.relabel_lap(lap, t_end=0.5)
    with pytest.raises(InputError, match="no lap 9"):
        again.relabel_lap(9, run=1)


def test_export_per_lap_and_segment(tmp_path):
    s, _, _ = _recorded(tmp_path)
    lap = s.start_lap(20, 1, t=2.0)
    s.mark_segment("straight 1", 2.0)
    s.mark_segment("left curve 1", 4.0)
    s.end_lap(6.0)
    s.close()
    r = Session.open(s.path)
    out = tmp_path / "seg.csv"
    assert r.export_csv(out, segment="left curve 1") == 500
    lines = out.read_text().splitlines()
    assert lines[0] == CSV_HEADER + ",lap,segment"
    assert lines[1].endswith(f",{lap},left curve 1")
    assert r.export_csv(tmp_path / "lap.csv", lap=lap) == 1000
    everything = (tmp_path / "all.csv")
    assert r.export_csv(everything) == 2500
    rows = everything.read_text().splitlines()[1:]
    assert rows[0].endswith(",,")  # before the lap: no labels
    assert sum(1 for row in rows if row.endswith(",straight 1")) == 500


def test_truncated_last_line_is_dropped_with_warning(tmp_path):
    s, _, counts = _recorded(tmp_path, n=300)
    s.close()
    csv = s.path / "samples.csv"
    text = csv.read_bytes()
    csv.write_bytes(text[:-7])  # cut inside the last row, as a kill mid-write would
    with pytest.warns(SessionWarning, match="truncated last line"):
        block = Session.open(s.path).samples()
    assert len(block) == 299


def test_garbled_row_skipped_with_warning(tmp_path):
    s, _, _ = _recorded(tmp_path, n=300)
    s.close()
    csv = s.path / "samples.csv"
    lines = csv.read_text().splitlines(keepends=True)
    lines[100] = "12,\x00garbage\n"
    csv.write_text("".join(lines))
    problems = []
    block = read_samples_csv(csv, problems)
    assert len(block) == 299 and "malformed" in problems[0]


def test_damaged_manifest_opens_partially_with_warning(tmp_path):
    s, _, _ = _recorded(tmp_path, n=300)
    s.close()
    (s.path / "manifest.json").write_text('{"format": "tuktuk-sess')
    with pytest.warns(SessionWarning, match="damaged"):
        r = Session.open(s.path)
    assert r.laps == [] and len(r.samples()) == 300
    (s.path / "manifest.json").unlink()
    with pytest.warns(SessionWarning, match="missing"):
        assert len(Session.open(s.path).samples()) == 300
    infos = list_sessions(tmp_path)
    assert infos and infos[0].status == "damaged" and infos[0].error


def test_missing_or_empty_folder_is_a_clear_error(tmp_path):
    with pytest.raises(InputError, match="no recording at"):
        Session.open(tmp_path / "nope")
    (tmp_path / "empty").mkdir()
    with pytest.raises(InputError, match="not a recording"):
        Session.open(tmp_path / "empty")


def test_csv_deleted_falls_back_to_raw(tmp_path):
    s, _, counts = _recorded(tmp_path, n=400)
    s.close()
    (s.path / "samples.csv").unlink()
    assert len(Session.open(s.path).samples()) == 400


def test_list_sessions_newest_first(tmp_path):
    for day, name in (("2026-01-05", "a"), ("2026-01-07", "b")):
        Session.create(tmp_path, name, created=f"{day}T08:00:00Z").close()
    names = [i.name for i in list_sessions(tmp_path)]
    assert names == ["b", "a"]
    assert list_sessions(tmp_path / "missing") == []


def _tmpfs(path, size="160k"):
    path.mkdir()
    done = subprocess.run(["mount", "-t", "tmpfs", "-o", f"size={size}", "tmpfs", str(path)],
                          capture_output=True, text=True)
    if done.returncode != 0:
        pytest.skip(f"cannot mount a tmpfs here (needs root): {done.stderr.strip()}")
    return path


def test_disk_full_is_clear_and_keeps_earlier_data(tmp_path):
    mnt = _tmpfs(tmp_path / f"small-{uuid.uuid4().hex[:6]}")
    try:
        s = Session.create(mnt, "full", created="2026-01-05T10:00:00Z")
        lap = s.start_lap(20, 1, t=1.0)
        dec = FrameDecoder()
        written = 0
        with pytest.raises(DiskFullError, match="disk full"):
            for k in range(1000):
                data, _ = _bytes(250, start=k * 250, seed=k)
                s.write_raw(data)
                s.write_samples(dec.feed(data))
                written += 250
        assert not s.recording
        assert written > 1000
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", SessionWarning)  # the last row may be cut
            r = Session.open(s.path)
            block = r.samples()
        assert r.laps[0]["id"] == lap  # the manifest kept its last good version
        # Everything before the failing chunk is there, in order, unchanged.
        assert len(block) >= written - 250
        assert np.array_equal(block.seq, np.arange(len(block)))
        # And the manifest cannot be replaced by a half-written one either.
        with pytest.raises(DiskFullError):
            big = "x" * 300_000
            r.update(notes=big)
        assert Session.open(s.path).laps[0]["id"] == lap
    finally:
        # lazy: a file the test still holds open must not keep the small disk mounted
        subprocess.run(["umount", "-l", str(mnt)], check=False)


def test_acquisition_reports_disk_full_and_keeps_streaming(tmp_path):
    from tuktuk_tui.acquire.reader import Acquisition
    from tuktuk_tui.device.link import SerialLink

    mnt = _tmpfs(tmp_path / f"small-{uuid.uuid4().hex[:6]}", size="120k")
    try:
        link = SerialLink("loop://", silence_s=30)
        events = []
        acq = Acquisition("loop://", link=link, on_event=events.append)
        session = Session.create(mnt, "full")
        acq.start_recording(session)
        acq.start()
        wait_until(lambda: link.is_open, timeout=15.0, what="the loop link to open")
        link.write(P.encode_config_frame(0, 0))
        k = 0
        while not any(isinstance(e, ev.DiskFull) for e in events) and k < 200:
            data, _ = _bytes(80, start=k * 80, seed=k)
            link.write(data)
            k += 1
            # Pace on the reader: the next chunk goes once this one is decoded (and written).
            wait_until(lambda: acq.ring.total >= k * 80, timeout=15.0, what=f"chunk {k} decoded")
        assert any(isinstance(e, ev.DiskFull) for e in events), [type(e).__name__ for e in events]
        assert acq.session is None  # recording stopped by itself
        before = acq.ring.total
        data, _ = _bytes(80, start=k * 80, seed=k)
        link.write(data)
        # the live view goes on
        wait_until(lambda: acq.ring.total >= before + 80, timeout=15.0, what="80 more samples")
        acq.stop()
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", SessionWarning)
            block = Session.open(session.path).samples()
        assert len(block) > 500 and np.all(np.diff(block.seq) == 1)
    finally:
        # lazy: a file the test still holds open must not keep the small disk mounted
        subprocess.run(["umount", "-l", str(mnt)], check=False)


def test_truncated_compressed_files_open_with_warning(tmp_path):
    import lzma

    s, data, counts = _recorded(tmp_path, n=3000)
    s.close()
    for name in ("samples.csv", "raw.bin"):
        packed = lzma.compress((s.path / name).read_bytes())
        (s.path / (name + ".xz")).write_bytes(packed[: len(packed) * 2 // 3])
        (s.path / name).unlink()
    with pytest.warns(SessionWarning, match="truncated"):
        r = Session.open(s.path)
        block = r.samples()
    assert 0 < len(block) < 3000 and np.all(np.diff(block.seq) == 1)
    (s.path / "samples.csv.xz").unlink()
    with pytest.warns(SessionWarning, match="raw.bin.xz is truncated"):
        raw = Session.open(s.path).samples()
    assert 0 < len(raw) < 3000 and np.array_equal(raw.counts, counts[: len(raw)])


def test_a_session_that_cannot_start_on_a_full_disk_leaves_no_folder(tmp_path):
    mnt = _tmpfs(tmp_path / f"small-{uuid.uuid4().hex[:6]}", size="64k")
    try:
        # Fill the disk to the last byte with someone else's file.
        with open(mnt / "filler", "wb", buffering=0) as fh:
            with pytest.raises(OSError):
                while True:
                    fh.write(b"\0" * 4096)
                    fh.flush()
        with pytest.raises(DiskFullError, match="nothing was recorded"):
            Session.create(mnt, "field", created="2026-01-05T10:00:00Z")
        assert sorted(p.name for p in mnt.iterdir()) == ["filler"]
        assert list_sessions(mnt) == []
    finally:
        # lazy: a file the test still holds open must not keep the small disk mounted
        subprocess.run(["umount", "-l", str(mnt)], check=False)


def test_every_public_name_of_session_is_its_home_object():
    import importlib

    from tuktuk_tui.recording import session

    homes = ("folder", "listing", "manifest_file", "samples_csv")
    for name in session.__all__:
        obj = getattr(session, name)
        home = next((h for h in homes
                     if name in importlib.import_module(f"tuktuk_tui.recording.{h}").__all__),
                    None)
        if name in ("Session", "SessionWarning"):
            assert home is None and obj.__module__ == session.__name__
        else:
            assert home is not None, f"{name} has no home module"
            assert getattr(importlib.import_module(f"tuktuk_tui.recording.{home}"), name) is obj


@pytest.mark.parametrize("module", ["folder", "samples_csv", "manifest_file", "listing"])
def test_docstring_examples_run(module):
    import doctest
    import importlib

    result = doctest.testmod(importlib.import_module(f"tuktuk_tui.recording.{module}"))
    assert result.attempted > 0 and result.failed == 0
