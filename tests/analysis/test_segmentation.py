"""Segments found from the motion (analysis.segmentation), against the virtual tuk-tuk's route.

The virtual tuk-tuk knows the geometry of every stretch (curvature, grade): its boundaries are the
truth. The seat signal is what its two MPU-6050 models read (bias, gain error, noise,
quantisation), in m/s².
"""

from __future__ import annotations

import numpy as np
import pytest

from analysis.errors import AnalysisInputError
from analysis.segmentation import boundary_accuracy, find_segments, reconcile
from tuktuk_tui.device.protocol import G0, lsb_per_g
from tuktuk_tui.sim.virtual import VirtualTukTuk

SEEDS = (1, 2, 3)


def _lap(speed_kmh: float, seed: int):
    """One lap of the loop: seat (n, 3) m/s² as sensed, the rate and the route."""
    tuk = VirtualTukTuk(speed_kmh=speed_kmh, seed=seed)
    n = int(round(tuk.route_length_m / (speed_kmh / 3.6) * tuk.rate_hz))
    counts, _ = tuk.counts(n)
    seat = counts[:, :3].astype(float) * (G0 / lsb_per_g(tuk.range_g))
    return seat, float(tuk.rate_hz), tuk.route


def _check_speed(speed_kmh: float) -> None:
    v = speed_kmh / 3.6
    for seed in SEEDS:
        seat, fs, route = _lap(speed_kmh, seed)
        p = find_segments(seat, fs, speed_kmh=speed_kmh)
        truth = [f.start_m / v for f in route[1:]]
        share = boundary_accuracy(p.boundaries, truth, tol_s=1.0)
        assert share >= 0.9, (seed, share, p.boundaries, truth)
        for f in route:
            if f.curvature == 0 and f.grade == 0:
                continue
            t0, t1 = f.start_m / v, (f.start_m + f.length_m) / v
            found = [s for s in p.features if min(s.t_end, t1) - max(s.t_start, t0)
                     > 0.5 * (t1 - t0)]
            assert found, f"{f.name} missed at {speed_kmh} km/h (seed {seed})"
            s = found[0]
            if f.grade:
                assert "uphill" in s.kind and s.grade == pytest.approx(f.grade, abs=0.01)
            if f.curvature:
                assert s.direction == ("left" if f.curvature > 0 else "right")
                assert s.radius_m == pytest.approx(1 / abs(f.curvature), rel=0.15)
        assert len(p.features) == sum(1 for f in route if f.curvature or f.grade)


def test_segments_found_at_20_kmh():
    _check_speed(20.0)


def test_segments_found_at_30_kmh():
    _check_speed(30.0)


def test_segments_found_at_40_kmh():
    _check_speed(40.0)


def test_reconcile_shows_missed_extra_and_late_marks():
    seat, fs, route = _lap(30.0, 4)
    v = 30.0 / 3.6
    t0 = 500.0
    p = find_segments(seat, fs, speed_kmh=30.0, t0=t0)
    marks = [(f.name, t0 + f.start_m / v + 0.4) for f in route]
    marks[0] = (route[0].name, t0)
    del marks[5]                                    # "left curve 2" not pressed
    marks[7] = (marks[7][0], marks[7][1] + 1.1)     # pressed 1.5 s late
    marks.append(("extra", t0 + 45.0))              # a press in the middle of a straight
    r = reconcile(p, marks)
    assert r.count("missed") == 1 and r.count("extra") == 1 and r.count("late") == 1
    assert r.count("ok") == len(route) - 2
    missed = next(c for c in r.checks if c.status == "missed")
    assert missed.segment.startswith("left curve")
    assert missed.boundary_t == pytest.approx(t0 + route[5].start_m / v, abs=1.0)
    late = next(c for c in r.checks if c.status == "late")
    assert late.mark_name == route[8].name and late.delay_s == pytest.approx(1.5, abs=0.3)
    assert next(c for c in r.checks if c.status == "extra").mark_t == t0 + 45.0
    # Accepting the proposal: one mark per proposed segment, at its boundary, named by the
    # helper's mark where there was one.
    assert [t for _, t in r.accepted] == [s.t_start for s in p.segments]
    assert r.accepted[8][0] == route[8].name and r.accepted[5][0].startswith("left curve")


def test_a_straight_lap_is_one_straight():
    rng = np.random.default_rng(0)
    fs = 100.0
    seat = rng.normal(0.0, 0.5, (int(60 * fs), 3)) + [0.3, -0.2, 9.81]
    p = find_segments(seat, fs, speed_kmh=25.0)
    assert [s.kind for s in p.segments] == ["straight"] and p.boundaries == ()
    r = reconcile(p, [("straight 1", 0.2)])
    assert [c.status for c in r.checks] == ["ok"]


def test_bad_laps_are_refused_with_a_reason():
    with pytest.raises(AnalysisInputError, match="shape"):
        find_segments(np.zeros((1000, 2)), 100.0)
    with pytest.raises(AnalysisInputError, match="long"):
        find_segments(np.zeros((100, 3)), 100.0)
    with pytest.raises(AnalysisInputError, match="speed"):
        find_segments(np.zeros((10000, 3)), 100.0, speed_kmh=0)


def test_docstring_examples_hold():
    import doctest

    import analysis.segmentation as module

    result = doctest.testmod(module, optionflags=doctest.ELLIPSIS)
    assert result.attempted > 0 and result.failed == 0
