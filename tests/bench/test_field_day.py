"""The field-day driver's plan and figures (bench/field_day.py): keys on the loop's timing,
outage windows as the simulator makes them, mark errors against the manifest."""

from __future__ import annotations

import importlib.util
from pathlib import Path

import numpy as np
import pytest

_PATH = Path(__file__).resolve().parents[2] / "bench" / "field_day.py"
_spec = importlib.util.spec_from_file_location("field_day", _PATH)
field_day = importlib.util.module_from_spec(_spec)
_spec.loader.exec_module(field_day)


def test_outage_windows_are_the_simulators():
    from tuktuk_tui.sim.faults import parse_faults

    (fault,) = parse_faults(["5@40/60"], "--link-loss")
    t = np.arange(0.0, 600.0, 0.05)
    ours = np.array([field_day.link_down(x) for x in t])
    np.testing.assert_array_equal(ours, fault.active(t))


def test_schedule_drives_each_lap_on_the_loop_and_marks_each_segment_once():
    events = field_day.schedule(6, 12.0, np.random.default_rng(1))
    starts = [t for t, k, _ in events if k == "l"]
    ends = [t for t, k, _ in events if k == "e"]
    assert starts == pytest.approx([12.0, 126.0, 252.0, 336.0, 420.0, 483.0])
    assert ends == pytest.approx([126.0, 252.0, 336.0, 420.0, 483.0, 546.0])
    marks = [(t, lap) for t, k, lap in events if k == "Space"]
    per_lap = np.bincount([lap for _, lap in marks])
    # 16 segments a lap; the first lap started 12 s in (past straight 1 and into left curve 1
    # at 20 km/h), so its first segment is missed.
    assert per_lap.tolist() == [15, 16, 16, 16, 16, 16]
    for t, lap in marks:
        assert starts[lap] < t < ends[lap]
    assert [t for t, _, _ in events] == sorted(t for t, _, _ in events)


def test_mark_errors_compare_outage_marks_with_the_up_link_offset():
    presses = [(10.0, "Space", 0), (20.0, "Space", 0), (42.0, "Space", 0), (50.0, "Space", 0)]
    manifest = {"laps": [{"segments": [
        {"name": "a", "t": 11.9}, {"name": "b", "t": 21.9},
        {"name": "c", "t": 44.1, "note": "marked during a gap"}, {"name": "d", "t": 51.9}]}]}
    f = field_day.mark_errors(presses, manifest)
    assert f["during_outage"] == 1 and f["flagged_in_gap"] == 1
    assert f["outage_err_max_s"] == pytest.approx(0.2)
    with pytest.raises(SystemExit, match="3 marks pressed, 4 in the manifest"):
        field_day.mark_errors(presses[:3], manifest)
