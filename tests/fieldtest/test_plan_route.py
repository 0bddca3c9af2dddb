"""Test plan and route template: the paper's defaults, parsing, lap timing, segment order."""

from __future__ import annotations

import pytest
from numpy.testing import assert_allclose

from tuktuk_tui.errors import InputError
from tuktuk_tui.fieldtest.route import CAMPUS_LOOP, RouteTemplate
from tuktuk_tui.fieldtest.plan import TestPlan, lap_timing


def test_default_plan_is_the_papers_matrix():
    plan = TestPlan.default()
    assert [(lap.speed_kmh, lap.run) for lap in plan.laps] == [
        (20, 1), (20, 2), (30, 1), (30, 2), (40, 1), (40, 2)]
    # paper III.C: 126 s at 20 km/h, 84 s at 30, 63 s at 40 (700 m laps); exact by v = d/t
    assert_allclose([lap.expected_s for lap in plan.laps], [126, 126, 84, 84, 63, 63], rtol=1e-12)


def test_plan_parse_round_trip_and_errors():
    plan = TestPlan.parse("20 40 x1 350m")
    assert [(lap.speed_kmh, lap.run, lap.distance_m) for lap in plan.laps] == [
        (20, 1, 350), (40, 1, 350)]
    assert TestPlan.parse(TestPlan.default().describe()) == TestPlan.default()
    for bad in ["", "fast", "20 x0", "500", "20 5m"]:
        with pytest.raises(InputError):
            TestPlan.parse(bad)


def test_plan_states_and_next_pending():
    plan = TestPlan.default()
    laps = [
        {"id": 1, "speed_kmh": 20, "run": 1, "t_start": 0.0, "t_end": 126.0},
        {"id": 2, "speed_kmh": 20, "run": 2, "t_start": 200.0, "t_end": None},
    ]
    states = plan.states(laps)
    assert [s.done for s in states] == [True, False, False, False, False, False]
    assert states[1].lap_id == 2 and states[1].duration_s is None
    assert plan.next_pending(laps).label == "20 km/h run 2"
    laps[1]["t_end"] = 326.0  # 126 s: on time
    assert plan.next_pending(laps).label == "30 km/h run 1"


@pytest.mark.parametrize(
    "elapsed, expected, finished, off",
    [(69.2, 63, False, False), (69.4, 63, False, True), (50, 63, False, False),
     (56.8, 63, True, False), (56.6, 63, True, True), (139, 126, True, True)],
)
def test_lap_timing_warns_beyond_ten_percent(elapsed, expected, finished, off):
    assert lap_timing(elapsed, expected, finished=finished).off is off


def test_campus_loop_has_the_papers_features():
    names = CAMPUS_LOOP
    assert sum("left curve" in n for n in names) == 4
    assert sum("right curve" in n for n in names) == 1
    assert sum("uphill" in n for n in names) == 3
    # straights between the features: no two features touch
    for a, b in zip(names, names[1:] + names[:1]):
        assert ("straight" in a) != ("straight" in b)


def test_route_order_editing():
    route = RouteTemplate.campus_loop()
    assert route.next_after(None) == "straight 1"
    assert route.next_after(route.segments[-1]) == "straight 1"
    assert route.by_number(10) == route.segments[9]
    moved = route.moved("right curve", -10)
    assert moved.segments[0] == "right curve" and len(moved.segments) == 16
    assert RouteTemplate.parse("a, b ,c").segments == ("a", "b", "c")
    with pytest.raises(InputError):
        RouteTemplate.parse("a, a")
    with pytest.raises(InputError):
        RouteTemplate.parse(" , ")
    with pytest.raises(InputError):
        route.by_number(17)


def test_an_off_time_lap_is_to_repeat_and_not_done():
    plan = TestPlan.parse("40 x2 700m")  # 63 s expected
    laps = [{"id": 1, "speed_kmh": 40, "run": 1, "t_start": 0.0, "t_end": 75.0}]  # +19 %
    state = plan.states(laps)[0]
    assert state.ended and state.to_repeat and not state.done
    assert plan.next_pending(laps).label == "40 km/h run 1"
    laps.append({"id": 2, "speed_kmh": 40, "run": 1, "t_start": 100.0, "t_end": 164.0})
    state = plan.states(laps)[0]
    assert state.done and not state.to_repeat and state.lap_id == 2
    assert plan.next_pending(laps).label == "40 km/h run 2"
