"""Build a :class:`analysis.report.Report` from a :class:`analysis.report.RecordingData`.

The numbers come from the owners' modules -- ISO 2631-1 quantities from
:mod:`analysis.iso2631`, spectra from :mod:`analysis.stretches` (Welch over segments inside each
gap-free stretch of the laps, never across a lap junction or a gap; :mod:`analysis.spectra`'s
estimators and peak finder), the identified suspension from
:mod:`analysis.identification`, model frequencies from :mod:`analysis.quarter_car`, the
recommended suspension from :mod:`analysis.tuning` -- and this module only chooses the
stretches (recording, lap, segment, speed), wraps each number with its
:class:`~analysis.report.Trace`, and compares (repeated runs, model vs measurement).

Use :func:`analysis.report.build_report`; this module is its implementation.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from analysis import __version__ as _analysis_version
from analysis.errors import AnalysisInputError
from analysis.report import (
    AXES,
    AxisComfort,
    ComfortRow,
    ComfortSection,
    DataQualitySection,
    EvaluatedRows,
    ExposureRow,
    FileHash,
    Lap,
    LapQuality,
    MetricValidity,
    ModalCheck,
    ModalSection,
    Provenance,
    RecordingData,
    Report,
    ReportSettings,
    RunAgreement,
    SpectraSection,
    SpeedSpectrum,
    Trace,
    TuningRow,
    TuningSection,
    Value,
)

__all__ = ["build", "CLAUSES"]

NAN = float("nan")

#: The clause or equation behind each kind of number (also listed in the provenance).
CLAUSES: dict[str, str] = {
    "a_w": "ISO 2631-1:1997 6.1 Eq. (1), weighted r.m.s.",
    "mtvv": "ISO 2631-1:1997 6.3.1 Eqs. (2), (4): max running r.m.s., linear, tau = 1 s",
    "vdv": "ISO 2631-1:1997 6.3.2 Eq. (5)",
    "crest_factor": "ISO 2631-1:1997 6.2.1: max|a_w(t)| / a_w",
    "peak": "ISO 2631-1:1997 6.2.1: max|a_w(t)| of the weighted signal",
    "a_v": "ISO 2631-1:1997 6.5 Eq. (10), comfort k = 1, 1, 1 (8.2.2)",
    "label": "ISO 2631-1:1997 Annex C (public transport), first band whose upper edge >= a_v",
    "a_w_equivalent": "ISO 2631-1:1997 Annex B Eq. (B.3): energy-equivalent a_w over the laps",
    "a8": "Directive 2002/44/EC Annex A: A(8) = max(1.4 a_wx, 1.4 a_wy, a_wz) sqrt(T / 8 h)",
    "hours_eu": "Directive 2002/44/EC Art. 3: action 0.5, limit 1.15 m/s²; T = 8 h (value / k a_w)²",
    "hours_vdv": "Directive 2002/44/EC Art. 3: VDV action 9.1, limit 21 m/s^1.75; VDV ~ T^(1/4)",
    "sprung_peak": "Welch PSD of seat z over segments inside each gap-free stretch (never across "
                   "a lap junction or a gap), averaged by segment count; peak in the sprung band, "
                   "parabolic interpolation",
    "unsprung_peak": "Welch PSD of differential z over segments inside each gap-free stretch, "
                     "averaged by segment count; peak in the unsprung band",
    "transmissibility": "H1 = G_xy / G_xx (differential -> seat), coherence |G_xy|² / (G_xx G_yy); "
                        "G averaged over the segments of every gap-free stretch, then divided",
    "identified": "fit of eq. 4 transmissibility (C_s s + k_s)/(m_s s² + C_s s + k_s) to H1 "
                  "averaged over segments inside each gap-free stretch",
    "model_frequency": "undamped natural frequencies, det(K - w² M) = 0 (paper eq. 36)",
    "modal_check": "paper section III.C: model within 10 % of the measured natural frequency",
    "tuning": "sprung mass driven by the measured differential acceleration (eq. 4)",
}


# --------------------------------------------------------------------------- helpers


def _trace(data: EvaluatedRows, sl: slice, sensor: str, weighting: str, clause: str) -> Trace:
    n = max(0, sl.stop - sl.start)
    t0 = float(data.t[sl.start]) if n else NAN
    t1 = float(data.t[sl.stop - 1]) if n else NAN
    return Trace(t0, t1, n, sensor, weighting, clause)


def _value(name: str, value: float, unit: str, trace: Trace, note: str = "") -> Value:
    value = float(value)
    valid = math.isfinite(value)
    return Value(name, value if valid else NAN, unit, trace, valid, note)


def _invalid(name: str, unit: str, trace: Trace, note: str) -> Value:
    return Value(name, NAN, unit, trace, False, note)


@dataclass(frozen=True)
class _Stretch:
    scope: str
    lap: Lap | None
    segment: str | None
    sl: slice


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
        out.append(_Stretch("lap", lap, None, data.index_range(lap.t_start, lap.t_end)))
        if settings.segments:
            for seg in lap.segments:
                out.append(_Stretch("segment", lap, seg.name, data.index_range(seg.t_start, seg.t_end)))
    return out


# --------------------------------------------------------------------------- comfort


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


# --------------------------------------------------------------------------- spectra


def _speed_groups(data: EvaluatedRows) -> list[tuple[float | None, tuple[Lap, ...]]]:
    if not data.laps:
        return [(None, ())]
    speeds = sorted({lap.speed_kmh for lap in data.laps})
    return [(s, tuple(lap for lap in data.laps if lap.speed_kmh == s)) for s in speeds]


def _pieces(data: EvaluatedRows, laps: tuple[Lap, ...], sensors: tuple[str, ...]):
    """Gap-free pieces of the laps (the whole recording when there are none) for spectra.

    Each lap is its own stretch (laps are never joined end to end), cut at the recorded gaps
    longer than the cut threshold (:func:`analysis.preprocess.continuous_breaks`, the same
    stretches the comfort weighting runs over) and at rows where a ``sensors`` z value is
    missing. Returns a tuple of :class:`analysis.stretches.Piece`.
    """
    from analysis import stretches

    finite = np.ones(data.n_samples, bool)
    for sensor in sensors:
        arr = data.seat if sensor == "seat" else data.diff
        finite &= np.isfinite(arr[:, 2])
    breaks = data.breaks
    if laps:
        ranges = [data.index_range(lap.t_start, lap.t_end) for lap in laps]
        labels = [f"lap {lap.id}" for lap in laps]
    else:
        ranges, labels = [slice(0, data.n_samples)], ["the recording"]
    return stretches.split_pieces(ranges, breaks=breaks, finite=finite, labels=labels, t=data.t)


def _plan_trace(data: EvaluatedRows, plan, sensor: str, clause: str) -> Trace:
    """The samples a per-stretch estimate used: first to last row of its pieces, their count."""
    if not plan.used:
        return Trace(NAN, NAN, 0, sensor, "none", clause)
    t0 = min(float(data.t[p.start]) for p in plan.used)
    t1 = max(float(data.t[p.stop - 1]) for p in plan.used)
    return Trace(t0, t1, plan.n_samples_used, sensor, "none", clause)


def _skipped_warnings(tag: str, plans: list[tuple[str, object]]) -> list[str]:
    """One warning per distinct set of pieces left out as shorter than one Welch segment."""
    groups: dict[tuple, list[str]] = {}
    for what, plan in plans:
        if plan is None or not plan.skipped:
            continue
        key = (plan.nperseg, plan.resolution_hz, tuple((p.label, p.n_samples) for p in plan.skipped))
        groups.setdefault(key, []).append(what)
    out = []
    for (nper, res, skipped), whats in groups.items():
        n = len(skipped)
        out.append(f"{tag} {' and '.join(whats)}: {n} stretch{'es' if n != 1 else ''} shorter "
                   f"than one {nper}-sample Welch segment ({res:.3g} Hz) left out: "
                   + ", ".join(f"{label} ({k} samples)" for label, k in skipped))
    return out


#: The spectra's method text (each SpeedSpectrum's trace clause).
SPECTRA_METHOD = ("Welch, Hann, 50 % overlap, each segment's mean removed; segments lie inside "
                  "one gap-free stretch (a lap, or the part of a lap between gaps) and never "
                  "cross a lap junction or a gap; the stretches' spectra are averaged weighted "
                  "by their number of segments (H1 and coherence: auto- and cross-spectra "
                  "averaged over the same segments, then divided); a stretch shorter than one "
                  "segment is left out and listed in the warnings")


def _speed_spectrum(data, speed, laps, settings) -> tuple[SpeedSpectrum, list[str]]:
    from analysis import stretches

    warnings: list[str] = []
    tag = "the recording" if speed is None else f"{speed:g} km/h"
    fmax = min(settings.spectrum_max_hz, data.fs / 2)
    nf, plan_seat = stretches.natural_frequency_peaks(
        data.seat[:, 2], data.fs, _pieces(data, laps, ("seat",)),
        resolution_hz=settings.psd_resolution_hz, sprung_band_hz=settings.sprung_band_hz,
        unsprung_band_hz=settings.unsprung_band_hz)
    tr_seat = _plan_trace(data, plan_seat, "seat", CLAUSES["sprung_peak"])
    keep = nf.spectrum.frequency_hz <= fmax
    freq = nf.spectrum.frequency_hz[keep]
    psd_seat = nf.spectrum.psd[keep]
    sp = nf.sprung
    how_seat = plan_seat.describe()
    sprung = (_value("sprung_peak_hz", sp.frequency_hz, "Hz", tr_seat,
                     ("at the band edge: a slope, not a resonance" if sp.at_band_edge else
                      f"resolution {sp.resolution_hz:.3g} Hz") + "; " + how_seat)
              if sp is not None else _invalid("sprung_peak_hz", "Hz", tr_seat,
                                              "; ".join(nf.warnings + (how_seat,))))
    psd_diff: tuple[float, ...] = ()
    t_f: tuple[float, ...] = ()
    t_mag: tuple[float, ...] = ()
    t_coh: tuple[float, ...] = ()
    plan_diff = plan_t = None
    if "z" in data.diff_axes():
        nfd, plan_diff = stretches.natural_frequency_peaks(
            data.diff[:, 2], data.fs, _pieces(data, laps, ("diff",)),
            resolution_hz=settings.psd_resolution_hz, sprung_band_hz=settings.sprung_band_hz,
            unsprung_band_hz=settings.unsprung_band_hz)
        tr_diff = _plan_trace(data, plan_diff, "diff", CLAUSES["unsprung_peak"])
        # Same segment length as the seat's (same rows unless one sensor missed samples): the
        # two PSDs share the frequency axis of the table.
        psd_diff = tuple(float(v) for v in nfd.spectrum.psd[:len(freq)]) \
            if plan_diff.nperseg == plan_seat.nperseg else tuple(
                float(v) for v in np.interp(freq, nfd.spectrum.frequency_hz, nfd.spectrum.psd))
        up = nfd.unsprung
        how_diff = plan_diff.describe()
        unsprung = (_value("unsprung_peak_hz", up.frequency_hz, "Hz", tr_diff,
                           ("at the band edge: a slope, not a resonance" if up.at_band_edge else
                            f"resolution {up.resolution_hz:.3g} Hz") + "; " + how_diff)
                    if up is not None else _invalid("unsprung_peak_hz", "Hz", tr_diff,
                                                    "; ".join(nfd.warnings + (how_diff,))))
        st = stretches.transmissibility(data.diff[:, 2], data.seat[:, 2], data.fs,
                                        _pieces(data, laps, ("seat", "diff")),
                                        resolution_hz=settings.transmissibility_resolution_hz)
        tm, plan_t = st.result, st.plan
        tr_t = _plan_trace(data, plan_t, "seat+diff", CLAUSES["transmissibility"])
        keep_t = tm.frequency_hz <= fmax
        t_f = tuple(float(v) for v in tm.frequency_hz[keep_t])
        t_mag = tuple(float(v) for v in tm.magnitude[keep_t])
        t_coh = tuple(float(v) for v in tm.coherence[keep_t])
        if sprung.valid:
            i = int(np.argmin(np.abs(tm.frequency_hz - sprung.value)))
            t_at = _value("transmissibility_at_sprung", tm.magnitude[i], "1", tr_t,
                          f"coherence {tm.coherence[i]:.2f} at {tm.frequency_hz[i]:.2f} Hz; "
                          + plan_t.describe())
        else:
            t_at = _invalid("transmissibility_at_sprung", "1", tr_t, "no sprung peak")
    else:
        tr_diff = Trace(tr_seat.t_start, tr_seat.t_end, 0, "diff", "none", CLAUSES["unsprung_peak"])
        unsprung = _invalid("unsprung_peak_hz", "Hz", tr_diff, "differential z not recorded")
        t_at = _invalid("transmissibility_at_sprung", "1",
                        Trace(tr_seat.t_start, tr_seat.t_end, 0, "seat+diff", "none",
                              CLAUSES["transmissibility"]), "differential z not recorded")
    warnings += _skipped_warnings(f"spectra of {tag}:", [("seat PSD", plan_seat),
                                                        ("differential PSD", plan_diff),
                                                        ("transmissibility", plan_t)])
    return SpeedSpectrum(
        speed_kmh=speed,
        lap_ids=tuple(lap.id for lap in laps),
        trace=Trace(tr_seat.t_start, tr_seat.t_end, tr_seat.n_samples,
                    "seat+diff" if psd_diff else "seat", "none", SPECTRA_METHOD),
        frequency_hz=tuple(float(v) for v in freq),
        psd_seat_z=tuple(float(v) for v in psd_seat),
        psd_diff_z=psd_diff,
        sprung_peak_hz=sprung,
        unsprung_peak_hz=unsprung,
        transmissibility_frequency_hz=t_f,
        transmissibility=t_mag,
        coherence=t_coh,
        transmissibility_at_sprung=t_at,
    ), warnings


def _spectra(data, settings) -> tuple[SpectraSection, list[str]]:
    if "z" not in data.seat_axes():
        reason = "the seat z axis was not recorded"
        return SpectraSection(False, reason, ()), []
    out, warnings = [], []
    for speed, laps in _speed_groups(data):
        try:
            ss, w = _speed_spectrum(data, speed, laps, settings)
            out.append(ss)
            warnings += w
        except AnalysisInputError as exc:
            tag = "the recording" if speed is None else f"{speed:g} km/h"
            warnings.append(f"spectra of {tag} not evaluated: {exc}")
    if not out:
        return SpectraSection(False, "; ".join(warnings) or "no stretch long enough", ()), warnings
    return SpectraSection(True, "", tuple(out)), warnings


# --------------------------------------------------------------------------- modal


def _measured_range(spectra_section: SpectraSection, attr: str) -> tuple[tuple[float, float], Value | None]:
    """(low, high) of one peak over the speeds, and the first valid peak's Value."""
    vals = [getattr(s, attr) for s in spectra_section.speeds if getattr(s, attr).valid]
    if not vals:
        return (NAN, NAN), None
    return (min(v.value for v in vals), max(v.value for v in vals)), vals[0]


