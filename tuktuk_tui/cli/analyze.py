"""ISO 2631-1 evaluation of a recording or an accelerometer file.

PATH is a tuktuk session folder (manifest.json + samples.csv) or a text file from another tool
(comma, semicolon, tab or space separated; header or not; decimal commas; time in s, ms, clock
HH:MM:SS:mmm or a dt column; or give --fs). Gravity is removed by projecting on the measured
vertical; irregular or held samples are resampled to a uniform grid (with a warning). The
weightings run once per continuous stretch of the whole recording (never across a gap); --lap N
and the per-lap table take their numbers over the lap's slice of it, as `tuktuk report` does.
Spectra (natural-frequency peaks, transmissibility) are Welch averages over segments inside each
gap-free stretch (the pieces between cut gaps), never across a gap; the notes give the segments
per stretch and the stretches left out as shorter than one segment.

Prints a table: a_w, MTVV, VDV, peak, crest factor per axis (Wd, Wd, Wk), the total value and
Annex C comfort reaction (with the overlapping bands), the health caution zone, A(8) and the
daily driving time to the EU action/limit values, MSDV, the natural frequencies (body from the
seat's PSD, wheel from the differential's; a band without a peak says "no peak in band" and
why), the 4-8 Hz band r.m.s., and for two-sensor recordings the seat/differential
transmissibility. --json prints every number and the settings instead.

examples:
  tuktuk analyze recordings/demo-paper-plan
  tuktuk analyze bus.csv --start 10
  tuktuk analyze log.txt --fs 100 --units g --json
"""

from __future__ import annotations

import argparse
import dataclasses
import math
import sys

import numpy as np

__all__ = ["add_arguments", "run", "analyze_path"]


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """Options of ``tuktuk analyze``."""
    parser.add_argument("path", metavar="PATH", help="session folder or accelerometer text file")
    parser.add_argument("--fs", type=float, default=None, metavar="HZ",
                        help="sample rate, for files without a time column (or to resample to)")
    parser.add_argument("--units", choices=("m/s^2", "g", "counts"), default=None,
                        help="units of the file (default: detected from gravity, always checked)")
    parser.add_argument("--range-g", type=float, default=None, metavar="G",
                        help="sensor range in g: scales counts, detects clipping at the rail")
    parser.add_argument("--start", type=float, default=None, metavar="S",
                        help="analyse from S seconds after the first sample")
    parser.add_argument("--end", type=float, default=None, metavar="S",
                        help="analyse up to S seconds after the first sample")
    parser.add_argument("--lap", type=int, default=None, help="only this lap of a session")
    parser.add_argument("--filter", dest="filter_method", default="fft",
                        choices=("fft", "fitted", "matched", "bilinear"),
                        help="realisation of the weightings (default fft: exact analog H)")
    parser.add_argument("--running", default="linear", choices=("linear", "exponential"),
                        help="running r.m.s. that defines MTVV (both are reported)")
    parser.add_argument("--daily-hours", type=float, default=8.0, metavar="H",
                        help="hours of such riding per day, for health and A(8) (default 8)")
    parser.add_argument("--resolution", type=float, default=0.1, metavar="HZ",
                        help="PSD frequency resolution for the peaks (default 0.1 Hz)")
    parser.add_argument("--calibrate-gravity", action="store_true",
                        help="scale each sensor so that its static gravity is 1 g (the factor "
                             "per sensor is printed and in the JSON)")
    parser.add_argument("--keep-held", action="store_true",
                        help="keep rows that repeat the previous one (default: treat as held)")
    parser.add_argument("--json", action="store_true", help="print JSON with every number")


