"""The comfort section: ISO 2631-1 per recording, lap and segment (slices of the
recording weighted once per gap-free stretch), repeated-run agreement, daily exposure.

Examples
--------
>>> import numpy as np
>>> from analysis.report.build import build_report
>>> from analysis.report.recording import G0, Lap, RecordingData
>>> t = np.arange(4000) / 200.0
>>> seat = np.column_stack([0.2 * np.sin(2 * np.pi * 2.0 * t), 0.1 * np.sin(2 * np.pi * 3.0 * t),
...                         G0 + 0.5 * np.sin(2 * np.pi * 1.5 * t)])
>>> data = RecordingData.from_arrays(t, seat, fs=200.0, name="demo",
...                                  laps=(Lap(1, 30.0, 1, 160.0, 0.0, 20.0),))
>>> lap = build_report(data).comfort.laps()[0]
>>> [(a.axis, a.weighting, round(a.a_w.value, 3)) for a in lap.axes]
[('x', 'Wd', 0.126), ('y', 'Wd', 0.047), ('z', 'Wk', 0.173)]
>>> round(lap.a_v.value, 3), lap.label
(0.219, 'not uncomfortable')
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from analysis.errors import AnalysisInputError
from analysis.report.recording import AXES, EvaluatedRows, Lap
from analysis.report.settings import ReportSettings
from analysis.report.values import CLAUSES, NAN, Trace, Value, _invalid, _trace, _value
from analysis.stretch_clipping import (StretchClipping, clipping_consequence, clipping_in,
                                       clipping_text)

__all__ = ["AxisComfort", "ComfortRow", "RunAgreement", "ExposureRow", "ComfortSection"]


@dataclass(frozen=True)
class AxisComfort:
    """ISO 2631-1 clause 6 quantities of one seat axis over one stretch of samples.

    ``a_w`` weighted r.m.s. (6.1), ``mtvv`` maximum transient vibration value (6.3.1, τ = 1 s),
    ``vdv`` vibration dose value (6.3.2), ``crest_factor`` (6.2.1), ``peak`` max |a_w(t)|;
    ``additional_methods_needed`` when CF > 9, MTVV/a_w > 1.5 or VDV/(a_w·T^¼) > 1.75
    (6.2.1, 6.3.3); ``reasons`` says which fired, or why the axis was not evaluated.
    """

    axis: str
    weighting: str
    a_w: Value
    mtvv: Value
    vdv: Value
    crest_factor: Value
    peak: Value
    additional_methods_needed: bool
    reasons: tuple[str, ...] = ()


@dataclass(frozen=True)
class ComfortRow:
    """Comfort of one stretch: the whole recording, a lap, or one segment of a lap.

    ``scope`` is ``"recording"``, ``"lap"`` or ``"segment"``; ``lap_id``, ``speed_kmh`` and
    ``run`` are None for the whole recording, ``segment`` is None except for segments.
    ``a_v`` is the total value (ISO 2631-1 6.5, k = 1 for comfort), ``label`` the Annex C
    reaction the paper uses (first band whose upper edge is not below a_v) and
    ``labels_overlap`` every Annex C band containing a_v (the bands overlap by design).
    ``clipping`` the clipped samples per sensor inside the stretch (the recording's one
    clipping check, :func:`analysis.stretch_clipping.clipping_in`): when the seat's is not
    empty, its a_w, MTVV, VDV, crest factor, peak and a_v are lower bounds.
    """

    scope: str
    lap_id: int | None
    segment: str | None
    speed_kmh: float | None
    run: int | None
    trace: Trace
    axes: tuple[AxisComfort, ...]
    a_v: Value
    label: str
    labels_overlap: tuple[str, ...]
    clipping: tuple[StretchClipping, ...] = ()

    def axis(self, name: str) -> AxisComfort | None:
        """The :class:`AxisComfort` of axis ``name`` (x, y, z), or None if not recorded."""
        for item in self.axes:
            if item.axis == name:
                return item
        return None


@dataclass(frozen=True)
class RunAgreement:
    """Agreement of repeated runs at one speed, over the lap or one segment.

    ``spread`` = (max − min) / mean of ``values``; ``flagged`` when it exceeds the threshold
    (10 % by default).
    """

    speed_kmh: float
    segment: str | None
    metric: str
    runs: tuple[int, ...]
    lap_ids: tuple[int, ...]
    values: tuple[float, ...]
    spread: float
    threshold: float
    flagged: bool


@dataclass(frozen=True)
class ExposureRow:
    """Driver exposure for driving like the laps at one speed (or all laps: speed None).

    ``a_w_axes`` are the energy-equivalent a_w of x, y, z over the laps (ISO 2631-1 B.3);
    A(8) uses the highest of 1.4·a_wx, 1.4·a_wy, a_wz (Directive 2002/44/EC Annex A).
    ``a8_per_hour`` is A(8) for one hour of such driving a day; ``hours_to_action`` and
    ``hours_to_limit`` the daily driving time at which A(8) reaches 0.5 and 1.15 m/s².
    ``vdv_hours_to_action`` / ``vdv_hours_to_limit`` the same from VDV (9.1 / 21 m/s^1.75).
    """

    speed_kmh: float | None
    lap_ids: tuple[int, ...]
    driving_s: float
    a_w_axes: tuple[Value, ...]
    dominant_axis: str
    a8_per_hour: Value
    hours_to_action: Value
    hours_to_limit: Value
    vdv_hours_to_action: Value
    vdv_hours_to_limit: Value


@dataclass(frozen=True)
class ComfortSection:
    """Comfort per recording, lap and segment, run agreement, and driver exposure.

    ``method`` says how the numbers were computed (projection, weighting, slicing), in words.
    """

    available: bool
    reason: str
    rows: tuple[ComfortRow, ...]
    agreement: tuple[RunAgreement, ...]
    exposure: tuple[ExposureRow, ...]
    method: str = ""

    def laps(self) -> tuple[ComfortRow, ...]:
        """Only the per-lap rows."""
        return tuple(r for r in self.rows if r.scope == "lap")


@dataclass(frozen=True)
class _Stretch:
    scope: str
    lap: Lap | None
    segment: str | None
    sl: slice
    #: (t_start, t_end) of the lap or segment, in the recorded rows' time base.
    span: tuple[float, float] = (-math.inf, math.inf)


def _stretch_label(stretch: _Stretch) -> str:
    """How a warning names a stretch: 'the recording', 'lap 3', "lap 3 segment 'left curve 1'"."""
    if stretch.lap is None:
        return "the recording"
    if stretch.segment is None:
        return f"lap {stretch.lap.id}"
    return f"lap {stretch.lap.id} segment '{stretch.segment}'"


def _stretches(data: EvaluatedRows, settings: ReportSettings) -> list[_Stretch]:
    out = [_Stretch("recording", None, None, slice(0, data.n_samples))]
    for lap in data.laps:
        out.append(_Stretch("lap", lap, None, data.index_range(lap.t_start, lap.t_end),
                            (lap.t_start, lap.t_end)))
        if settings.segments:
            for seg in lap.segments:
                out.append(_Stretch("segment", lap, seg.name,
                                    data.index_range(seg.t_start, seg.t_end),
                                    (seg.t_start, seg.t_end)))
    return out


@dataclass(frozen=True)
class _Weighted:
    """The seat (vertical frame) and each axis weighted once per continuous stretch."""

    seat: np.ndarray
    axes: dict
    breaks: tuple[int, ...]


def _weighted_seat(data: EvaluatedRows, settings: ReportSettings) -> _Weighted:
    from analysis import iso2631

    seat, breaks = data.seat, data.breaks
    axes = {}
    for axis in data.seat_axes():
        i = AXES.index(axis)
        axes[axis] = iso2631.weight_continuous(seat[:, i], data.fs, "Wk" if axis == "z" else "Wd",
                                               breaks=breaks, tau_s=settings.running_rms_tau_s)
    return _Weighted(seat, axes, breaks)


def _slice_note(data: EvaluatedRows, w, sl: slice, where: str) -> str:
    """How a number was computed: which continuous stretch was weighted, sliced to what."""
    parts = [f"{data.t[a]:.1f}–{data.t[b - 1]:.1f} s" for a, b in w.stretches_in(sl)]
    if not parts:
        return ""
    what = "stretch" if len(parts) == 1 else "stretches"
    return f"weighted over the continuous {what} {', '.join(parts)}, sliced to {where}"


def _axis_comfort(data, sl, axis, settings, weighted: _Weighted,
                  where: str = "this stretch") -> tuple[AxisComfort | None, tuple[str, ...]]:
    from analysis import iso2631

    i = AXES.index(axis)
    x = weighted.seat[sl, i]
    w_name = "Wk" if axis == "z" else "Wd"
    tr = _trace(data, sl, "seat", w_name, "")

    def mk(key, name, unit, value, note=""):
        t = Trace(tr.t_start, tr.t_end, tr.n_samples, tr.sensor, tr.weighting, CLAUSES[key])
        return _value(name, value, unit, t, note)

    def bad(note):
        vals = [mk(k, f"{k}_{axis}", u, NAN, note) for k, u in (
            ("a_w", "m/s²"), ("mtvv", "m/s²"), ("vdv", "m/s^1.75"), ("crest_factor", "1"),
            ("peak", "m/s²"))]
        # Not a warning here: the row's builder names the stretch in it (see _comfort_row).
        return AxisComfort(axis, w_name, *vals, False, (note,)), ()

    if x.size == 0:
        return bad("no samples in this stretch")
    n_nan = int(np.count_nonzero(~np.isfinite(x)))
    if n_nan:
        return bad(f"{n_nan} missing samples on seat {axis}: not evaluated")
    w = weighted.axes[axis]
    try:
        # Sliced out of the signal weighted over the whole continuous stretch (no filter
        # start-up or FFT padding at the slice's edges); MTVV from the stretch's running r.m.s.
        ev = iso2631.evaluate_weighted(w.weighted[sl], data.fs, axis=axis, weighting=w_name,
                                       running=w.running(sl), unweighted=x,
                                       tau_s=settings.running_rms_tau_s)
    except AnalysisInputError as exc:
        return bad(str(exc))
    how = _slice_note(data, w, sl, where)
    note = "; ".join(ev.reasons)
    cf_note = "; ".join(p for p in (note, how) if p)
    return (
        AxisComfort(
            axis,
            w_name,
            mk("a_w", f"a_w{axis}", "m/s²", ev.weighted_rms, how),
            mk("mtvv", f"mtvv_{axis}", "m/s²", ev.mtvv,
               how + ("; " if how else "") + "max of the stretch's running r.m.s. over the slice"),
            mk("vdv", f"vdv_{axis}", "m/s^1.75", ev.vdv, how),
            mk("crest_factor", f"crest_factor_{axis}", "1", ev.crest_factor, cf_note),
            mk("peak", f"peak_{axis}", "m/s²", ev.peak, how),
            ev.additional_methods_needed,
            tuple(ev.reasons),
        ),
        tuple(ev.warnings),
    )


def _comfort_row(data, stretch: _Stretch, settings, weighted: _Weighted) -> tuple[ComfortRow, list[str]]:
    from analysis import iso2631

    sl = stretch.sl
    axes, warnings = [], []
    where = _stretch_label(stretch)
    for axis in data.seat_axes():
        ac, w = _axis_comfort(data, sl, axis, settings, weighted, where)
        axes.append(ac)
        warnings.extend(w)
    for note in dict.fromkeys(a.a_w.note for a in axes if not a.a_w.valid):
        warnings.append(f"{where}: not evaluated: {note}")
    tr = _trace(data, sl, "seat", "Wd x, Wd y, Wk z", CLAUSES["a_v"])
    have = {a.axis: a for a in axes if a.a_w.valid}
    if all(a in have for a in AXES):
        tv = iso2631.total_value([have[a].a_w.value for a in AXES],
                                 [iso2631.K_FACTORS["comfort_seat"][a][0] for a in AXES])
        a_v = _value("a_v", tv.value, "m/s²", tr)
    else:
        missing = ", ".join(a for a in AXES if a not in have)
        a_v = _invalid("a_v", "m/s²", tr, f"total value needs x, y and z; missing {missing}")
    # The Annex C label is read off a_v; with only z, the reaction to a_wz is shown and said so.
    basis = a_v.value if a_v.valid else (have["z"].a_w.value if "z" in have else NAN)
    if math.isfinite(basis):
        reaction = iso2631.comfort_reaction(basis)
        label = reaction.label if a_v.valid else f"{reaction.label} (from a_wz only)"
        overlap = reaction.bands
    else:
        label, overlap = "not evaluated", ()
    lap = stretch.lap
    sl_n = stretch.sl.stop - stretch.sl.start
    # From the recording's one clipping check (the recording's own is in its warnings).
    clipping = clipping_in(data.clipped, *stretch.span, sl_n / data.fs)
    if clipping and stretch.scope == "lap":
        warnings.append(f"{where}: clipped: {clipping_text(clipping)} at the rail: "
                        f"{clipping_consequence(clipping)}")
    row = ComfortRow(
        scope=stretch.scope,
        lap_id=None if lap is None else lap.id,
        segment=stretch.segment,
        speed_kmh=None if lap is None else lap.speed_kmh,
        run=None if lap is None else lap.run,
        trace=_trace(data, sl, "seat", "Wd x, Wd y, Wk z", "ISO 2631-1:1997 clause 6"),
        axes=tuple(axes),
        a_v=a_v,
        label=label,
        labels_overlap=tuple(overlap),
        clipping=clipping,
    )
    return row, warnings


def _agreement(rows: list[ComfortRow], settings: ReportSettings) -> tuple[RunAgreement, ...]:
    """Repeated runs at one speed: spread (max − min)/mean of a_v (or a_wz) per lap and segment."""
    out = []
    groups: dict[tuple[float, str | None], list[ComfortRow]] = {}
    for r in rows:
        if r.scope in ("lap", "segment"):
            groups.setdefault((r.speed_kmh, r.segment), []).append(r)
    for (speed, segment), members in sorted(groups.items(), key=lambda kv: (kv[0][0], kv[0][1] or "")):
        for metric in ("a_v", "a_wz"):
            vals = []
            for r in sorted(members, key=lambda r: (r.run, r.lap_id)):
                if metric == "a_v":
                    v = r.a_v
                else:
                    z = r.axis("z")
                    v = z.a_w if z else None
                if v is not None and v.valid:
                    vals.append((r.run, r.lap_id, v.value))
            if len({run for run, _, _ in vals}) < 2:
                continue
            values = tuple(v for _, _, v in vals)
            mean = float(np.mean(values))
            spread = (max(values) - min(values)) / mean if mean > 0 else NAN
            out.append(
                RunAgreement(
                    speed_kmh=speed,
                    segment=segment,
                    metric=metric,
                    runs=tuple(run for run, _, _ in vals),
                    lap_ids=tuple(lap_id for _, lap_id, _ in vals),
                    values=values,
                    spread=spread,
                    threshold=settings.agreement_threshold,
                    flagged=bool(spread > settings.agreement_threshold),
                )
            )
    return tuple(out)


def _exposure(data, rows: list[ComfortRow], settings) -> tuple[ExposureRow, ...]:
    """A(8) per hour of driving like the laps (per speed and all laps), Directive 2002/44/EC."""
    from analysis import iso2631

    laps = [r for r in rows if r.scope == "lap"]
    groups: list[tuple[float | None, list[ComfortRow]]] = []
    for speed in sorted({r.speed_kmh for r in laps}):
        groups.append((speed, [r for r in laps if r.speed_kmh == speed]))
    if len(groups) > 1:
        groups.append((None, laps))
    out = []
    for speed, members in groups:
        durations = np.array([r.trace.n_samples / data.fs for r in members])
        total_s = float(durations.sum())
        if total_s <= 0:
            continue
        tr = Trace(min(r.trace.t_start for r in members), max(r.trace.t_end for r in members),
                   sum(r.trace.n_samples for r in members), "seat", "Wd x, Wd y, Wk z",
                   CLAUSES["a_w_equivalent"])
        a_w, vdv, a_w_values = {}, {}, []
        for axis in AXES:
            parts = [(r.axis(axis), d) for r, d in zip(members, durations)]
            if all(p is not None and p.a_w.valid for p, _ in parts):
                # B.3: a_w,e = sqrt(sum a_wi² T_i / sum T_i); VDV_tot = (sum VDV_i^4)^(1/4) (6.3.2)
                a_w[axis] = math.sqrt(sum(p.a_w.value ** 2 * d for p, d in parts) / total_s)
                vdv[axis] = iso2631.combine_vdv([p.vdv.value for p, _ in parts])
                a_w_values.append(_value(f"a_w{axis}_equivalent", a_w[axis], "m/s²", tr))
            else:
                a_w_values.append(_invalid(f"a_w{axis}_equivalent", "m/s²", tr,
                                           f"seat {axis} not recorded or not evaluated"))
        lap_ids = tuple(r.lap_id for r in members)
        tr8 = Trace(tr.t_start, tr.t_end, tr.n_samples, "seat", "Wd x, Wd y, Wk z", CLAUSES["a8"])
        trh = Trace(tr.t_start, tr.t_end, tr.n_samples, "seat", "Wd x, Wd y, Wk z", CLAUSES["hours_eu"])
        trv = Trace(tr.t_start, tr.t_end, tr.n_samples, "seat", "Wd x, Wd y, Wk z", CLAUSES["hours_vdv"])
        if not a_w:
            note = "no seat axis evaluated"
            out.append(ExposureRow(speed, lap_ids, total_s, tuple(a_w_values), "",
                                   _invalid("a8_per_hour", "m/s²", tr8, note),
                                   _invalid("hours_to_action", "h", trh, note),
                                   _invalid("hours_to_limit", "h", trh, note),
                                   _invalid("vdv_hours_to_action", "h", trv, note),
                                   _invalid("vdv_hours_to_limit", "h", trv, note)))
            continue
        ex = iso2631.daily_exposure(a_w, vdv, total_s, daily_exposure_h=1.0)
        note = "" if len(a_w) == 3 else (
            f"only {', '.join(a_w)} recorded: A(8) is a lower bound (needs x, y, z)")
        out.append(
            ExposureRow(
                speed_kmh=speed,
                lap_ids=lap_ids,
                driving_s=total_s,
                a_w_axes=tuple(a_w_values),
                dominant_axis=ex.dominant_axis,
                a8_per_hour=_value("a8_per_hour", ex.a8_per_hour, "m/s²", tr8, note),
                hours_to_action=_value("hours_to_action", ex.hours_to_action, "h", trh, note),
                hours_to_limit=_value("hours_to_limit", ex.hours_to_limit, "h", trh, note),
                vdv_hours_to_action=_value("vdv_hours_to_action", ex.hours_to_vdv_action, "h", trv, note),
                vdv_hours_to_limit=_value("vdv_hours_to_limit", ex.hours_to_vdv_limit, "h", trv, note),
            )
        )
    return tuple(out)


def _comfort(data, settings) -> tuple[ComfortSection, list[str]]:
    rows, warnings = [], []
    if "z" not in data.seat_axes():
        reason = "the seat z axis was not recorded: no ISO 2631-1 comfort evaluation"
        return ComfortSection(False, reason, (), (), ()), [reason]
    weighted = _weighted_seat(data, settings)
    for stretch in _stretches(data, settings):
        row, w = _comfort_row(data, stretch, settings, weighted)
        rows.append(row)
        for item in w:
            if item not in warnings:
                warnings.append(item)
    return (
        ComfortSection(True, "", tuple(rows), _agreement(rows, settings),
                       _exposure(data, rows, settings), _comfort_method(data, weighted, settings)),
        warnings,
    )


def _comfort_method(data: EvaluatedRows, weighted: _Weighted, settings: ReportSettings) -> str:
    """The comfort section's method text: projection once, weighting once per stretch, slices."""
    n = 1 + len(weighted.breaks)
    gaps = ("one continuous stretch (no gap longer than the cut threshold)" if n == 1 else
            f"{n} continuous stretches, split at the recorded gaps longer than the cut threshold")
    return (
        "Gravity is projected out once for the whole recording (the seat's measured vertical; the "
        "mount is fixed, and a vertical measured per curve would tilt with the centripetal "
        f"acceleration). Each seat axis is weighted (Wd x, y; Wk z) once per continuous stretch "
        f"- here {gaps}; a filter never runs across a gap - and every lap and segment is a slice "
        "of that weighted signal: a_w, VDV, peak and crest factor over the slice's samples, MTVV "
        f"the maximum of the stretch's running r.m.s. (linear, tau = {settings.running_rms_tau_s:g}"
        " s) over the slice's times. Weighting a 2-16 s segment on its own would add the 0.4 Hz "
        "high-pass's start-up and the FFT padding at its edges. `tuktuk analyze --lap N` slices "
        "the same way and gives the same numbers."
    )