def _modal(data, settings, spectra_section: SpectraSection) -> tuple[ModalSection, list[str]]:
    """The paper's check (section III.C): model natural frequencies within 10 % of measured."""
    from analysis import modal, quarter_car
    from analysis.parameters import QuarterCarParameters, quarter_car_preset

    warnings: list[str] = []
    if not spectra_section.available:
        return ModalSection(False, "no spectra: " + spectra_section.reason, (), (), ""), warnings
    body_range, body_v = _measured_range(spectra_section, "sprung_peak_hz")
    wheel_range, wheel_v = _measured_range(spectra_section, "unsprung_peak_hz")
    # Identification uses the speed group with the most samples (the 1,200 s straight run
    # when there is one): the finest transmissibility.
    best = max(spectra_section.speeds, key=lambda s: s.trace.n_samples)
    identified: list[Value] = []
    models: list[QuarterCarParameters] = []
    for name in settings.model_presets:
        try:
            models.append(quarter_car_preset(name))
        except AnalysisInputError as exc:
            warnings.append(f"model preset {name!r}: {exc}")
    if "z" in data.diff_axes():
        fit, note, pieces = _identify(data, best, settings)
        if fit is not None:
            tr = Trace(min(float(data.t[p.start]) for p in pieces),
                       max(float(data.t[p.stop - 1]) for p in pieces),
                       sum(p.n_samples for p in pieces), "seat+diff", "none", CLAUSES["identified"])
            how = next((n for n in fit.notes if n.startswith("H1 and coherence averaged")), "")
            speed = "" if best.speed_kmh is None else f" at {best.speed_kmh:g} km/h"
            how += f"; stretches{speed}: {', '.join(p.label for p in pieces)}"
            identified = [
                _value("k_s", fit.k_s, "N/m", tr,
                       f"± {fit.k_s_std:.3g}; m_s = {fit.m_s:g} kg assumed; {how}"),
                _value("C_s", fit.C_s, "N·s/m", tr, f"± {fit.C_s_std:.3g}"),
                _value("k_t", fit.k_t if fit.k_t is not None else NAN, "N/m", tr,
                       f"± {fit.k_t_std:.3g}; m_u = {fit.m_u:g} kg assumed" if fit.k_t_std is not None
                       else "not identified: " + "; ".join(n for n in fit.notes if "k_t" in n)),
                _value("xi_s", fit.xi_s, "1", tr, "C_s / (2 sqrt(k_s m_s))"),
                _value("m_s", fit.m_s, "kg", tr, "assumed (Table II)"),
                _value("m_u", fit.m_u, "kg", tr, "assumed (Table II)"),
                _value("f_body_identified", fit.f_body_hz, "Hz", tr, "sqrt(k_s / m_s) / 2 pi"),
                _value("mean_coherence", fit.mean_coherence, "1", tr,
                       f"band {fit.band_hz[0]:g}-{fit.band_hz[1]:g} Hz; {how}"),
            ]
            if fit.k_t is not None:
                models.append(QuarterCarParameters(m_s=fit.m_s, m_u=fit.m_u, k_s=fit.k_s,
                                                   k_t=fit.k_t, C_s=fit.C_s, name="identified"))
        else:
            warnings.append(f"identification not possible: {note}")
    if body_v is None or wheel_v is None:
        missing = "sprung (seat)" if body_v is None else "unsprung (differential)"
        return ModalSection(True, "", tuple(identified), (),
                            f"the 10 % rule cannot be checked: no {missing} peak measured"), warnings
    checks, verdicts = [], []
    trm = Trace(NAN, NAN, 0, "model", "none", CLAUSES["model_frequency"])
    for p in models:
        try:
            if not min(quarter_car.modes(p).undamped_hz) > 0:
                # A fit that ran into k_s -> 0 (seat and differential unrelated) has no body
                # mode: the 10 % rule has nothing to compare.
                raise AnalysisInputError("a natural frequency of the model is 0 Hz")
            vc = modal.validation_check(p, (body_range, wheel_range), tolerance=settings.modal_tolerance)
        except AnalysisInputError as exc:
            warnings.append(f"modal check of {p.name}: {exc}")
            continue
        verdicts.append((p.name, vc.verdict))
        for i, (mode, meas_v, rng) in enumerate((("body (sprung)", body_v, body_range),
                                                 ("wheel (unsprung)", wheel_v, wheel_range))):
            meas = Value(f"{mode.split()[0]}_measured_hz", math.sqrt(rng[0] * rng[1]), "Hz",
                         meas_v.trace, True, f"range {rng[0]:.3f}-{rng[1]:.3f} Hz over the speeds")
            model_v = _value(f"{mode.split()[0]}_model_hz", vc.model_hz[i], "Hz", trm,
                             f"{p.name}: k_s {p.k_s:.4g}, k_t {p.k_t:.4g}, m_s {p.m_s:g}, m_u {p.m_u:g}")
            pred_ok = abs(vc.predicted_deviation[i]) <= vc.tolerance and not vc.predicted_at_band_edge[i]
            checks.append(ModalCheck(mode, meas, (float(rng[0]), float(rng[1])), model_v, p.name,
                                     float(vc.deviation[i]), vc.tolerance, bool(vc.within[i]),
                                     float(vc.predicted_peak_hz[i]),
                                     float(vc.predicted_deviation[i]), bool(pred_ok)))
    return ModalSection(True, "", tuple(identified), tuple(checks), _modal_verdict(checks, settings),
                        tuple(verdicts)), warnings