def analyze_path(args) -> dict:
    """Load, prepare and evaluate; return ``{"recording", "prepared", "evaluation"}``."""
    from analysis.evaluation import evaluate_record, spectrum_pieces
    from tuktuk_tui.errors import InputError
    from tuktuk_tui.recording.loader import open_recording

    if args.daily_hours <= 0 or not math.isfinite(args.daily_hours):
        raise InputError("--daily-hours must be a positive number of hours")
    if not (math.isfinite(args.resolution) and args.resolution > 0):
        raise InputError("--resolution must be a positive frequency in Hz")
    if args.range_g is not None and not (math.isfinite(args.range_g) and args.range_g > 0):
        raise InputError(f"--range-g {args.range_g:g} is not a sensor range; give the range in g, "
                         "e.g. --range-g 2")
    for flag, value in (("--start", args.start), ("--end", args.end)):
        if value is not None and not (math.isfinite(value) and value >= 0):
            raise InputError(f"{flag} {value:g} is not a time in the record; give seconds after "
                             "the first sample (0 or more)")
    if args.start is not None and args.end is not None and args.end <= args.start:
        raise InputError(f"--end {args.end:g} is not after --start {args.start:g}")
    recording = open_recording(args.path, fs=args.fs, units=args.units, range_g=args.range_g,
                               start_s=None if args.lap is not None else args.start,
                               end_s=None if args.lap is not None else args.end,
                               drop_held=not args.keep_held,
                               calibrate_gravity=getattr(args, "calibrate_gravity", False))
    if args.lap is not None and recording.source.source_format != "tuktuk-session":
        raise InputError("--lap only applies to tuktuk session folders")
    prep, breaks = recording.prepared, recording.breaks
    # --lap: the lap is a slice of the whole recording's one preparation (one gravity
    # projection, the mount is fixed; weighted once per continuous stretch), as in the report.
    select = _lap_slice(recording, args) if args.lap is not None else None
    # Spectra per gap-free stretch: the pieces between cut gaps (the resampled time axis jumps
    # over them), never joined end to end.
    pieces = spectrum_pieces(prep.t.size, select=select, breaks=breaks, t=prep.t,
                             label=f"lap {args.lap}" if select is not None else "the record")
    ev = evaluate_record(prep.channels, prep.fs, filter_method=args.filter_method,
                         running_method=args.running, daily_exposure_h=args.daily_hours,
                         resolution_hz=args.resolution, select=select, breaks=breaks,
                         pieces=pieces)
    laps = _lap_table(recording, args) if recording.laps and args.lap is None else []
    return {"recording": recording.source, "prepared": prep, "evaluation": ev, "laps": laps,
            "select": select, "breaks": breaks}


def _lap_slice(recording, args) -> slice:
    """Rows of lap ``args.lap`` in the prepared recording (``--start/--end`` from its start)."""
    from tuktuk_tui.errors import InputError

    lap = recording.lap(args.lap)
    sl = recording.rows(lap)
    t = recording.prepared.t
    if sl.stop - sl.start >= 1 and (args.start is not None or args.end is not None):
        t0 = float(t[sl.start])
        lo = t0 + (args.start or 0.0)
        hi = lap.t_end if args.end is None else min(lap.t_end, t0 + args.end)
        i0 = max(sl.start, int(np.searchsorted(t, lo - 1e-9, side="left")))
        i1 = min(sl.stop, int(np.searchsorted(t, hi + 1e-9, side="right")))
        sl = slice(i0, max(i0, i1))
    if sl.stop - sl.start < 3:
        raise InputError(f"lap {args.lap}: only {max(0, sl.stop - sl.start)} samples between "
                         f"t = {lap.t_start:g} s and {lap.t_end:g} s; check --start/--end or the "
                         "lap's times")
    return sl


def _lap_table(recording, args) -> list[dict]:
    """Per-lap seat evaluation of a session: slices of the whole recording, weighted once.

    Each lap's numbers are taken over its rows of the recording's one preparation, exactly as
    ``--lap N`` and the report's lap row (same samples, same projection, same weighting, same
    slice).
    """
    from analysis.errors import AnalysisInputError
    from analysis.iso2631 import weight_continuous

    prep, breaks = recording.prepared, recording.breaks
    seat = prep.channels.get("seat")
    if seat is None:
        return []
    weighted = tuple(weight_continuous(seat[:, i], prep.fs, w, breaks=breaks,
                                       filter_method=args.filter_method)
                     for i, w in enumerate(("Wd", "Wd", "Wk")))
    rows = []
    trimmed = args.start is not None or args.end is not None
    for lap in recording.laps:
        sl = recording.rows(lap)
        row = {"id": lap.id, "label": lap.label, "speed_kmh": lap.speed_kmh, "run": lap.run,
               "t_start": lap.t_start, "t_end": lap.t_end,
               "n_samples": max(0, sl.stop - sl.start)}
        if trimmed and (lap.t_start < prep.t[0] - 1.0 / prep.fs
                        or lap.t_end > prep.t[-1] + 1.0 / prep.fs):
            # A lap cut by the trim is not the lap: it would differ from --lap N.
            row["error"] = (f"not wholly inside --start/--end (t = {prep.t[0]:.1f}-"
                            f"{prep.t[-1]:.1f} s); use --lap {lap.id} for the whole lap")
        elif row["n_samples"] < 2:
            row["error"] = (f"no samples between t = {lap.t_start:g} s and {lap.t_end:g} s: the "
                            "lap lies in a gap of the recording, or its times in the manifest "
                            "are off")
        else:
            try:
                row.update(_lap_numbers(seat, prep, breaks, sl, lap, weighted, args))
            except AnalysisInputError as exc:
                row["error"] = str(exc)
        rows.append(row)
    return rows


