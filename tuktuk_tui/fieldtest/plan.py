"""The field-test plan: which laps to drive, at which speed, and how long each should take.

The paper's matrix (section III.C) is the default: laps of 700 m at 20, 30 and 40 km/h, two runs
each, so the expected lap durations are 126 s, 84 s and 63 s. A plan is plain data (frozen
dataclasses); which laps are done comes from a session's manifest, never from the UI's memory, so a
restarted app picks up where the engineer stopped.

Examples
--------
>>> plan = TestPlan.default()
>>> [round(lap.expected_s) for lap in plan.laps]
[126, 126, 84, 84, 63, 63]
>>> TestPlan.parse("20 40 x1 350 m").describe()
'20, 40 km/h × 1 run × 350 m'
"""

from __future__ import annotations

import re
from dataclasses import dataclass
from typing import Iterable, Mapping, Sequence

from tuktuk_tui.errors import InputError

__all__ = [
    "PAPER_SPEEDS_KMH",
    "PAPER_RUNS",
    "PAPER_LAP_DISTANCE_M",
    "LAP_TIME_TOLERANCE",
    "PlannedLap",
    "LapState",
    "LapTiming",
    "TestPlan",
    "lap_timing",
]

#: Paper section III.C: laps at 20, 30 and 40 km/h, two runs each, 700 m per lap.
PAPER_SPEEDS_KMH: tuple[float, ...] = (20.0, 30.0, 40.0)
PAPER_RUNS = 2
PAPER_LAP_DISTANCE_M = 700.0
#: A lap whose duration is off its expected time by more than this fraction gets a warning: the
#: speed was not held, so the lap does not stand for its planned speed.
LAP_TIME_TOLERANCE = 0.10


@dataclass(frozen=True)
class PlannedLap:
    """One lap of the plan: a speed, a run number and a distance."""

    speed_kmh: float
    run: int
    distance_m: float = PAPER_LAP_DISTANCE_M

    @property
    def expected_s(self) -> float:
        """Time to drive the lap at its speed, in s (700 m at 20 km/h: 126 s)."""
        return self.distance_m / (self.speed_kmh / 3.6)

    @property
    def label(self) -> str:
        """Short label for tables and the footer, e.g. ``"30 km/h run 2"``."""
        return f"{self.speed_kmh:g} km/h run {self.run}"


@dataclass(frozen=True)
class LapState:
    """A planned lap and what the session says about it.

    A lap that ended off its expected time by more than :data:`LAP_TIME_TOLERANCE` was not
    driven at its planned speed: it is *to repeat*, not done, and the plan offers it again.
    """

    planned: PlannedLap
    lap_id: int | None
    duration_s: float | None
    ended: bool

    @property
    def timing(self) -> "LapTiming | None":
        """Timing verdict of a finished lap (``None`` while pending)."""
        if self.duration_s is None:
            return None
        return lap_timing(self.duration_s, self.planned.expected_s, finished=self.ended)

    @property
    def done(self) -> bool:
        """Ended within the tolerance: an accepted lap."""
        return self.ended and not self.timing.off

    @property
    def to_repeat(self) -> bool:
        """Ended, but off its expected time: drive it again."""
        return self.ended and self.timing.off


@dataclass(frozen=True)
class LapTiming:
    """Elapsed time of a lap against its expected time.

    ``deviation`` is (elapsed − expected)/expected. ``off`` is True when the lap is off by more
    than :data:`LAP_TIME_TOLERANCE`: while driving only once it runs too long (a lap cannot be
    judged too short before it ends); once finished, in either direction.
    """

    elapsed_s: float
    expected_s: float
    deviation: float
    off: bool

    @property
    def text(self) -> str:
        """``"  84.0 / 84 s"`` plus the deviation when off, for the lap timer."""
        base = f"{self.elapsed_s:6.1f} / {self.expected_s:.0f} s"
        if self.off:
            return f"{base}  {self.deviation:+.0%} off"
        return base


def lap_timing(elapsed_s: float, expected_s: float, *, finished: bool) -> LapTiming:
    """Compare a lap's elapsed time with the time expected at its speed.

    Parameters
    ----------
    elapsed_s, expected_s:
        Seconds driven so far (or the lap's duration) and seconds expected.
    finished:
        Whether the lap has ended; an unfinished lap is only "off" when it already runs long.

    Examples
    --------
    >>> lap_timing(70.0, 63.0, finished=False).off
    True
    >>> lap_timing(50.0, 63.0, finished=False).off
    False
    >>> lap_timing(50.0, 63.0, finished=True).off
    True
    """
    if expected_s <= 0:
        raise InputError(f"expected lap time must be positive, got {expected_s}; check the plan")
    deviation = (elapsed_s - expected_s) / expected_s
    off = deviation > LAP_TIME_TOLERANCE if not finished else abs(deviation) > LAP_TIME_TOLERANCE
    return LapTiming(elapsed_s, expected_s, deviation, off)


