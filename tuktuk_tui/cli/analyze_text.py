"""The text table ``tuktuk analyze`` prints: per-axis values, comfort, exposure and peaks.

The numbers come from :func:`tuktuk_tui.cli.analyze.analyze_path`; this module only lays them
out (``--json`` prints the same numbers unformatted).
"""

from __future__ import annotations

import math

__all__ = ["method", "table"]


def method(res: dict) -> str:
    """How the ISO 2631-1 numbers were computed, in words (also in the table's header)."""
    prep, sel = res["prepared"], res["select"]
    n = 1 + len(res["breaks"])
    where = ("the whole record" if sel is None else
             f"the lap (t = {prep.t[sel.start]:.1f}-{prep.t[sel.stop - 1]:.1f} s)")
    return (f"gravity projected once on the recording's vertical; weighted once per continuous "
            f"stretch ({n} stretch{'es' if n != 1 else ''}, never across a gap), sliced to "
            f"{where}")


def _fmt(v, digits=3) -> str:
    if v is None or (isinstance(v, float) and not math.isfinite(v)):
        return "-"
    return f"{v:.{digits}g}" if abs(v) >= 1000 else f"{v:.{digits}f}"


def _segments(plan) -> str:
    """"109 segments in 1 stretch" (and how many stretches were left out as too short)."""
    if plan is None:
        return "-"
    n = len(plan.used)
    segs = "segment" if plan.n_segments == 1 else "segments"
    text = f"{plan.n_segments} {segs} in {n} gap-free stretch{'es' if n != 1 else ''}"
    if plan.skipped:
        text += f", {len(plan.skipped)} too short left out"
    return text


def _lap_spectra_notes(rows: list[dict]) -> list[str]:
    """The lap table's spectra: segment length once, then segments per stretch of each lap."""
    done = [r for r in rows if "error" not in r]
    if not done:
        return []
    out = []
    for nper, res_hz in dict.fromkeys((r["psd_nperseg"], r["resolution_hz"]) for r in done):
        laps = [r for r in done if (r["psd_nperseg"], r["resolution_hz"]) == (nper, res_hz)]
        fs = nper * res_hz
        out.append(f"  peaks: Welch segments of {nper} samples ({nper / fs:.3g} s, Δf "
                   f"{res_hz:.3g} Hz) inside each gap-free stretch of the lap; "
                   + ", ".join(f"lap {r['id']} {r['psd_segments']} segment"
                               f"{'' if r['psd_segments'] == 1 else 's'} in "
                               f"{r['psd_stretches']} stretch"
                               + ("es" if r["psd_stretches"] != 1 else "") for r in laps))
    for r in done:
        if r["psd_skipped"]:
            out.append(f"  peaks of lap {r['id']}: left out as shorter than one segment: "
                       + ", ".join(f"{p['label']} ({p['n_samples']} samples)"
                                   for p in r["psd_skipped"]))
    return out


def _mode_lines(modes) -> list[str]:
    """The natural frequencies: body from the seat, wheel from the differential, each named."""
    out = ["natural frequencies (body from the seat, wheel from the differential)"]
    for mode, where in ((modes.body, "seat"), (modes.wheel, "differential")):
        if mode.sensor is None:
            out.append(f"  {mode.name.split(' ')[0]} mode: not measured ({mode.reason})")
        elif mode.peak is None:
            out.append(f"  {mode.name}: {mode.reason}")
        else:
            edge = ", at the band edge" if mode.peak.at_band_edge else ""
            out.append(f"  {mode.name}: {mode.frequency_hz:.2f} Hz (±"
                       f"{mode.peak.resolution_hz / 2:.2f}{edge}) from the {where} PSD")
    if modes.wheel.sensor is None and modes.seat_band_max.sensor is not None:
        m = modes.seat_band_max
        value = (f"{m.frequency_hz:.2f} Hz" if m.peak is not None else m.reason)
        out.append(f"  {m.name}: {value} (the seat's response there, not the wheel mode)")
    return out


def _peak_cell(row: dict, key: str) -> str:
    """A lap table's peak cell: the frequency, or "no peak" (the reason is in a note)."""
    return "no peak" if row[f"{key}_hz"] is None else _fmt(row[f"{key}_hz"], 2)


def _lap_peak_notes(rows: list[dict], key: str) -> list[str]:
    """Why a lap's body or 5-20 Hz cell says "no peak" (one line per lap and band)."""
    out = []
    for r in rows:
        for k, name in (("sprung", "body"), (key, "wheel" if key == "unsprung" else "seat 5-20")):
            if "error" not in r and r[f"{k}_hz"] is None and r.get(f"{k}_reason"):
                out.append(f"  lap {r['id']} {name}: {r[f'{k}_reason']}")
    return out