def _lap_numbers(seat, prep, breaks, sl, lap, weighted, args) -> dict:
    """ISO 2631-1 and peaks of one lap's slice (see :func:`_lap_table`).

    The body mode is the seat's 0.5-3 Hz peak, the wheel mode the differential's 5-20 Hz
    peak (:func:`analysis.spectral_peaks.ride_modes`); a seat-only record has no wheel mode,
    its seat 5-20 Hz maximum is given under that name.
    """
    from analysis.evaluation import spectrum_pieces
    from analysis.iso2631 import evaluate_triaxial
    from analysis.spectral_peaks import natural_frequency_peaks, ride_modes

    iso = evaluate_triaxial(seat, prep.fs, filter_method=args.filter_method,
                            running_method=args.running, daily_exposure_h=args.daily_hours,
                            select=sl, weighted=weighted)
    # The lap's gap-free stretches: no Welch segment crosses a cut gap inside it.
    pieces = spectrum_pieces(prep.t.size, select=sl, breaks=breaks, t=prep.t,
                             label=f"lap {lap.id}")
    pk = natural_frequency_peaks(seat[:, 2], prep.fs, pieces=pieces, resolution_hz=args.resolution)
    diff = prep.channels.get("diff")
    modes = ride_modes(pk, None if diff is None else natural_frequency_peaks(
        diff[:, 2], prep.fs, pieces=pieces, resolution_hz=args.resolution))
    plan = pk.plan
    z = iso.axis("z")
    return dict(duration_s=z.duration_s, a_w_z=z.weighted_rms, mtvv_z=z.mtvv, vdv_z=z.vdv,
                peak_z=z.peak, crest_factor_z=z.crest_factor, a_v=iso.comfort.value,
                comfort=iso.comfort.label, comfort_bands=list(iso.comfort.bands),
                a8_per_hour=iso.exposure.a8_per_hour,
                sprung_hz=modes.body.frequency_hz, sprung_reason=modes.body.reason or None,
                unsprung_hz=modes.wheel.frequency_hz,
                unsprung_reason=modes.wheel.reason or None,
                seat_band_max_hz=modes.seat_band_max.frequency_hz,
                seat_band_max_reason=modes.seat_band_max.reason or None,
                resolution_hz=pk.spectrum.resolution_hz,
                psd_segments=plan.n_segments, psd_nperseg=plan.nperseg,
                psd_stretches=len(plan.used),
                psd_skipped=[{"label": p.label, "n_samples": p.n_samples} for p in plan.skipped],
                spectrum=plan.describe(),
                method="weighted over the whole recording's continuous stretches, sliced to "
                       "the lap")


def to_jsonable(obj):
    """:func:`tuktuk_tui.jsonout.to_jsonable`, arrays longer than 16 left out (use export)."""
    from tuktuk_tui.jsonout import to_jsonable as plain

    return plain(obj, max_array=16)


