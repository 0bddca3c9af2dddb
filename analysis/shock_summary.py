"""What the road did to the passenger, per lap, per segment and per recording: the ISO 2631-5:2018
multiple-shock doses and the shock events of a recording's laps, in one result.

Each lap is given as its seat (and differential) z on a uniform grid with the helper's segment
marks (a segment runs from its mark to the next one, or to the lap's end). The spinal response
runs once per lap; a segment's dose takes the response peaks inside it, and a segment name's row
all its occurrences over the laps. The recording's row takes every lap's peaks over their total
time (D_z = (Σ D_z,lap⁶)^(1/6), Formula 3, then 4). Daily values assume the ride measured stands
for ``exposure_h`` hours a day.

Examples
--------
>>> import numpy as np
>>> fs = 250.0
>>> z = np.full(int(20 * fs), 9.81)
>>> z[2500:2513] += 30 * np.sin(np.pi * np.arange(13) / 13)
>>> lap = LapSignal(label="lap 1", seat_z=z, fs=fs, t0=100.0,
...                 marks=(("straight 1", 100.0), ("left curve 1", 108.0)))
>>> s = summarize_shocks([lap], exposure_h=2.0)
>>> [(name, count) for name, _, count in s.segments]
[('straight 1', 0), ('left curve 1', 1)]
>>> s.events[0][0], s.events[0][1].segment
('lap 1', 'left curve 1')
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from analysis.errors import AnalysisInputError
from analysis.shock_events import ShockEvent, ShockTable, find_shocks
from analysis.shocks import ShockDose, Subject, combined_dose, multiple_shocks_by_slice

__all__ = ["LapSignal", "LapShocks", "ShockSummary", "summarize_shocks"]


@dataclass(frozen=True)
class LapSignal:
    """One lap's input: seat (and differential) z, m/s², uniform at ``fs`` from ``t0`` s, and the
    helper's (segment name, t) marks in the same time base."""

    label: str
    seat_z: np.ndarray = field(repr=False)
    fs: float
    t0: float = 0.0
    diff_z: np.ndarray | None = field(default=None, repr=False)
    marks: tuple[tuple[str, float], ...] = ()


@dataclass(frozen=True)
class LapShocks:
    """One lap's dose and shock table."""

    label: str
    dose: ShockDose
    table: ShockTable


@dataclass(frozen=True)
class ShockSummary:
    """Per lap, per segment name (dose, shock count) and for all laps together.

    events : (lap label, event) in time order of the laps.
    """

    laps: tuple[LapShocks, ...]
    recording: ShockDose
    segments: tuple[tuple[str, ShockDose, int], ...]
    events: tuple[tuple[str, ShockEvent], ...]
    definition: str


def _segment_ranges(lap: LapSignal, n: int) -> list[tuple[str, int, int]]:
    """(name, start, stop) sample ranges of the lap's marked segments (each to the next mark)."""
    marks = sorted(lap.marks, key=lambda m: m[1])
    out = []
    for k, (name, t) in enumerate(marks):
        t_end = marks[k + 1][1] if k + 1 < len(marks) else lap.t0 + n / lap.fs
        i0 = max(0, int(round((t - lap.t0) * lap.fs)))
        i1 = min(n, int(round((t_end - lap.t0) * lap.fs)))
        if i1 > i0:
            out.append((str(name), i0, i1))
    return out


def summarize_shocks(laps, *, exposure_h: float = 8.0, subject: Subject = Subject(),
                     threshold: float = 2.5, min_interval_s: float = 0.5) -> ShockSummary:
    """Doses per lap, per segment name and for all laps together, and the shock events.

    Parameters
    ----------
    laps : sequence of LapSignal
    exposure_h, subject
        Daily exposure and Annex C person (:func:`analysis.shocks.multiple_shocks`).
    threshold, min_interval_s
        The shock definition (:func:`analysis.shock_events.find_shocks`).
    """
    laps = tuple(laps)
    if not laps:
        raise AnalysisInputError("no laps to evaluate")
    per_lap, per_segment, events = [], {}, []
    for lap in laps:
        z = np.asarray(lap.seat_z, dtype=float)
        n = z.size
        ranges = _segment_ranges(lap, n)
        doses = multiple_shocks_by_slice(z, lap.fs, [(0, n)] + [(a, b) for _, a, b in ranges],
                                         exposure_h=exposure_h, subject=subject)
        table = find_shocks(z, lap.fs, diff_z=lap.diff_z, t0=lap.t0, threshold=threshold,
                            min_interval_s=min_interval_s,
                            segments=[(name, lap.t0 + a / lap.fs, lap.t0 + b / lap.fs)
                                      for name, a, b in ranges])
        per_lap.append(LapShocks(lap.label, doses[0], table))
        for (name, _, _), dose in zip(ranges, doses[1:]):
            per_segment.setdefault(name, []).append(dose)
        events += [(lap.label, e) for e in table.events]
    counts: dict[str, int] = {}
    for _, e in events:
        counts[e.segment or ""] = counts.get(e.segment or "", 0) + 1
    return ShockSummary(
        laps=tuple(per_lap), recording=combined_dose([x.dose for x in per_lap]),
        segments=tuple((name, combined_dose(ds), counts.get(name, 0))
                       for name, ds in per_segment.items()),
        events=tuple(events), definition=per_lap[0].table.definition)
