"""Doses per lap, per segment and per recording, and the shock events (analysis.shock_summary)."""

from __future__ import annotations

import doctest

import numpy as np
import pytest

import analysis.shock_summary
from analysis.errors import AnalysisInputError
from analysis.shock_summary import LapSignal, summarize_shocks
from analysis.shocks import multiple_shocks

FS = 250.0


def _lap(label: str, t0: float, bumps, seed: int) -> LapSignal:
    rng = np.random.default_rng(seed)
    z = 9.81 + rng.normal(0.0, 0.4, int(30 * FS))
    diff = 9.81 + rng.normal(0.0, 0.8, z.size)
    for at, size in bumps:
        i = int(at * FS)
        diff[i:i + 6] += 2 * size * np.sin(np.pi * np.arange(6) / 6)
        z[i + 8:i + 21] += size * np.sin(np.pi * np.arange(13) / 13)
    marks = (("straight 1", t0), ("left curve 1", t0 + 10.0), ("straight 2", t0 + 20.0))
    return LapSignal(label=label, seat_z=z, fs=FS, t0=t0, diff_z=diff, marks=marks)


def test_laps_segments_and_recording_add_up():
    laps = [_lap("lap 1", 0.0, [(5.0, 20.0), (15.0, 30.0)], 1),
            _lap("lap 2", 40.0, [(12.0, 25.0)], 2)]
    s = summarize_shocks(laps, exposure_h=4.0)
    assert [x.label for x in s.laps] == ["lap 1", "lap 2"]
    for lap, x in zip(laps, s.laps):
        alone = multiple_shocks(lap.seat_z, FS, exposure_h=4.0)
        assert x.dose.acceleration_dose == pytest.approx(alone.acceleration_dose, rel=1e-9)
    assert s.recording.measured_s == pytest.approx(60.0)
    assert s.recording.acceleration_dose == pytest.approx(
        (s.laps[0].dose.acceleration_dose ** 6 + s.laps[1].dose.acceleration_dose ** 6)
        ** (1 / 6), rel=1e-9)
    rows = {name: (d, count) for name, d, count in s.segments}
    assert rows["straight 1"][1] == 1 and rows["left curve 1"][1] == 2
    assert rows["straight 2"][1] == 0
    assert rows["left curve 1"][0].measured_s == pytest.approx(20.0)
    assert rows["left curve 1"][0].largest_peak > rows["straight 2"][0].largest_peak
    assert [(label, e.segment) for label, e in s.events] == [
        ("lap 1", "straight 1"), ("lap 1", "left curve 1"), ("lap 2", "left curve 1")]
    assert all(e.road_input for _, e in s.events)


def test_no_laps_is_refused():
    with pytest.raises(AnalysisInputError):
        summarize_shocks([])


def test_docstring_examples_hold():
    result = doctest.testmod(analysis.shock_summary, optionflags=doctest.ELLIPSIS)
    assert result.attempted > 0 and result.failed == 0