def _json_report(res: dict, args) -> dict:
    rec, prep, ev = res["recording"], res["prepared"], res["evaluation"]
    return {
        "tool": "tuktuk analyze",
        "path": rec.path,
        "input": {
            "format": rec.source_format, "separator": rec.separator, "decimal": rec.decimal,
            "header": rec.header, "units": rec.units, "units_source": rec.units_source,
            "time_source": rec.time_source, "columns": rec.columns,
            "gravity": rec.gravity, "file_rate_hz": to_jsonable(rec.rate_hz),
            "full_scale_m_s2": to_jsonable(rec.full_scale), "notes": list(rec.notes),
        },
        "preprocessing": {
            "fs_hz": prep.fs, "n_samples": int(ev.n_samples),
            "n_samples_recording": int(prep.t.size), "resampled": prep.resampled,
            "weighting_stretches": 1 + len(res["breaks"]),
            "method": _method(res),
            "trimmed_s": to_jsonable(prep.trimmed_s),
            "held": to_jsonable(prep.held), "jitter": to_jsonable(prep.jitter),
            "clipping": to_jsonable(prep.clipping),
            "gravity": {k: to_jsonable(g) for k, g in prep.gravity.items()},
            "calibration": {k: to_jsonable(c) for k, c in prep.calibration.items()},
            "holes": to_jsonable(prep.holes),
            "clipped_spans_s": to_jsonable(list(prep.clipped_spans)),
            "notes": list(prep.notes),
        },
        "settings": dict(to_jsonable(ev.settings), start_s=args.start, end_s=args.end,
                         lap=args.lap, keep_held=args.keep_held,
                         fs_given=args.fs, units_given=args.units, range_g=args.range_g,
                         calibrate_gravity=getattr(args, "calibrate_gravity", False)),
        "evaluation_sensor": ev.evaluation_sensor,
        "sensors": {s.name: dict(to_jsonable(s), spectrum_plan=_plan_json(s.spectrum_plan))
                    for s in ev.sensors},
        "modes": to_jsonable(ev.modes),
        "transmissibility": (None if ev.transmissibility is None else
                             dict(to_jsonable(ev.transmissibility),
                                  plan=_plan_json(ev.transmissibility.plan))),
        "spectra": {"method": ev.settings["spectra_method"], "notes": list(ev.notes),
                    "stretches": [{"label": p.label, "start": p.start, "stop": p.stop,
                                   "n_samples": p.n_samples} for p in ev.pieces]},
        "laps": to_jsonable(res["laps"]),
        "warnings": list(prep.warnings) + list(ev.warnings),
    }


def _plan_json(plan) -> dict | None:
    """A spectrum's Welch segments per gap-free stretch, and the stretches left out, for JSON."""
    if plan is None:
        return None

    def piece(p):
        return {"label": p.label, "start": p.start, "stop": p.stop, "n_samples": p.n_samples,
                "n_segments": p.n_segments}

    return {"nperseg": plan.nperseg, "noverlap": plan.noverlap,
            "segment_s": plan.nperseg / plan.fs, "resolution_hz": plan.resolution_hz,
            "n_segments": plan.n_segments, "n_stretches": len(plan.used),
            "n_samples_used": plan.n_samples_used, "n_samples_skipped": plan.n_samples_skipped,
            "used": [piece(p) for p in plan.used], "skipped": [piece(p) for p in plan.skipped],
            "text": plan.describe()}


def _method(res: dict) -> str:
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


def _table(res: dict, args) -> str:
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
    for n in list(rec.notes) + list(prep.notes) + [_method(res)]:
        out.append(f"  note: {n}")
    out.append(f"  note: spectra: {ev.settings['spectra_method']}")
    for n in ev.notes:
        out.append(f"  note: {n}")
    for w in list(prep.warnings) + list(ev.warnings):
        out.append(f"  WARNING: {w}")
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
                   f"{'VDV z':>6} {'a_v':>6} {'body':>7} {head:>9}  comfort")
        for r in res["laps"]:
            head = f"  {r['id']!s:>3} {r['speed_kmh']!s:>5} {r['run']!s:>3}"
            if "error" in r:
                out.append(f"{head}  not evaluated: {r['error']}")
                continue
            out.append(f"{head} {r['duration_s']:6.1f} {r['a_w_z']:7.3f} {r['mtvv_z']:7.3f} "
                       f"{r['vdv_z']:6.2f} {r['a_v']:6.3f} {_peak_cell(r, 'sprung'):>7} "
                       f"{_peak_cell(r, key):>9}  {r['comfort']}")
        out.extend(_lap_spectra_notes(res["laps"]))
        out.extend(_lap_peak_notes(res["laps"], key))
    return "\n".join(out)


def run(args) -> int:
    """Run ``tuktuk analyze``."""
    res = analyze_path(args)
    if args.json:
        from tuktuk_tui.jsonout import dumps

        sys.stdout.write(dumps(_json_report(res, args), indent=1) + "\n")
    else:
        print(_table(res, args))
    return 0