def _clipped_cell(row: dict) -> str:
    """The sensors with clipped samples in the lap ("seat", "seat+diff"), or "-"."""
    return "+".join(c["sensor"] for c in row.get("clipped", ())) or "-"


def _lap_clipping_notes(rows: list[dict]) -> list[str]:
    """One line per clipped lap: samples and share of time per sensor, and what that means."""
    from analysis.stretch_clipping import StretchClipping, clipping_consequence, clipping_text

    out = []
    for r in rows:
        if "error" in r or not r.get("clipped"):
            continue
        clip = tuple(StretchClipping(**c) for c in r["clipped"])
        out.append(f"  clipped: lap {r['id']}: {clipping_text(clip)} at the rail: "
                   f"{clipping_consequence(clip)}")
    return out


def _hours(h: float) -> str:
    if not math.isfinite(h):
        return "never"
    if h < 1.0:
        return f"{60 * h:.0f} min" if h >= 1 / 60 else f"{3600 * h:.0f} s"
    return f"{h:.1f} h" if h < 100 else f"{h:.0f} h"


def _sensor_lines(s, ev, args) -> list[str]:
    """The table of one sensor: clause 6 per axis, totals, exposure, peaks, band r.m.s."""
    from analysis.spectral_peaks import peak_name

    out = []
    iso = s.iso
    role = ("for comparison, not a seat" if s.name == "diff"
            else "evaluation position" if s.name == ev.evaluation_sensor else "for comparison")
    out.append("")
    out.append(f"ISO 2631-1 {s.name} ({role})")
    rows = [
        ("weighting", [a.weighting for a in iso.axes], None),
        ("a_w (m/s²)", [a.weighted_rms for a in iso.axes], 3),
        (f"MTVV (m/s², {args.running} 1 s)", [a.mtvv for a in iso.axes], 3),
        ("VDV (m/s^1.75)", [a.vdv for a in iso.axes], 3),
        ("peak |a_w| (m/s²)", [a.peak for a in iso.axes], 3),
        ("crest factor", [a.crest_factor for a in iso.axes], 2),
        ("MTVV/a_w (>1.5)", [a.mtvv_ratio for a in iso.axes], 2),
        ("VDV/(a_w T^¼) (>1.75)", [a.vdv_ratio for a in iso.axes], 2),
        ("additional methods", ["yes" if a.additional_methods_needed else "no"
                                for a in iso.axes], None),
    ]
    out.append(f"  {'':<26}{'x':>9}{'y':>9}{'z':>9}")
    for label, vals, d in rows:
        cells = "".join(f"{(v if d is None else _fmt(v, d)):>9}" for v in vals)
        out.append(f"  {label:<26}{cells}")
    c = iso.comfort
    also = [b for b in c.bands if b != c.label]
    out.append(f"  a_v comfort (k 1,1,1): {c.value:.3f} m/s² → {c.label}"
               + (f" (overlaps: {', '.join(also)})" if also else ""))
    out.append(f"  a_v health  (k 1.4,1.4,1): {iso.health_total.value:.3f} m/s²; "
               f"VDV total {iso.vdv_total.value:.2f} m/s^1.75")
    out.append(f"  health ({iso.health.daily_exposure_h:g} h/day): {iso.health.text}")
    e = iso.exposure
    out.append(f"  A(8) ({e.daily_exposure_h:g} h/day): {e.a8:.3f} m/s² ({e.dominant_axis}); "
               f"per hour of driving {e.a8_per_hour:.3f} m/s²")
    out.append(f"  EU 2002/44/EC: action 0.5 m/s² after {_hours(e.hours_to_action)}/day, "
               f"limit 1.15 after {_hours(e.hours_to_limit)}/day; VDV action 9.1 after "
               f"{_hours(e.hours_to_vdv_action)}, limit 21 after {_hours(e.hours_to_vdv_limit)}")
    out.append(f"  MSDV (Wf, z): {iso.msdv.msdv:.3f} m/s^1.5")
    pk = s.peaks
    res_hz = pk.spectrum.resolution_hz

    # The evaluation position is the seat (a single sensor of another tool's file included).
    where = "seat" if s.name == ev.evaluation_sensor and s.name != "diff" else s.name

    def _peak(band):
        p = getattr(pk, band)
        name = peak_name(where, band, ev.settings[f"{band}_band_hz"])
        return (f"{name}: no peak in band" if p is None
                else f"{name} {p.frequency_hz:.2f} Hz (±{res_hz / 2:.2f})")

    plan = s.spectrum_plan
    out.append(f"  peaks (z PSD, Δf {res_hz:.3g} Hz, {_segments(plan)}): "
               f"{_peak('sprung')}, {_peak('unsprung')}")
    n_pc = len(ev.pieces)
    each = f", each of {n_pc} gap-free stretches its own FFT" if n_pc > 1 else ""
    out.append(f"  band r.m.s. {s.band.band_hz[0]:g}-{s.band.band_hz[1]:g} Hz (z, unweighted"
               f"{each}): "
               f"{s.band.rms:.3f} m/s² ({100 * s.band.fraction_of_power:.0f} % of the power)")
    return out


