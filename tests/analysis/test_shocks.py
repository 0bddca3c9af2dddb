"""ISO 2631-5:2018 multiple shocks (analysis.shocks) and shock events (analysis.shock_events)."""

from __future__ import annotations

import numpy as np
import pytest
from numpy.testing import assert_allclose

from analysis.errors import AnalysisInputError
from analysis.shock_events import find_shocks
from analysis.shocks import (
    Subject,
    acceleration_dose,
    combine_daily_doses,
    daily_dose,
    injury_probability,
    injury_risk,
    multiple_shocks,
    response_peaks,
    risk_band,
    seat_to_spine,
    spinal_response,
)

FS = 250.0


def _bump(n: int, at: int, height: float, width: int = 13) -> np.ndarray:
    """A half-sine bump of ``height`` m/s² over ``width`` samples at sample ``at``."""
    x = np.zeros(n)
    x[at:at + width] = height * np.sin(np.pi * np.arange(width) / width)
    return x


def test_transfer_function_is_unity_at_dc_and_falls_above_the_poles():
    h = np.abs(seat_to_spine([0.0, 5.0, 60.0, 120.0]))
    assert_allclose(h[0], 1.0, rtol=1e-12)
    # The spine resonance near ω = 31 rad/s (4.9 Hz, ζ = 0.21) amplifies; the high poles cut.
    assert h[1] > 1.4
    assert h[3] < h[2] < 0.2


def test_gravity_does_not_shift_the_response():
    rng = np.random.default_rng(3)
    z = rng.normal(0.0, 1.0, int(30 * FS))
    assert_allclose(spinal_response(z + 9.81, FS), spinal_response(z, FS), atol=1e-9)


def test_dose_is_the_sixth_power_sum_of_the_positive_peaks():
    r = np.array([0.0, 1.0, 3.0, 1.0, -2.0, -5.0, 0.5, 2.0, 0.0])
    idx, peaks = response_peaks(r)
    assert peaks.tolist() == [3.0, 2.0]
    assert idx.tolist() == [2, 7]
    assert_allclose(acceleration_dose(peaks), 1.07 * (3.0**6 + 2.0**6) ** (1 / 6), rtol=1e-12)
    assert acceleration_dose([]) == 0.0


def test_daily_dose_scales_with_the_sixth_root_of_time():
    assert_allclose(daily_dose(10.0, 60.0, 60.0 * 64), 20.0, rtol=1e-12)   # 64^(1/6) = 2
    # Formula 5 with one condition is Formula 4.
    assert_allclose(combine_daily_doses([10.0], [60.0], [3840.0]), 20.0, rtol=1e-12)
    with pytest.raises(AnalysisInputError):
        combine_daily_doses([1.0, 2.0], [60.0], [60.0])


def test_risk_grows_with_stress_years_and_days():
    base = injury_risk(1.0, Subject(years=20, days_per_year=120))
    assert injury_risk(2.0, Subject(years=20, days_per_year=120)) == pytest.approx(2 * base)
    assert injury_risk(1.0, Subject(years=30, days_per_year=120)) > base
    assert injury_risk(1.0, Subject(years=20, days_per_year=240)) > base
    # One year at age b: R = S_d N^(1/6) / (6.75 − 0.052 b − 0.029·9.81) (C.3, C.4).
    one = injury_risk(1.0, Subject(start_age=30, years=1, days_per_year=64))
    assert one == pytest.approx(2.0 / (6.75 - 0.052 * 30 - 0.029 * 9.81), rel=1e-12)


def test_probability_and_bands_follow_table_c2():
    # Table C.2: R of 10 %, 50 % and 90 % risk, male.
    for r, p in ((0.72, 0.10), (1.42, 0.50), (2.17, 0.90)):
        assert injury_probability(r) == pytest.approx(p, abs=0.01)
    assert [risk_band(r) for r in (0.5, 1.0, 1.8, 2.5)] == ["low", "moderate", "high",
                                                            "very high"]
    assert risk_band(0.9, "female") == "high"
    with pytest.raises(AnalysisInputError):
        risk_band(1.0, "other")


def test_multiple_shocks_reports_the_chain_and_its_assumptions():
    n = int(60 * FS)
    rng = np.random.default_rng(5)
    z = 9.81 + rng.normal(0.0, 0.3, n) + _bump(n, 5000, 30.0)
    r = multiple_shocks(z, FS, exposure_h=2.0, subject=Subject(days_per_year=200))
    assert r.measured_s == pytest.approx(60.0)
    assert r.daily_dose == pytest.approx(r.acceleration_dose * 120 ** (1 / 6))
    assert r.compressive_stress == pytest.approx(0.029 * r.daily_dose)
    assert 0 < r.probability < 1 and r.risk_band in ("low", "moderate", "high", "very high")
    # The bump dominates the dose: the largest response peak is near its 30 m/s² (H ≈ 1 there).
    assert 20 < r.largest_peak < 45
    assert any("vertical" in a for a in r.assumptions) and "Annex C" in r.clause
    quiet = multiple_shocks(9.81 + rng.normal(0.0, 0.3, n), FS, exposure_h=2.0)
    assert quiet.acceleration_dose < r.acceleration_dose / 2


