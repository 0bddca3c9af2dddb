"""The field test: the plan, the route and the lap and segment actions every screen calls.

One object per app. The live, plan and route screens all drive laps through it (``l``, ``e``,
``space``, digits, ``u`` do the same on each), so no screen looks another up on the stack.
It holds the :class:`~tuktuk_tui.fieldtest.plan.TestPlan`, the
:class:`~tuktuk_tui.fieldtest.route.RouteTemplate` and, while connected, the
:class:`~tuktuk_tui.fieldtest.live_feed.LiveFeed` whose session records the laps. Each action
returns the one line to show, or raises :class:`~tuktuk_tui.errors.InputError` with the
line that says what to do instead.

Examples
--------
>>> from tuktuk_tui.fieldtest.plan import TestPlan
>>> from tuktuk_tui.fieldtest.route import RouteTemplate
>>> field = FieldTest(TestPlan.default(), RouteTemplate.campus_loop())
>>> field.connected
False
>>> field.start_lap()
Traceback (most recent call last):
...
tuktuk_tui.errors.InputError: not connected: laps are driven from the live screen (connect first)
"""

from __future__ import annotations

import json
from dataclasses import dataclass
from pathlib import Path
from typing import Callable

from tuktuk_tui.errors import InputError
from tuktuk_tui.fieldtest.plan import LapTiming, PlannedLap, TestPlan, lap_timing
from tuktuk_tui.fieldtest.route import RouteTemplate

__all__ = ["FieldTest", "LapProgress"]

_NOT_CONNECTED = "not connected: laps are driven from the live screen (connect first)"


@dataclass(frozen=True)
class LapProgress:
    """The lap in progress: what was planned, its timing so far, the segment it is in."""

    planned: PlannedLap
    timing: LapTiming
    segment: str | None