def table(res: dict, args) -> str:
    rec, prep, ev = res["recording"], res["prepared"], res["evaluation"]
    out = []
    src = (f"{rec.source_format}" + (f", {rec.separator}-separated, decimal '{rec.decimal}', "
                                     f"{'header' if rec.header else 'no header'}"
                                     if rec.source_format != "tuktuk-session" else ""))
    out.append(f"tuktuk analyze {rec.path}")
    rate = f"; file rate {rec.rate_hz:.4g} Hz (median step)" if rec.rate_hz else ""
    out.append(f"  input: {src}; units {rec.units} ({rec.units_source}); gravity "
               f"{rec.gravity}; time: {rec.time_source}{rate}")
    out.append(f"  record: {ev.duration_s:.1f} s at {prep.fs:g} Hz"
               f"{' (resampled)' if prep.resampled else ''}, {ev.n_samples} samples; weighting "
               f"realised by {ev.settings['filter_method']}")
    for n in list(rec.notes) + list(prep.notes) + [method(res)]:
        out.append(f"  note: {n}")
    out.append(f"  note: spectra: {ev.settings['spectra_method']}")
    for n in ev.notes:
        out.append(f"  note: {n}")
    for w in list(prep.warnings) + list(ev.warnings):
        out.append(f"  WARNING: {w}")
    if res.get("lap_clipped"):
        from analysis.stretch_clipping import clipping_consequence, clipping_text

        out.append(f"  WARNING: lap {args.lap}: clipped: {clipping_text(res['lap_clipped'])} at "
                   f"the rail: {clipping_consequence(res['lap_clipped'])}")
    for s in ev.sensors:
        out.extend(_sensor_lines(s, ev, args))
    if ev.modes is not None:
        out.extend(["", *_mode_lines(ev.modes)])
    t = ev.transmissibility
    if t is not None:
        out.append("")
        out.append(f"transmissibility seat z / diff z (H1, Δf {t.spectrum.resolution_hz:.3g} Hz, "
                   f"{t.spectrum.n_averages} averages, {_segments(t.plan)})")
        for a in (t.at_sprung, t.at_unsprung, t.max_in_band):
            if a is not None:
                out.append(f"  {a.label:<9} {a.frequency_hz:6.2f} Hz  |H| {a.magnitude:.3f}  "
                           f"coherence {a.coherence:.2f}")
        out.append(f"  mean coherence {t.band_hz[0]:g}-{t.band_hz[1]:g} Hz: {t.mean_coherence:.2f}")
    if res["laps"]:
        out.append("")
        wheel = "diff" in prep.channels
        # Seat-only: the 5-20 Hz column is the seat's maximum there, not the wheel mode.
        key, head = ("unsprung", "wheel") if wheel else ("seat_band_max", "seat 5-20")
        out.append("laps (seat; a_w, MTVV m/s², VDV m/s^1.75, a_v m/s², peaks Hz: body from the "
                   + ("seat, wheel from the differential)" if wheel else
                      "seat; no differential, so no wheel mode)"))
        out.append(f"  {'lap':>3} {'km/h':>5} {'run':>3} {'T s':>6} {'a_w z':>7} {'MTVV z':>7} "
                   f"{'VDV z':>6} {'a_v':>6} {'body':>7} {head:>9} {'clipped':>9}  comfort")
        for r in res["laps"]:
            head = f"  {r['id']!s:>3} {r['speed_kmh']!s:>5} {r['run']!s:>3}"
            if "error" in r:
                out.append(f"{head}  not evaluated: {r['error']}")
                continue
            out.append(f"{head} {r['duration_s']:6.1f} {r['a_w_z']:7.3f} {r['mtvv_z']:7.3f} "
                       f"{r['vdv_z']:6.2f} {r['a_v']:6.3f} {_peak_cell(r, 'sprung'):>7} "
                       f"{_peak_cell(r, key):>9} {_clipped_cell(r):>9}  {r['comfort']}")
        out.extend(_lap_clipping_notes(res["laps"]))
        out.extend(_lap_spectra_notes(res["laps"]))
        out.extend(_lap_peak_notes(res["laps"], key))
    return "\n".join(out)