@pytest.mark.parametrize("bad", [np.zeros((10, 2)), np.array([1.0, np.nan, 2.0]), np.zeros(1)])
def test_bad_signals_are_refused_with_a_reason(bad):
    with pytest.raises(AnalysisInputError):
        multiple_shocks(bad, FS)


def test_shock_events_time_size_share_and_road_input():
    n = int(40 * FS)
    rng = np.random.default_rng(11)
    seat = 9.81 + rng.normal(0.0, 0.1, n)
    diff = 9.81 + rng.normal(0.0, 0.2, n)
    # A pothole: the wheel sees 6 g, the seat 3 g 60 ms later; a passenger's jolt: seat only.
    diff += _bump(n, 2500, 60.0, 8)
    seat += _bump(n, 2515, 30.0)
    seat += _bump(n, 7500, -25.0)
    segs = (("straight 1", 100.0, 120.0), ("left curve 1", 120.0, 140.0))
    table = find_shocks(seat, FS, diff_z=diff, t0=100.0, segments=segs)
    assert [round(e.t_s - 100.0, 1) for e in table.events] == [10.1, 30.0]
    road, jolt = table.events
    assert road.road_input is True and 0.02 < road.lead_s < 0.1
    assert jolt.road_input is False and jolt.lead_s is None
    assert road.peak == pytest.approx(30.0, rel=0.05) and jolt.peak < -20
    # The two shocks hold almost all of the VDV⁴ of an otherwise quiet record.
    assert road.vdv_share + jolt.vdv_share > 0.9
    assert table.count_by_segment() == {"straight 1": 1, "left curve 1": 1}
    assert "2.5 m/s²" in table.definition


def test_shocks_closer_than_the_minimum_interval_are_one():
    n = int(10 * FS)
    seat = 9.81 + _bump(n, 1000, 20.0) + _bump(n, 1050, 30.0)   # 0.2 s apart
    table = find_shocks(seat, FS)
    assert len(table.events) == 1 and table.events[0].peak == pytest.approx(30.0, rel=0.05)
    assert table.events[0].road_input is None
    assert len(find_shocks(seat, FS, min_interval_s=0.1).events) == 2
    assert find_shocks(9.81 + np.zeros(n), FS).events == ()


def test_docstring_examples_hold():
    import doctest

    import analysis.shock_events
    import analysis.shocks

    for module in (analysis.shocks, analysis.shock_events):
        result = doctest.testmod(module, optionflags=doctest.ELLIPSIS)
        assert result.attempted > 0 and result.failed == 0


def test_slices_and_combined_laps_add_up_to_the_whole():
    from analysis.shocks import combined_dose, multiple_shocks_by_slice

    n = int(60 * FS)
    rng = np.random.default_rng(8)
    z = 9.81 + rng.normal(0.0, 0.5, n) + _bump(n, 4000, 25.0) + _bump(n, 11000, 35.0)
    whole = multiple_shocks(z, FS, exposure_h=3.0)
    halves = multiple_shocks_by_slice(z, FS, [(0, n // 2), (n // 2, n)], exposure_h=3.0)
    assert [h.measured_s for h in halves] == [30.0, 30.0]
    assert halves[1].largest_peak > halves[0].largest_peak > 15
    # Peaks split between the slices: the sixth powers add back to the whole's.
    joined = combined_dose(halves)
    assert joined.acceleration_dose == pytest.approx(whole.acceleration_dose, rel=1e-9)
    assert joined.daily_dose == pytest.approx(whole.daily_dose, rel=1e-9)
    assert joined.peaks == whole.peaks and joined.measured_s == 60.0
    with pytest.raises(AnalysisInputError):
        multiple_shocks_by_slice(z, FS, [(0, n + 1)])


def test_a_rate_too_low_for_the_transfer_function_says_so():
    rng = np.random.default_rng(2)
    low = multiple_shocks(9.81 + rng.normal(0.0, 1.0, 3000), 50.0)
    assert low.notes and "may read low" in low.notes[0]
    assert multiple_shocks(9.81 + rng.normal(0.0, 1.0, 3000), FS).notes == ()