def _identify(data, best: SpeedSpectrum, settings):
    from analysis import identification

    laps = tuple(lap for lap in data.laps if lap.id in best.lap_ids)
    # The fit is in the frequency domain: H1, coherence and the wheel PSD are averaged over
    # Welch segments inside each gap-free stretch of these laps, never across a junction.
    pieces = _pieces(data, laps, ("seat", "diff"))
    try:
        return identification.identify(data.seat[:, 2], data.diff[:, 2], data.fs,
                                       speed_kmh=best.speed_kmh, pieces=pieces), "", pieces
    except AnalysisInputError as exc:
        return None, str(exc), pieces


def _modal_verdict(checks, settings) -> str:
    if not checks:
        return "no model to check"
    parts = []
    for name in dict.fromkeys(c.model for c in checks):
        mine = [c for c in checks if c.model == name]
        worst = max(mine, key=lambda c: abs(c.relative_difference))
        state = "passes" if all(c.passed for c in mine) else "FAILS"
        parts.append(f"{name} {state} (worst: {worst.mode} {100 * worst.relative_difference:+.0f} %)")
    return f"the {100 * settings.modal_tolerance:.0f} % rule: " + "; ".join(parts)


# --------------------------------------------------------------------------- tuning


def _tuning(data, settings, modal_section: ModalSection) -> tuple[TuningSection, list[str]]:
    """Original against recommended suspension on this recording's laps ("what if on my road").

    The original is the suspension identified from this recording (or the preset
    ``settings.tuning_preset`` when identification was not possible); the recommendation is
    the paper's damping-ratio design C_s = 2ζ√(k_s m_s), ζ = 0.3 (section III.F), checked on
    the longest gap-free stretch of the longest speed group by
    :func:`analysis.tuning.tuning_report`. Each lap's measured differential acceleration (its
    longest gap-free stretch: a time-domain simulation must not run across a gap) drives the
    sprung mass of both (quarter_car.simulate_on_wheel).
    """
    from analysis import stretches, tuning
    from analysis.parameters import QuarterCarParameters, quarter_car_preset
    from analysis.quarter_car import simulate_on_wheel

    warnings: list[str] = []
    if "z" not in data.diff_axes() or "z" not in data.seat_axes():
        return TuningSection(False, "needs the seat z and differential z axes", (), (), "", ()), warnings
    ident = {v.name: v for v in modal_section.identified}
    if all(k in ident and ident[k].valid for k in ("k_s", "C_s")):
        k_t = ident["k_t"].value if ident.get("k_t") is not None and ident["k_t"].valid else \
            quarter_car_preset(settings.tuning_preset).k_t
        base = QuarterCarParameters(m_s=ident["m_s"].value, m_u=ident["m_u"].value,
                                    k_s=ident["k_s"].value, k_t=k_t,
                                    C_s=ident["C_s"].value, name="identified")
        origin = "the suspension identified from this recording (modal section)"
    else:
        base = quarter_car_preset(settings.tuning_preset)
        origin = f"the preset '{settings.tuning_preset}' (identification was not possible)"
    groups = [(speed, laps) for speed, laps in _speed_groups(data)]
    longest = max(groups, key=lambda g: sum(l.duration_s for l in g[1]) if g[1] else data.duration_s)
    # The response surface simulates the car in the time domain: one continuous drive, so the
    # longest gap-free stretch of the longest speed group (never laps glued end to end).
    piece = stretches.longest_piece(_pieces(data, longest[1], ("diff",)))
    if piece is None:
        return TuningSection(False, "tuning not evaluated: no gap-free stretch of differential z",
                             (), (), "", ()), warnings
    wheel = data.diff[piece.start:piece.stop, 2]
    wheel = wheel - wheel.mean()
    n, t0, t1 = wheel.size, float(data.t[piece.start]), float(data.t[piece.stop - 1])
    # The response surface runs the model 25 times: a few minutes of road are plenty for it
    # (the recommendation itself does not depend on the length).
    n_max = int(settings.tuning_surface_max_s * data.fs)
    if n > n_max:
        wheel, n = wheel[:n_max], n_max
        t1 = t0 + (n - 1) / data.fs
    settle = min(10.0, 0.2 * n / data.fs)
    try:
        rep = tuning.tuning_report(base, wheel_acceleration=wheel, fs=data.fs, zeta=settings.zeta,
                                   settle_s=settle)
    except AnalysisInputError as exc:
        return TuningSection(False, f"tuning not evaluated: {exc}", (), (), "", ()), warnings
    rec_params = rep.zeta_design
    cands = {c.name: c for c in rep.tables[0].candidates}
    best = cands.get("best in box")
    tr_p = Trace(t0, t1, n, "seat+diff", "none", CLAUSES["identified"] if base.name == "identified"
                 else "preset (analysis.parameters)")
    tr_r = Trace(t0, t1, n, "diff", "Wk", "paper section III.F: C_s = 2 zeta sqrt(k_s m_s)")

    def params(p: QuarterCarParameters, tr: Trace) -> tuple[Value, ...]:
        return (
            _value("k_s", p.k_s, "N/m", tr), _value("C_s", p.C_s, "N·s/m", tr),
            _value("k_t", p.k_t, "N/m", tr), _value("m_s", p.m_s, "kg", tr),
            _value("xi_s", p.xi_s, "1", tr, "C_s / (2 sqrt(k_s m_s))"),
        )

    method = (f"Original: {origin}. Recommended: the paper's damping-ratio design "
              f"ζ = {settings.zeta:g} (C_s = 2ζ√(k_s·m_s), springs unchanged). Each lap's measured "
              "differential acceleration drives the sprung mass of both in the time domain "
              "over the lap's longest gap-free stretch (never "
              f"across a gap); the first {settle:.0f} s of each settle and are left out.")
    if best is not None and best.params is not None:
        group = 'the recording' if longest[0] is None else f'the {longest[0]:g} km/h laps'
        method += (f" The full-quadratic response surface's best point within "
                   f"±20 %: k_s = {best.params.k_s:.4g} N/m, C_s = {best.params.C_s:.4g} N·s/m "
                   f"(a_w {best.weighted_rms:.3f} m/s² on {n / data.fs:.0f} s of {piece.label}, "
                   f"{t0:.1f}–{t1:.1f} s: the longest gap-free stretch of {group}).")
    method += " Notes: " + "; ".join(rep.notes) + "."
    rows = []
    for lap in data.laps:
        lap_pieces = _pieces(data, (lap,), ("diff",))
        lp = stretches.longest_piece(lap_pieces)
        sl = slice(0, 0) if lp is None else slice(lp.start, lp.stop)
        wheel_lap = data.diff[sl, 2]
        skip = int(round(min(10.0, 0.2 * wheel_lap.size / data.fs) * data.fs))
        if wheel_lap.size - skip < 2 * data.fs:
            warnings.append(f"lap {lap.id}: too short or incomplete for the tuning comparison")
            continue
        if len(lap_pieces) > 1:
            warnings.append(f"lap {lap.id}: tuning comparison on its longest gap-free stretch "
                            f"{lp.label} ({lp.n_samples} of {sum(p.n_samples for p in lap_pieces)}"
                            f" samples in {len(lap_pieces)} stretches)")
        wheel_lap = wheel_lap - wheel_lap.mean()
        t_a, t_b, n_used = float(data.t[sl.start + skip]), float(data.t[sl.stop - 1]), wheel_lap.size - skip
        tr = Trace(t_a, t_b, n_used, "diff", "Wk", CLAUSES["tuning"])
        tr_raw = Trace(t_a, t_b, n_used, "diff", "none", CLAUSES["tuning"])
        out = {}
        for key, p in (("original", base), ("recommended", rec_params)):
            resp = simulate_on_wheel(p, wheel_lap, data.fs)
            out[key] = tuning.evaluate_candidate(key, "", p, resp, data.fs, skip)
        o, r = out["original"], out["recommended"]
        rows.append(TuningRow(
            lap_id=lap.id, speed_kmh=lap.speed_kmh, run=lap.run,
            original_a_w=_value("a_w_body", o.weighted_rms, "m/s²", tr),
            recommended_a_w=_value("a_w_body", r.weighted_rms, "m/s²", tr),
            original_peak=_value("peak_body", o.peak, "m/s²", tr_raw),
            recommended_peak=_value("peak_body", r.peak, "m/s²", tr_raw),
            original_label=o.comfort,
            recommended_label=r.comfort,
            original_travel_rms=_value("travel_rms", o.travel_rms, "m", tr_raw),
            recommended_travel_rms=_value("travel_rms", r.travel_rms, "m", tr_raw),
            original_tyre_load_rms=_value("tyre_load_rms", o.tyre_load_rms, "N", tr_raw,
                                          "m_s a_s + m_u a_u (the wheel moves as measured)"),
            recommended_tyre_load_rms=_value("tyre_load_rms", r.tyre_load_rms, "N", tr_raw,
                                             "m_s a_s + m_u a_u (the wheel moves as measured)"),
        ))
    return TuningSection(True, "", params(base, tr_p), params(rec_params, tr_r), method,
                         tuple(rows)), warnings


