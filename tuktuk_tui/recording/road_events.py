"""What the road did on each lap of a recording: its time history, its shocks and the segments its
motion shows, read once along the road commands' path (:func:`~tuktuk_tui.recording.lap_signals.
read_laps`), so the lap history view, the report bundle and ``tuktuk shocks`` / ``tuktuk
segments`` show the same numbers.

The numbers are ``analysis``'s: :func:`analysis.time_history.lap_time_history` (ISO 2631-1
6.3.1, 6.3.2), :func:`analysis.shock_summary.summarize_shocks` (ISO 2631-5:2018 and the shock
events) and :func:`analysis.segmentation.find_segments` + :func:`~analysis.segmentation.
reconcile`. :func:`accept_segments` writes a proposal into the manifest and keeps the helper's
marks under ``segments_marked`` (lap id → marks as they were before the first accept).
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

from tuktuk_tui.errors import InputError
from tuktuk_tui.recording.lap_signals import LapRecord, read_laps

__all__ = ["LapEvents", "RoadEvents", "lap_title", "marked_segments", "road_events",
           "road_events_or_reason",
           "accept_segments", "MARKED_KEY"]

#: Manifest field that keeps the helper's own marks of every lap whose proposal was accepted.
MARKED_KEY = "segments_marked"


@dataclass(frozen=True)
class LapEvents:
    """One lap: its samples, time history, shocks, marked segments and (when asked) proposal.

    history : :class:`analysis.time_history.TimeHistory`, or None with ``history_reason`` (a lap
        shorter than the 1 s window).
    shocks : :class:`analysis.shock_events.ShockTable` (each event with the segment it is in).
    segments : (name, t_start, t_end) of the helper's marks, each to the next mark or the lap's
        end, s from the recording's first sample.
    proposal, reconciliation : :class:`analysis.segmentation.SegmentProposal` and, when the lap
        has marks, :class:`~analysis.segmentation.Reconciliation` (None unless asked for).
    """

    lap: LapRecord
    title: str
    history: object | None
    history_reason: str
    shocks: object
    segments: tuple[tuple[str, float, float], ...]
    proposal: object | None = None
    reconciliation: object | None = None

    @property
    def t_end(self) -> float:
        """End of the lap's samples, s."""
        return self.lap.t0 + self.lap.seat.shape[0] / self.lap.fs


@dataclass(frozen=True)
class RoadEvents:
    """Every lap read (in manifest order) and the ISO 2631-5 summary over them."""

    source: str
    laps: tuple[LapEvents, ...]
    summary: object


def lap_title(lap: LapRecord) -> str:
    """``"lap 2 30 km/h"`` (``"record"`` for a file without laps): as ``tuktuk shocks`` names
    a lap."""
    if lap.lap is None:
        return "record"
    return f"lap {lap.lap}" + (f" {lap.speed_kmh:g} km/h" if lap.speed_kmh else "")


def marked_segments(marks, t_end: float) -> tuple[tuple[str, float, float], ...]:
    """(name, t_start, t_end) of each mark: a segment runs to the next mark or to ``t_end``."""
    ordered = sorted(((str(n), float(t)) for n, t in marks), key=lambda m: m[1])
    return tuple((name, t, ordered[k + 1][1] if k + 1 < len(ordered) else t_end)
                 for k, (name, t) in enumerate(ordered))


def _history(lap: LapRecord):
    from analysis.errors import AnalysisInputError
    from analysis.time_history import lap_time_history

    try:
        return lap_time_history(lap.seat, lap.fs, t0=lap.t0), ""
    except AnalysisInputError as exc:
        return None, str(exc)


def road_events(path, lap: int | None = None, *, propose: bool = False, exposure_h: float = 8.0,
                threshold: float = 2.5, min_interval_s: float = 0.5) -> RoadEvents:
    """Read a recording's laps (all, or lap id ``lap``) and evaluate each.

    Parameters
    ----------
    path : path
        Session folder or another tool's text file (:func:`read_laps`).
    lap : int, optional
        Only this lap.
    propose : bool
        Also find the segments from the motion and check the marks against them (the slowest
        step; the bundle does not need it).
    exposure_h, threshold, min_interval_s
        As ``tuktuk shocks`` (daily exposure, hours; the shock definition).
    """
    from analysis.shock_summary import LapSignal, summarize_shocks

    laps = read_laps(path, lap)
    summary = summarize_shocks(
        [LapSignal(label=lap_title(x), seat_z=x.seat[:, 2], fs=x.fs, t0=x.t0,
                   diff_z=None if x.diff is None else x.diff[:, 2], marks=x.marks)
         for x in laps],
        exposure_h=exposure_h, threshold=threshold, min_interval_s=min_interval_s)
    out = []
    for x, shocks in zip(laps, summary.laps):
        history, reason = _history(x)
        proposal = recon = None
        if propose:
            from analysis.segmentation import find_segments, reconcile

            proposal = find_segments(x.seat, x.fs, speed_kmh=x.speed_kmh, t0=x.t0)
            recon = reconcile(proposal, x.marks) if x.marks else None
        end = x.t0 + x.seat.shape[0] / x.fs
        out.append(LapEvents(lap=x, title=lap_title(x), history=history, history_reason=reason,
                             shocks=shocks.table, segments=marked_segments(x.marks, end),
                             proposal=proposal, reconciliation=recon))
    return RoadEvents(source=str(path), laps=tuple(out), summary=summary)


def accept_segments(session, lap_id: int, events: LapEvents) -> list[dict]:
    """Write the lap's proposed segments into the manifest; return the marks written.

    The helper's marks are kept first under ``segments_marked[str(lap_id)]`` (only at the first
    accept: accepting twice keeps the helper's, not the first proposal), then the lap's
    ``segments`` are replaced, both through the session's own saving methods. The marks are
    written in device seconds, as the recorder writes them (the proposal's times count from
    the recording's first sample: ``record_t0`` is added back). To go back, copy
    ``segments_marked`` of the lap into its ``segments`` (``Session.relabel_lap(lap_id,
    segments=...)``).
    """
    if events.proposal is None:
        raise InputError("no proposal for this lap yet")
    if events.reconciliation is not None:
        marks = events.reconciliation.accepted
    else:
        marks = tuple((s.label, s.t_start) for s in events.proposal.segments)
    if not marks:
        raise InputError("the proposal holds no segments; nothing to accept")
    lap = next((x for x in session.laps if x["id"] == lap_id), None)
    if lap is None:
        raise InputError(f"no lap {lap_id} in {Path(str(session.path)).name}")
    kept = dict(session.manifest.get(MARKED_KEY) or {})
    if str(lap_id) not in kept:
        kept[str(lap_id)] = lap.get("segments", [])
        session.update(**{MARKED_KEY: kept})
    written = [{"name": str(name), "t": float(t) + events.lap.record_t0} for name, t in marks]
    session.relabel_lap(lap_id, segments=written)
    return written


def road_events_or_reason(path) -> tuple[RoadEvents | None, str]:
    """:func:`road_events` of every lap, or None and why not (a report is still written
    without its shock table and time histories: one line says so)."""
    from analysis.errors import AnalysisInputError

    try:
        return road_events(path), ""
    except (InputError, AnalysisInputError) as exc:
        return None, str(exc)
