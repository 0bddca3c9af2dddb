"""The road commands' reader (:func:`tuktuk_tui.recording.lap_signals.read_laps`): the rows of
the one loader, on the lap's own grid, without the loader's preparation (it would be computed
and discarded), times from the recording's first sample with the device clock as a label."""

from __future__ import annotations

import numpy as np
import pytest

from tuktuk_tui.errors import InputError
from tuktuk_tui.recording.lap_signals import read_laps
from tuktuk_tui.recording.loader import open_recording

G0 = 9.80665
DEVICE_T0 = 7.25


@pytest.fixture
def session(tmp_path, new_session):
    """20 s at 250 Hz from device t = 7.25 s, one lap from 2 s to 18 s after the first sample."""
    rng = np.random.default_rng(1)
    n = 5000
    t = DEVICE_T0 + np.arange(n) / 250.0
    seat = np.column_stack([rng.normal(0, 0.2, n), rng.normal(0, 0.2, n),
                            G0 + rng.normal(0, 0.4, n)])
    s = new_session(tmp_path, "laps", t, seat)
    s.start_lap(20.0, 1, DEVICE_T0 + 2.0)
    s.mark_segment("bump", DEVICE_T0 + 6.0)
    s.end_lap(DEVICE_T0 + 18.0)
    s.close()
    return s.path


def test_the_rows_without_the_preparation_are_still_checked(session, tmp_path, new_session):
    rec = open_recording(session, with_preparation=False)
    assert rec.prepared is None and rec.device_t0 == pytest.approx(DEVICE_T0)
    assert rec.source.t[0] == 0.0 and rec.laps[0].t_start == pytest.approx(2.0)
    bad = np.full((100, 3), [0.0, 0.0, G0])
    bad[50, 2] = 1e30  # beyond any full scale: damaged, refused before any grid is built
    path = new_session(tmp_path, "bad", np.arange(100) / 250.0, bad).path
    with pytest.raises(InputError, match="beyond the sensor"):
        open_recording(path, with_preparation=False)


def test_read_laps_does_not_run_the_loaders_preparation(session, monkeypatch):
    import analysis.preparation

    def refused(*args, **kwargs):
        raise AssertionError("read_laps ran prepare(), whose result it never uses")

    monkeypatch.setattr(analysis.preparation, "prepare", refused)
    (lap,) = read_laps(session, 1)
    assert lap.t0 == pytest.approx(2.0) and lap.record_t0 == pytest.approx(DEVICE_T0)
    assert lap.marks == (("bump", pytest.approx(6.0)),)
    assert any("device clock 7.250 s" in n for n in lap.notes)
