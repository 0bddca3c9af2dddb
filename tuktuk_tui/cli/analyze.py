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
import math
import sys

import numpy as np

from tuktuk_tui.cli.analyze_text import method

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
            "select": select, "breaks": breaks,
            "lap_clipped": _lap_clipped(recording, args, select) if select is not None else ()}


def _lap_clipped(recording, args, sl: slice) -> tuple:
    """``--lap N``: the preparation's clipped samples inside the evaluated part of the lap."""
    from analysis.stretch_clipping import clipping_in

    lap, t = recording.lap(args.lap), recording.prepared.t
    lo = lap.t_start if args.start is None else float(t[sl.start])
    hi = lap.t_end if args.end is None else float(t[sl.stop - 1]) + 0.5 / recording.fs
    return clipping_in(recording.prepared.clipped, lo, hi, (sl.stop - sl.start) / recording.fs)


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
    from analysis.stretch_clipping import clipping_in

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
        # From the recording's one clipping check: the lap's numbers are lower bounds if any.
        row["clipped"] = to_jsonable(clipping_in(prep.clipped, lap.t_start, lap.t_end,
                                                 row["n_samples"] / prep.fs))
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
            "method": method(res),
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
        "lap_clipped": to_jsonable(res["lap_clipped"]),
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


def run(args) -> int:
    """Run ``tuktuk analyze``."""
    res = analyze_path(args)
    if args.json:
        from tuktuk_tui.jsonout import dumps

        sys.stdout.write(dumps(_json_report(res, args), indent=1) + "\n")
    else:
        from tuktuk_tui.cli.analyze_text import table

        print(table(res, args))
    return 0
