"""A lap's time history: 1 s running r.m.s. per seat axis and the accumulating VDV."""

from __future__ import annotations

import numpy as np
import pytest
from numpy.testing import assert_allclose

from analysis.errors import AnalysisInputError
from analysis.iso2631 import evaluate_axis, vibration_dose_value
from analysis.time_history import lap_time_history
from analysis.weighting import analog_magnitude, weight

FS = 250.0


def _seat(seconds: float, rng_seed: int = 1) -> np.ndarray:
    rng = np.random.default_rng(rng_seed)
    n = int(seconds * FS)
    seat = rng.normal(0.0, 0.3, (n, 3))
    seat[:, 2] += 9.81
    return seat


def test_logged_once_a_second_with_the_weighting_of_each_axis():
    t = np.arange(int(20 * FS)) / FS
    seat = np.zeros((t.size, 3))
    seat[:, 0] = np.sqrt(2) * 0.5 * np.sin(2 * np.pi * 2 * t)   # 0.5 m/s² r.m.s. at 2 Hz
    seat[:, 2] = 9.81 + np.sqrt(2) * np.sin(2 * np.pi * 8 * t)
    h = lap_time_history(seat, FS, t0=50.0)
    assert h.t_s == tuple(50.0 + k for k in range(1, 21))
    assert h.weightings == {"x": "Wd", "y": "Wd", "z": "Wk"}
    # Away from the record's ends the 1 s value is the weighted sine's r.m.s.
    assert_allclose(h.running_rms["z"][3:-3], analog_magnitude("Wk", [8.0])[0], rtol=2e-3)
    assert_allclose(h.running_rms["x"][3:-3], 0.5 * analog_magnitude("Wd", [2.0])[0], rtol=2e-3)
    assert_allclose(h.running_rms["y"], 0.0, atol=1e-12)


def test_vdv_accumulates_to_the_records_vdv():
    seat = _seat(30.0)
    h = lap_time_history(seat, FS)
    for col, axis in enumerate("xyz"):
        v = h.vdv[axis]
        assert np.all(np.diff(v) >= 0)
        aw = weight(seat[:, col], FS, h.weightings[axis])
        assert v[-1] == pytest.approx(vibration_dose_value(aw, FS), rel=1e-9)
        assert h.vdv_total[axis] == pytest.approx(v[-1], rel=1e-9)


def test_mtvv_finds_the_burst_and_agrees_with_clause6():
    seat = _seat(60.0)
    i = int(40 * FS)
    seat[i:i + 50, 2] += 15.0 * np.sin(np.pi * np.arange(50) / 50)
    h = lap_time_history(seat, FS)
    assert 40.0 < h.t_mtvv["z"] < 41.5
    ref = evaluate_axis(seat[:, 2], FS, axis="z")
    assert h.mtvv["z"] == pytest.approx(ref.mtvv, rel=1e-6)
    assert int(np.argmax(h.running_rms["z"])) == 40   # the logged second that ends at 41 s


def test_rows_are_the_csv_table():
    h = lap_time_history(_seat(5.0), FS)
    header, rows = h.rows()
    assert header == ("t_s", "rms_x_m_s2", "rms_y_m_s2", "rms_z_m_s2", "vdv_x_m_s1.75",
                      "vdv_y_m_s1.75", "vdv_z_m_s1.75")
    assert len(rows) == 5 and rows[0][0] == 1.0 and len(rows[0]) == len(header)


@pytest.mark.parametrize("bad, message", [
    (np.zeros((100, 3)), "long"),
    (np.zeros((1000, 2)), "shape"),
    (np.full((1000, 3), np.nan), "NaN"),
])
def test_bad_records_are_refused_with_a_reason(bad, message):
    with pytest.raises(AnalysisInputError, match=message):
        lap_time_history(bad, FS)


def test_docstring_examples_hold():
    import doctest

    import analysis.time_history as module

    result = doctest.testmod(module, optionflags=doctest.ELLIPSIS)
    assert result.attempted > 0 and result.failed == 0