# --------------------------------------------------------------------------- data quality


def _quality(data: RecordingData, settings, not_identified: str | None = None
             ) -> DataQualitySection:
    """Rate, jitter, lost frames, clipping and held samples; ``not_identified``: why the modal
    section's identification did not run (None: it ran or was not tried)."""
    from analysis import preprocess

    dt = np.diff(data.t)
    nominal = 1.0 / data.fs
    if data.seq is not None:
        lost_each = np.maximum(np.diff(data.seq) - 1, 0)
    else:
        # Without sequence numbers a lost frame shows as an interval of 1.5 periods or more.
        lost_each = np.maximum(np.rint(dt / nominal).astype(np.int64) - 1, 0)
    regular = lost_each == 0
    dt_reg = dt[regular] if np.any(regular) else dt
    fs_measured = 1.0 / float(np.mean(dt_reg))
    channels = [data.seat] + ([data.diff] if data.diff is not None else [])
    values = np.concatenate(channels, axis=1)
    values = values[:, np.all(np.isfinite(values), axis=0)]
    if values.shape[1]:
        held_rows = ~preprocess.detect_held_samples(values, data.t).keep
    else:
        held_rows = np.zeros(data.n_samples, bool)
    full_scale = data.range_g * 9.80665 if data.range_g else None
    laps = [(None, None, slice(0, data.n_samples))] + [
        (lap.id, lap, data.index_range(lap.t_start, lap.t_end)) for lap in data.laps
    ]
    rows = []
    for lap_id, lap, sl in laps:
        n = sl.stop - sl.start
        inner = slice(sl.start, max(sl.start, sl.stop - 1))
        lost = lost_each[inner]
        gap_s = float(np.sum(dt[inner][lost > 0] - nominal)) if n > 1 else 0.0
        n_lost, n_gaps = int(lost.sum()), int(np.count_nonzero(lost))
        if lap is not None and n:
            # A gap across the lap's start or end lies between a row outside and one inside:
            # count the part inside the lap (a lap starting in a 1 s dropout read "0 lost").
            for k in {sl.start - 1, sl.stop - 1}:
                if 0 <= k < dt.size and lost_each[k]:
                    inside = (min(float(data.t[k + 1]), lap.t_end)
                              - max(float(data.t[k]), lap.t_start))
                    part = min(int(lost_each[k]), int(round(inside / nominal)))
                    if part > 0:
                        n_lost, n_gaps, gap_s = n_lost + part, n_gaps + 1, gap_s + part * nominal
        duration = float(data.t[sl.stop - 1] - data.t[sl.start]) if n > 1 else 0.0
        clipped = 0
        if n and values.shape[1]:
            fresh = values[sl][~held_rows[sl]]
            if fresh.shape[0]:
                clip = preprocess.detect_clipping(fresh, full_scale=full_scale)
                clipped = int(round(clip.fraction_clipped * fresh.size))
        rows.append(
            LapQuality(
                lap_id=lap_id,
                n_samples=int(n),
                lost_frames=n_lost,
                gaps=n_gaps,
                gap_s=gap_s,
                clipped_samples=clipped,
                held_samples=int(np.count_nonzero(held_rows[sl])),
                rate_hz=(n - 1) / duration if duration > 0 else NAN,
            )
        )
    seat_axes, diff_axes = data.seat_axes(), data.diff_axes()
    warnings = []
    total = rows[0]
    if total.lost_frames:
        warnings.append(f"{total.lost_frames} frames lost in {total.gaps} gaps "
                        f"({total.gap_s:.2f} s); weighting, spectra and simulations run per "
                        "gap-free stretch, never across a gap longer than the cut threshold")
    if data.gaps:
        warnings.append(f"the manifest lists {len(data.gaps)} gap(s) "
                        f"({sum(g.lost_frames for g in data.gaps)} lost frames)")
    if total.clipped_samples:
        scale = f"±{data.range_g:g} g full scale" if data.range_g else "a flat top"
        warnings.append(f"{total.clipped_samples} clipped values ({scale}): peaks and VDV are "
                        "underestimated")
    if total.held_samples:
        warnings.append(f"{total.held_samples} held (repeated) samples: the sensor delivered "
                        "fewer new values than frames")
    if abs(fs_measured - data.fs) / data.fs > 0.01:
        warnings.append(f"measured rate {fs_measured:.2f} Hz differs from the nominal {data.fs:g} Hz "
                        "by more than 1 %")
    # The sample clock's own jitter: the intervals without a lost frame (a gap is counted
    # above; with it, a regular 250 Hz clock with a 3 s link loss read "std 18656 µs, 466 %"
    # beside "jitter r.m.s. 0.0 µs").
    std_reg = float(np.std(dt_reg)) if dt_reg.size else 0.0
    if std_reg > 0.01 * nominal:
        warnings.append(f"irregular sampling: interval std {1e6 * std_reg:.0f} µs "
                        f"({100 * std_reg / nominal:.1f} % of the interval; lost frames aside)")
    jitter = dt_reg - nominal
    return DataQualitySection(
        fs_nominal=float(data.fs),
        fs_measured=fs_measured,
        jitter_rms_s=float(np.std(dt_reg)),
        jitter_max_s=float(np.max(np.abs(jitter))) if jitter.size else 0.0,
        seat_axes=seat_axes,
        diff_axes=diff_axes,
        laps=tuple(rows),
        validity=_validity(data, seat_axes, diff_axes, not_identified),
        warnings=tuple(warnings),
    )


