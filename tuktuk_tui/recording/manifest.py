"""The laps, segments and gaps of a session manifest, read once into frozen objects.

A session's ``manifest.json`` lists laps (id, speed, run, start and end in device seconds,
segment marks) and gaps (link losses). Every command and screen that evaluates a recording
reads them through :func:`read_laps` and :func:`read_gaps`, so a lap is an
:class:`analysis.report.Lap` everywhere and its label (``Lap.label``, "30 km/h run 2") has one
spelling. The objects are defined in :mod:`analysis.report` because the pure report builder
takes them as input; this module is where they are read.

The manifest keeps device seconds (the recorder writes them live); ``origin`` (the device time of
the recording's first sample) is subtracted as they are read, so every lap, segment and gap
counts from the record's start, the base of ``--start``/``--end``.

Examples
--------
>>> laps, problems = read_laps([{"id": 1, "speed_kmh": 30, "run": 2, "t_start": 5.0,
...                              "t_end": 45.0, "segments": [{"name": "bump", "t": 20.0}]}],
...                            t_last=60.0)
>>> laps[0].label, laps[0].segments[0].t_end, problems
('30 km/h run 2', 45.0, [])
>>> read_laps([{"id": 1, "t_start": 5.0, "t_end": 45.0}], t_last=60.0, origin=2.0)[0][0].t_start
3.0
"""

from __future__ import annotations

import math

from analysis.report import Gap, Lap, Segment, lap_label

__all__ = ["Gap", "Lap", "Segment", "lap_label", "read_laps", "read_gaps"]


def _segments(marks, t_end: float, origin: float) -> tuple[Segment, ...]:
    """Each mark runs to the next mark or to the lap's end (``t_end`` already from ``origin``)."""
    ordered = sorted(marks, key=lambda m: float(m["t"]))
    return tuple(Segment(str(m["name"]), float(m["t"]) - origin,
                         float(ordered[i + 1]["t"]) - origin if i + 1 < len(ordered) else t_end)
                 for i, m in enumerate(ordered))


def read_laps(entries, *, t_last: float,
              origin: float = 0.0) -> tuple[tuple[Lap, ...], list[str]]:
    """The manifest's lap entries as :class:`Lap` objects, and the problems found.

    ``entries`` are lap dicts already checked for types by the session reader. A lap that was
    never ended runs to ``t_last`` (the last sample), with a problem that says so. A lap that
    contradicts the others or itself (see :func:`_consistent`) is left out, one line each.
    ``t_last`` is in the manifest's device seconds; every time returned (and printed in a
    problem) is ``origin`` less.
    """
    laps, problems = [], []
    for entry in entries:
        t1 = entry.get("t_end")
        if t1 is None:
            t1 = t_last
            problems.append(f"lap {entry['id']} was never ended: it runs to the last sample")
        dist = entry.get("distance_m")
        speed = entry.get("speed_kmh")
        t1 = float(t1) - origin
        laps.append(Lap(int(entry["id"]), float(speed) if speed is not None else math.nan,
                        int(entry.get("run") or 0), None if dist is None else float(dist),
                        float(entry["t_start"]) - origin, t1,
                        _segments(entry.get("segments") or (), t1, origin)))
    return _consistent(sorted(laps, key=lambda lap: (lap.t_start, lap.id)), problems), problems


def _consistent(laps: list, problems: list) -> tuple[Lap, ...]:
    """The laps fit to evaluate: each inconsistency is one problem and leaves the lap out.

    A lap that ends before it starts, has a negative speed, repeats an id already listed
    (``--lap N`` would be ambiguous), or starts before the previous kept lap ends (its rows
    would count twice) is not evaluated; the earlier of two overlapping laps is kept.
    """
    kept: list = []
    seen: dict = {}
    for lap in laps:
        span = f"t = {lap.t_start:g}-{lap.t_end:g} s"
        if not lap.t_end > lap.t_start:
            why = f"ends (t = {lap.t_end:g} s) before it starts (t = {lap.t_start:g} s)"
        elif math.isfinite(lap.speed_kmh) and lap.speed_kmh < 0:
            why = f"has a negative speed ({lap.speed_kmh:g} km/h)"
        elif lap.id in seen:
            why = f"repeats the id of lap {lap.id} at t = {seen[lap.id]:g} s"
        elif kept and lap.t_start < kept[-1].t_end:
            prev = kept[-1]
            why = f"overlaps lap {prev.id} (t = {prev.t_start:g}-{prev.t_end:g} s)"
        else:
            kept.append(lap)
            seen[lap.id] = lap.t_start
            continue
        problems.append(f"lap {lap.id} ({span}) in manifest.json {why}: left out of evaluation")
    return tuple(kept)


def read_gaps(entries, origin: float = 0.0) -> tuple[tuple[Gap, ...], list[str]]:
    """The manifest's gap entries as :class:`Gap` objects, ``origin`` seconds earlier (see
    :func:`read_laps`); a malformed entry is skipped."""
    gaps, problems = [], []
    for g in entries or ():
        try:
            gaps.append(Gap(float(g["t_start"]) - origin, float(g["t_end"]) - origin,
                            int(g.get("lost_frames", 0))))
        except (KeyError, TypeError, ValueError, AttributeError):
            problems.append("a gap entry in manifest.json is malformed and was skipped")
    return tuple(sorted(gaps, key=lambda g: g.t_start)), problems