@dataclass(frozen=True)
class TestPlan:
    """An ordered list of planned laps (speed × run × distance)."""

    laps: tuple[PlannedLap, ...]

    __test__ = False  # not a pytest class, despite the name

    @classmethod
    def default(cls) -> "TestPlan":
        """The paper's matrix: 20/30/40 km/h × 2 runs × 700 m."""
        return cls.matrix(PAPER_SPEEDS_KMH, PAPER_RUNS, PAPER_LAP_DISTANCE_M)

    @classmethod
    def matrix(cls, speeds_kmh: Sequence[float], runs: int, distance_m: float) -> "TestPlan":
        """Every speed in order, each driven ``runs`` times over ``distance_m``."""
        if not speeds_kmh:
            raise InputError("a test plan needs at least one speed; e.g. '20 30 40 x2 700m'")
        if runs < 1 or runs > 20:
            raise InputError(f"runs per speed must be 1..20, got {runs}")
        if not (10.0 <= distance_m <= 100_000.0):
            raise InputError(f"lap distance must be 10..100000 m, got {distance_m:g}")
        for speed in speeds_kmh:
            if not (1.0 <= speed <= 120.0):
                raise InputError(f"speed must be 1..120 km/h, got {speed:g}")
        laps = tuple(
            PlannedLap(float(speed), run, float(distance_m))
            for speed in speeds_kmh
            for run in range(1, runs + 1)
        )
        return cls(laps)

    @classmethod
    def parse(cls, text: str) -> "TestPlan":
        """Read a plan from one line such as ``"20 30 40 x2 700m"``.

        Speeds are the bare numbers (km/h); ``xN`` is the runs per speed (default 2); ``Nm``
        the lap distance (default 700 m). Anything else raises :class:`InputError`.
        """
        runs = PAPER_RUNS
        distance = PAPER_LAP_DISTANCE_M
        speeds: list[float] = []
        cleaned = text.replace("×", "x").replace(",", " ").replace("km/h", " ").lower()
        cleaned = re.sub(r"\bx\s+(\d)", r"x\1", cleaned)
        cleaned = re.sub(r"(\d)\s+m\b", r"\1m", cleaned)
        for token in cleaned.split():
            if token in {"x", "runs", "run"}:
                continue
            try:
                if token.endswith("m"):
                    distance = float(token.lstrip("x")[:-1])
                elif token.startswith("x"):
                    runs = int(token[1:])
                else:
                    speeds.append(float(token))
            except ValueError:
                raise InputError(
                    f"cannot read {token!r} in the plan; write speeds, then xRUNS and DISTANCEm, "
                    "e.g. '20 30 40 x2 700m'"
                ) from None
        return cls.matrix(speeds, runs, distance)

    def describe(self) -> str:
        """One line that :meth:`parse` reads back, e.g. ``"20, 30, 40 km/h × 2 runs × 700 m"``."""
        speeds = list(dict.fromkeys(lap.speed_kmh for lap in self.laps))
        runs = max((lap.run for lap in self.laps), default=0)
        distance = self.laps[0].distance_m if self.laps else PAPER_LAP_DISTANCE_M
        run_word = "run" if runs == 1 else "runs"
        return f"{', '.join(f'{s:g}' for s in speeds)} km/h × {runs} {run_word} × {distance:g} m"

    def states(self, recorded_laps: Iterable[Mapping]) -> list[LapState]:
        """Match the plan against a manifest's laps (``{"id", "speed_kmh", "run", "t_start", "t_end"}``).

        A planned lap is done when a recorded lap with the same speed and run has ended within
        the timing tolerance; an open lap (``t_end`` None) is shown with its id but not done.
        The last recorded lap for a (speed, run) wins, so a repeated lap replaces the botched
        one.
        """
        by_key: dict[tuple[float, int], Mapping] = {}
        for lap in recorded_laps:
            by_key[(float(lap.get("speed_kmh", 0.0)), int(lap.get("run", 0)))] = lap
        result = []
        for planned in self.laps:
            lap = by_key.get((planned.speed_kmh, planned.run))
            if lap is None:
                result.append(LapState(planned, None, None, False))
                continue
            t_end = lap.get("t_end")
            duration = None if t_end is None else float(t_end) - float(lap["t_start"])
            result.append(LapState(planned, int(lap["id"]), duration, t_end is not None))
        return result

    def next_pending(self, recorded_laps: Iterable[Mapping]) -> PlannedLap | None:
        """The first planned lap that is not done yet, a lap to repeat included (``None`` when
        the plan is complete)."""
        for state in self.states(recorded_laps):
            if not state.done:
                return state.planned
        return None
