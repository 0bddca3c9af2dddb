"""The spectra section: PSD peaks and transmissibility per speed, Welch over segments
inside each gap-free stretch of the laps (never across a lap junction or a gap).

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
>>> speed = build_report(data).spectra.speeds[0]
>>> speed.speed_kmh, round(speed.sprung_peak_hz.value, 2)
(30.0, 1.5)
>>> speed.unsprung_peak_hz.valid, speed.unsprung_peak_hz.note
(False, 'differential z not recorded')
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from analysis.errors import AnalysisInputError
from analysis.report.recording import EvaluatedRows, Lap
from analysis.report.values import CLAUSES, NAN, Trace, Value, _invalid, _value

__all__ = ["SpeedSpectrum", "SpectraSection", "SPECTRA_METHOD"]


@dataclass(frozen=True)
class SpeedSpectrum:
    """Spectra of all laps at one speed (speed None: the whole recording when no laps).

    ``frequency_hz`` with ``psd_seat_z`` and ``psd_diff_z`` (Welch, (m/s²)²/Hz, gravity
    removed); ``sprung_peak_hz`` (seat, body mode near 1 Hz) and ``unsprung_peak_hz``
    (differential, wheel mode near 10 Hz); ``transmissibility`` |H1| seat z / diff z with
    ``coherence`` on ``transmissibility_frequency_hz`` (empty without a differential sensor).
    Spectra are kept up to ``ReportSettings.spectrum_max_hz``.
    """

    speed_kmh: float | None
    lap_ids: tuple[int, ...]
    trace: Trace
    frequency_hz: tuple[float, ...]
    psd_seat_z: tuple[float, ...]
    psd_diff_z: tuple[float, ...]
    sprung_peak_hz: Value
    unsprung_peak_hz: Value
    transmissibility_frequency_hz: tuple[float, ...]
    transmissibility: tuple[float, ...]
    coherence: tuple[float, ...]
    transmissibility_at_sprung: Value


@dataclass(frozen=True)
class SpectraSection:
    """PSD per speed with the sprung and unsprung peaks; seat/differential transmissibility."""

    available: bool
    reason: str
    speeds: tuple[SpeedSpectrum, ...]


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


def _peak_value(name: str, mode, trace, how: str) -> Value:
    """A mode (:class:`analysis.spectral_peaks.ModePeak`) as a report value: its frequency with
    the resolution (or the band-edge caveat) and how the spectrum was made, or, without a
    peak, null with the reason ("no peak in band: ...")."""
    peak = mode.peak
    if peak is None:
        return _invalid(name, "Hz", trace, f"{mode.reason}; {how}")
    note = ("at the band edge, the spectrum falling beyond it: known only to its bin"
            if peak.at_band_edge else f"resolution {peak.resolution_hz:.3g} Hz")
    return _value(name, peak.frequency_hz, "Hz", trace, note + "; " + how)


def _speed_spectrum(data, speed, laps, settings) -> tuple[SpeedSpectrum, list[str]]:
    from analysis.spectra import transmissibility
    from analysis.spectral_peaks import natural_frequency_peaks, ride_modes

    warnings: list[str] = []
    tag = "the recording" if speed is None else f"{speed:g} km/h"
    fmax = min(settings.spectrum_max_hz, data.fs / 2)
    nf = natural_frequency_peaks(
        data.seat[:, 2], data.fs, pieces=_pieces(data, laps, ("seat",)),
        resolution_hz=settings.psd_resolution_hz, sprung_band_hz=settings.sprung_band_hz,
        unsprung_band_hz=settings.unsprung_band_hz)
    plan_seat = nf.plan
    tr_seat = _plan_trace(data, plan_seat, "seat", CLAUSES["sprung_peak"])
    keep = nf.spectrum.frequency_hz <= fmax
    freq = nf.spectrum.frequency_hz[keep]
    psd_seat = nf.spectrum.psd[keep]
    bands = dict(sprung_band_hz=settings.sprung_band_hz, unsprung_band_hz=settings.unsprung_band_hz)
    sprung = _peak_value("sprung_peak_hz", ride_modes(nf, None, **bands).body, tr_seat,
                         plan_seat.describe())
    psd_diff: tuple[float, ...] = ()
    t_f: tuple[float, ...] = ()
    t_mag: tuple[float, ...] = ()
    t_coh: tuple[float, ...] = ()
    plan_diff = plan_t = None
    if "z" in data.diff_axes():
        nfd = natural_frequency_peaks(
            data.diff[:, 2], data.fs, pieces=_pieces(data, laps, ("diff",)),
            resolution_hz=settings.psd_resolution_hz, sprung_band_hz=settings.sprung_band_hz,
            unsprung_band_hz=settings.unsprung_band_hz)
        plan_diff = nfd.plan
        tr_diff = _plan_trace(data, plan_diff, "diff", CLAUSES["unsprung_peak"])
        # Same segment length as the seat's (same rows unless one sensor missed samples): the
        # two PSDs share the frequency axis of the table.
        psd_diff = tuple(float(v) for v in nfd.spectrum.psd[:len(freq)]) \
            if plan_diff.nperseg == plan_seat.nperseg else tuple(
                float(v) for v in np.interp(freq, nfd.spectrum.frequency_hz, nfd.spectrum.psd))
        # The wheel mode from the differential (ride_modes), never the seat's 5-20 Hz maximum.
        unsprung = _peak_value("unsprung_peak_hz", ride_modes(nf, nfd, **bands).wheel, tr_diff,
                               plan_diff.describe())
        tm = transmissibility(data.diff[:, 2], data.seat[:, 2], data.fs,
                              pieces=_pieces(data, laps, ("seat", "diff")),
                              resolution_hz=settings.transmissibility_resolution_hz)
        plan_t = tm.plan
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