def _validity(data, seat_axes, diff_axes, not_identified: str | None = None
              ) -> tuple[MetricValidity, ...]:
    from analysis.weighting import band_coverage

    out = []
    band_wk, warn_wk = band_coverage("Wk", data.fs, "fft")
    z = "z" in seat_axes
    out.append(MetricValidity("a_wz, MTVV, VDV, crest factor, peak (Wk)", z and warn_wk is None,
                              "seat z recorded" + (f"; {warn_wk}" if warn_wk else "; Wk exact to "
                                                   f"{band_wk[1]:g} Hz (FFT weighting)")
                              if z else "seat z not recorded"))
    xy = all(a in seat_axes for a in ("x", "y"))
    out.append(MetricValidity("a_v total value, Annex C label", xy and z,
                              "x, y, z recorded" if xy and z else
                              f"needs x, y, z; recorded {', '.join(seat_axes) or 'none'}"))
    out.append(MetricValidity("A(8), daily time to EU values", xy and z,
                              "x, y, z recorded" if xy and z else
                              "lower bound only: the highest of 1.4 a_wx, 1.4 a_wy, a_wz needs all axes"))
    dz = "z" in diff_axes
    out.append(MetricValidity("unsprung peak, transmissibility, identification, tuning", dz and z,
                              "seat z and differential z recorded" if dz and z else
                              "needs the differential z axis"))
    long_enough = data.duration_s >= 60.0
    reason = f"{data.duration_s:.0f} s recorded" + ("" if long_enough else "; needs >= 60 s")
    if not_identified and long_enough and dz and z:
        # 150 s recorded is not 60 s of gap-free laps at one speed: say what the fit found.
        reason += f"; not possible: {not_identified}"
    out.append(MetricValidity("identification (k_s, C_s, k_t)",
                              long_enough and dz and z and not not_identified, reason))
    return tuple(out)