class FieldTest:
    """The plan, the route and the connected feed; the lap and segment actions."""

    def __init__(self, plan: TestPlan, route: RouteTemplate) -> None:
        self.plan = plan
        self.route = route
        self.feed = None
        """The connected :class:`~tuktuk_tui.fieldtest.live_feed.LiveFeed`, if any."""
        self._drive: Callable[[float | None], None] | None = None
        self.resume_folder: Path | None = None
        """The recording the next connection continues (:meth:`prepare_resume`)."""

    # -- connection -----------------------------------------------------------------------------
    def attach(self, feed, drive: Callable[[float | None], None] | None = None) -> None:
        """Drive laps on ``feed``; ``drive(speed_kmh)`` tells a virtual tuk-tuk the lap's speed
        (``None``: idle between laps)."""
        self.feed, self._drive = feed, drive
        if self.resume_folder is not None:
            feed.resume_folder, self.resume_folder = self.resume_folder, None

    def prepare_resume(self, folder: Path) -> str:
        """Continue the recording ``folder`` on the next connection, with the plan and route
        saved in it; returns the line to show."""
        try:
            saved = json.loads((Path(folder) / "manifest.json").read_text(encoding="utf-8"))
            field_plan = saved.get("field_plan") or {}
            if field_plan.get("plan"):
                self.plan = TestPlan.parse(str(field_plan["plan"]))
            if field_plan.get("route"):
                self.route = RouteTemplate(str(field_plan.get("route_name") or "custom"),
                                           tuple(str(name) for name in field_plan["route"]))
        except (OSError, ValueError, AttributeError, TypeError) as exc:
            raise InputError(f"cannot continue {Path(folder).name}: its manifest is "
                             f"unreadable ({type(exc).__name__})") from exc
        self.resume_folder = Path(folder)
        done = sum(state.done for state in self.plan.states(saved.get("laps") or []))
        return (f"continuing {Path(folder).name}: {done}/{len(self.plan.laps)} laps done; "
                "enter or v connects")

    def _save_plan(self, feed) -> None:
        """The plan and route in the manifest, so that a continued recording gets them back."""
        if getattr(feed, "session", None) is not None:
            feed.session.update(field_plan={"plan": self.plan.describe(),
                                            "route": list(self.route.segments),
                                            "route_name": self.route.name})

    def detach(self, feed) -> None:
        """Forget ``feed`` (when it is the attached one)."""
        if self.feed is feed:
            self.feed, self._drive = None, None

    @property
    def connected(self) -> bool:
        """Whether a live feed is attached."""
        return self.feed is not None

    def _connected_feed(self, what: str = _NOT_CONNECTED):
        if self.feed is None:
            raise InputError(what)
        return self.feed

    # -- what the screens show ----------------------------------------------------------------
    def laps(self) -> list[dict]:
        """The session's laps (empty when not connected or not recording)."""
        return self.feed.laps() if self.feed is not None else []

    def open_lap(self) -> dict | None:
        """The lap in progress."""
        return self.feed.open_lap() if self.feed is not None else None

    def current_segment(self) -> str | None:
        """Name of the last segment marked in the open lap."""
        lap = self.open_lap()
        if not lap or not lap.get("segments"):
            return None
        return lap["segments"][-1]["name"]

    def progress(self) -> LapProgress | None:
        """The open lap's plan, timing so far and segment (``None`` between laps)."""
        lap = self.open_lap()
        if lap is None:
            return None
        planned = PlannedLap(float(lap["speed_kmh"]), int(lap["run"]),
                             float(lap.get("distance_m") or 700.0))
        elapsed = max(0.0, self.feed.device_now()[0] - float(lap["t_start"]))
        return LapProgress(planned, lap_timing(elapsed, planned.expected_s, finished=False),
                           self.current_segment())

    # -- lap actions ----------------------------------------------------------------------------
    def start_lap(self, planned: PlannedLap | None = None) -> str:
        """Start ``planned`` (default: the next lap not done, one to repeat included);
        recording starts if it was off."""
        feed = self._connected_feed()
        pending = planned if planned is not None else self.plan.next_pending(feed.laps())
        if feed.open_lap() is not None:
            raise InputError("a lap is already running; e ends it first")
        if pending is None:
            raise InputError("the test plan is complete; p edits the plan to add laps")
        feed.start_lap(pending.speed_kmh, pending.run, pending.distance_m)
        self._save_plan(feed)
        self._set_speed(pending.speed_kmh)
        return (f"lap {pending.label} started; expected {pending.expected_s:.0f} s; "
                "space marks segments")

    def end_lap(self) -> str:
        """End the lap in progress; the line says its time and whether it is off by > 10 %."""
        feed = self._connected_feed()
        if feed.open_lap() is None and feed.stopped_reason:
            raise InputError("recording had stopped, the lap is kept up to that point; "
                             "free disk space, then l starts a new recording")
        if feed.open_lap() is None:
            raise InputError("no lap is running; l starts the next one")
        progress = self.progress()
        feed.end_lap()
        self._set_speed(None)
        timing = progress.timing
        final = lap_timing(timing.elapsed_s, timing.expected_s, finished=True)
        note = f", {final.deviation:+.0%} vs {final.expected_s:.0f} s" + (
            " — OFF >10 %: l repeats it" if final.off else "")
        # one line of 80 columns: a longer one cut the warning off at its end
        return f"lap {progress.planned.label} ended: {timing.elapsed_s:.1f} s{note}"

    # -- segment actions ------------------------------------------------------------------------
    def next_segment(self) -> str:
        """The vehicle passes the start of the next segment now."""
        return self._mark(self.route.next_after(self.current_segment()))

    def jump_segment(self, number: int) -> str:
        """Mark segment ``number`` (digits 1–9, 0 = 10) as starting now."""
        return self._mark(self.route.by_number(number))

    def _mark(self, segment: str) -> str:
        feed = self._connected_feed(
            "not connected: segments are marked during a lap on the live screen")
        if feed.open_lap() is None:
            raise InputError("segments are marked inside a lap; l starts the next lap")
        if feed.mark_segment(segment):
            return f"segment {segment} from now, marked during a gap (u undoes)"
        return f"segment {segment} from now (u undoes)"

    def undo_mark(self) -> str:
        """Remove the last segment mark of the open lap."""
        feed = self._connected_feed(
            "not connected: segments are marked during a lap on the live screen")
        removed = self.current_segment()
        if feed.open_lap() is None or removed is None:
            raise InputError("no segment mark to undo in this lap")
        feed.undo_last_mark()
        return f"mark {removed} removed"

    def _set_speed(self, speed_kmh: float | None) -> None:
        if self._drive is not None:
            self._drive(speed_kmh)