# --------------------------------------------------------------------------- provenance


def _recording_sha(files: tuple[FileHash, ...]) -> str:
    import hashlib

    h = hashlib.sha256()
    for f in sorted(files, key=lambda f: f.name):
        h.update(f"{f.name}\0{f.sha256}\n".encode("utf-8"))
    return h.hexdigest()


def _library_versions() -> tuple[tuple[str, str], ...]:
    import scipy

    out = [("numpy", np.__version__), ("scipy", scipy.__version__)]
    try:
        import control

        out.append(("control", control.__version__))
    except ImportError:  # control is a declared dependency; say so if it is missing
        out.append(("control", "not installed"))
    return tuple(out)


# --------------------------------------------------------------------------- build


def build(data: RecordingData, settings: ReportSettings, *, files: tuple[FileHash, ...],
          tool_version: str, generated_at: str) -> Report:
    """Evaluate every section; see :func:`analysis.report.build_report`."""
    if not isinstance(data, RecordingData):
        raise AnalysisInputError("build_report needs a RecordingData; use RecordingData.from_arrays")
    warnings: list[str] = list(data.problems)
    # Every number comes from the recording's one preparation (uniform grid, gravity projected
    # once); the recorded rows only feed the data-quality section.
    rows = data.evaluated
    comfort, w = _comfort(rows, settings)
    warnings += w
    spectra_section, w = _spectra(rows, settings)
    warnings += w
    modal, w = _modal(rows, settings, spectra_section)
    warnings += w
    # Why the fit did not run, for the validity table (it fits the laps' gap-free stretches,
    # not the whole recording's duration).
    not_identified = next((x.split(": ", 1)[1] for x in w
                           if x.startswith("identification not possible: ")), None)
    tuning, w = _tuning(rows, settings, modal)
    warnings += w
    quality = _quality(data, settings, not_identified=not_identified)
    warnings += list(quality.warnings)
    flagged = [a for a in comfort.agreement if a.flagged]
    if flagged:
        warnings.append(f"{len(flagged)} repeated-run comparisons differ by more than "
                        f"{100 * settings.agreement_threshold:.0f} %")
    provenance = Provenance(
        tool="tuktuk",
        tool_version=tool_version,
        analysis_version=_analysis_version,
        recording=data.name,
        files=tuple(sorted(files, key=lambda f: f.name)),
        recording_sha256=_recording_sha(files),
        settings=settings.items() + tuple(("recording." + k, v) for k, v in data.metadata),
        clauses=tuple(sorted(CLAUSES.items())),
        library_versions=_library_versions(),
        generated_at=generated_at,
    )
    return Report(
        title=f"Ride comfort report: {data.name}",
        recording=data.name,
        duration_s=data.duration_s,
        n_samples=data.n_samples,
        comfort=comfort,
        spectra=spectra_section,
        modal=modal,
        tuning=tuning,
        data_quality=quality,
        provenance=provenance,
        warnings=tuple(dict.fromkeys(warnings)),
    )
