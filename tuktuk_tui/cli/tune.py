"""Tuning report: response surface (eqs. 38-47), ζ = 0.3 design, 4-8 Hz band-stop (eq. 48).

PARAMS is a preset (soft, normal, hard, modified, table1, field, field-soft, field-hard;
default normal) or a TOML/JSON parameter file (see 'tuktuk modal --help').

The suspension runs over a synthetic ISO 8608 road (--road CLASS at --speed, one 700 m lap,
seeded) or over a recorded lap (--recording DIR [--lap N]: the measured differential
acceleration drives the sprung mass; the candidates are also shown on the synthetic road).
The report fits the paper's polynomial and the full quadratic to 25 runs (k_s, C_s at ±10/±20 %),
designs C_s for ζ = 0.3, applies the band-stop H(s) and compares every candidate's comfort
(a_w, peak, ISO 2631-1 Annex C), suspension travel and dynamic tyre load side by side.

examples:
  tuktuk tune normal
  tuktuk tune field --speed 40 --road D --plots figures/
  tuktuk tune field --recording recordings/demo-paper-plan --lap 3 --json
"""

from __future__ import annotations

import argparse
import math
from pathlib import Path

from tuktuk_tui.errors import InputError

__all__ = ["add_arguments", "run", "build_report", "format_report", "write_plots"]

LAP_M = 700.0  # the paper's lap length (section III.C)


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """Options of ``tuktuk tune``."""
    parser.add_argument("params", nargs="?", default="normal", metavar="PARAMS",
                        help="preset name or .toml/.json parameter file (default: normal)")
    parser.add_argument("--speed", type=float, default=None, metavar="KMH",
                        help="speed, km/h (default 30, or the recorded lap's)")
    parser.add_argument("--road", default="C", metavar="CLASS",
                        help="ISO 8608 road class A-H of the synthetic road (default C; with "
                        "--recording, the road the candidates are also compared on)")
    parser.add_argument("--recording", metavar="PATH",
                        help="session folder: what if on my road (its differential input)")
    parser.add_argument("--lap", type=int, default=None, help="with --recording: one lap only")
    parser.add_argument("--seed", type=int, default=1, help="seed of the synthetic road")
    parser.add_argument("--zeta", type=float, default=0.3, help="damping ratio design (0.3)")
    parser.add_argument("--band", default="4,8", metavar="F1,F2",
                        help="band-stop band, Hz (default 4,8)")
    parser.add_argument("--fs", type=float, default=250.0, help="simulation rate, Hz (250)")
    parser.add_argument("--calibrate-gravity", action="store_true",
                        help="scale each sensor so that its static gravity is 1 g (the factor "
                             "per sensor is printed and in the JSON)")
    parser.add_argument("--json", action="store_true", help="machine-readable output")
    parser.add_argument("--plots", metavar="DIR", help="write PNG figures into DIR")


def _band(text: str) -> tuple[float, float]:
    try:
        f1, f2 = (float(x) for x in text.split(","))
    except ValueError:
        raise InputError(f"--band {text!r}: give two frequencies, e.g. 4,8") from None
    if not (0 < f1 < f2):
        raise InputError(f"--band {text!r}: need 0 < F1 < F2")
    return f1, f2


def build_report(args: argparse.Namespace):
    """The :class:`analysis.tuning.TuningReport` for parsed arguments, and its source."""
    from analysis.errors import AnalysisInputError
    from analysis.road import iso8608_profile
    from analysis.tuning import tuning_report
    from analysis.stretches import longest_piece
    from tuktuk_tui.recording.loader import open_recording
    from tuktuk_tui.recording.params_file import load_parameters

    params = load_parameters(args.params)
    band = _band(args.band)
    if not (math.isfinite(args.fs) and args.fs >= 50):
        raise InputError(f"--fs {args.fs}: give at least 50 Hz")
    if args.speed is not None and not (math.isfinite(args.speed) and 0 < args.speed <= 150):
        raise InputError(f"--speed {args.speed}: give a speed between 0 and 150 km/h")
    settle = 10.0
    try:
        if args.recording:
            rec = open_recording(args.recording, calibrate_gravity=getattr(
                args, "calibrate_gravity", False)).field_record(args.lap)
            speed = args.speed or rec.speed_kmh or 30.0
            road = iso8608_profile(args.road, speed, LAP_M / (speed / 3.6) + settle, args.fs,
                                   seed=args.seed)
            # The time-domain simulation never runs across a gap (the grid jumps over it): the
            # longest gap-free stretch drives the model, as in the report's tuning section.
            pieces = rec.pieces
            piece = longest_piece(pieces)
            wheel = rec.diff_z[piece.start:piece.stop]
            where = ("" if len(pieces) == 1 else
                     f", its longest gap-free stretch {piece.label} ({piece.n_samples} of "
                     f"{rec.diff_z.size} samples in {len(pieces)} stretches)")
            settle_rec = min(settle, 0.1 * wheel.size / rec.fs)
            if wheel.size / rec.fs < 10.0 / 0.9:
                # 10 s evaluated after a settle of 10 % of the input: 11.2 s at the least (the
                # model's message "need at least 10.2016 s" moved with the input's length).
                raise InputError(
                    f"{args.recording}: {wheel.size / rec.fs:.1f} s of gap-free differential "
                    f"signal{' in lap ' + str(args.lap) if args.lap is not None else ''}; the "
                    "tuning comparison needs at least 11.2 s (10 s after a 10 % settle); use a "
                    "longer lap")
            report = tuning_report(params.quarter_car, wheel_acceleration=wheel, fs=rec.fs,
                                   input_description=f"recorded {rec.description}{where} "
                                   "(measured differential acceleration"
                                   + (f"; {rec.calibration_text}" if rec.calibration_text
                                      else "") + ")",
                                   zeta=args.zeta, band_hz=band, settle_s=settle_rec,
                                   synthetic_road=road)
        else:
            speed = args.speed or 30.0
            road = iso8608_profile(args.road, speed, LAP_M / (speed / 3.6) + settle, args.fs,
                                   seed=args.seed)
            report = tuning_report(params.quarter_car, road=road, zeta=args.zeta, band_hz=band,
                                   settle_s=settle)
    except AnalysisInputError as exc:
        raise InputError(str(exc)) from exc
    return report, params.source


def _opt(value, scale=1.0, fmt=".3f") -> str:
    return "—" if value is None else format(value * scale, fmt)


def format_report(report, source: str) -> str:
    """Plain-text tuning report."""
    b = report.base
    lines = [f"Tuning report — {b.name} ({source})",
             f"  k_s {b.k_s:.5g} N/m, C_s {b.C_s:.5g} N·s/m, k_t {b.k_t:.5g} N/m, "
             f"ξs {b.xi_s:.3f}; input: {report.input_description}; "
             f"{report.evaluated_s:.0f} s evaluated at {report.fs:g} Hz", ""]
    for s in report.surfaces:
        lines.append(f"Response surface (25 runs, ±10/±20 %): {s.metric} [{s.unit}]")
        lines.append(f"  tested values {s.values.min():.4g} … {s.values.max():.4g}; best run "
                     f"k_s {s.best_run[0]:.5g}, C_s {s.best_run[1]:.5g} → {s.best_run[2]:.4g}")
        for fit in (s.paper, s.full):
            coeffs = ", ".join(f"{t}: {c:.4g}" for t, c in zip(fit.terms, fit.coefficients))
            sp = ("none (singular)" if fit.stationary_point is None else
                  f"({fit.stationary_point[0]:.5g}, {fit.stationary_point[1]:.5g})")
            lines.append(f"  {fit.model:<15} R² {fit.r_squared:.4f}  stationary point {sp}: "
                         f"{fit.verdict} (Hessian eig {fit.hessian_eigenvalues[0]:.3g}, "
                         f"{fit.hessian_eigenvalues[1]:.3g}), "
                         f"{'inside' if fit.inside_box else 'outside'} the box")
            lines.append(f"  {'':<15} best in box k_s {fit.best_in_box[0]:.5g}, C_s "
                         f"{fit.best_in_box[1]:.5g} → {fit.best_in_box[2]:.4g}"
                         f"{' (on the boundary)' if fit.best_on_boundary else ''}")
            lines.append(f"  {'':<15} coefficients {coeffs}")
        lines.append("  the paper's polynomial has no linear terms: its gradient vanishes only at "
                     "(0, 0), never inside the tested range")
        lines.append("")
    h = report.band_stop
    z = report.zeta_design
    lines.append(f"Damping-ratio design ζ = {report.zeta:g}: C_s = 2ζ√(k_s m_s) = {z.C_s:.5g} "
                 "N·s/m")
    lines.append(f"Band-stop (eq. 48) {h.f1_hz:g}-{h.f2_hz:g} Hz: ω0 = {h.omega0:.3f} rad/s "
                 f"(centre {h.centre_hz:.3f} Hz), ωc = {h.omega_c:.3f} rad/s")
    for t in report.tables:
        lines += ["", f"Candidates on {t.input_description}"]
        lines.append(f"  {'candidate':<22} {'a_w':>6} {'peak':>6} {'4-8 Hz':>7} "
                     f"{'travel rms/max mm':>18} {'tyre rms N':>10} {'max/static':>10}  comfort")
        for c in t.candidates:
            travel = ("—" if c.travel_rms is None
                      else f"{c.travel_rms * 1e3:.1f}/{c.travel_max * 1e3:.1f}")
            lines.append(f"  {c.name:<22} {c.weighted_rms:6.3f} {c.peak:6.3f} "
                         f"{c.band_rms_4_8:7.3f} {travel:>18} {_opt(c.tyre_load_rms, 1, '.1f'):>10}"
                         f" {_opt(c.tyre_load_ratio, 1, '.2f'):>10}  {c.comfort}")
    lines += ["", "Table II conditions on the synthetic road beside the paper (section IV.B; its "
              "road is not published: targets to discuss, not to match)",
              f"  {'condition':<10} {'a_w':>7} {'paper':>7} {'peak':>7} {'paper':>7}  comfort "
              "(paper)"]
    for r in report.paper_rows:
        lines.append(f"  {r.condition:<10} {r.weighted_rms:7.3f} {_opt(r.paper_rms):>7} "
                     f"{r.peak:7.3f} {_opt(r.paper_peak):>7}  {r.comfort}"
                     f"{f' ({r.paper_comfort})' if r.paper_comfort else ''}")
    lines += [f"note: {n}" for n in report.notes]
    return "\n".join(lines)


def write_plots(report, folder: str) -> list[str]:
    """Write the report's figures as PNG into ``folder``; returns the file paths."""
    from tuktuk_tui.bundle.figures import data_figure, png_bytes

    out = Path(folder)
    try:
        out.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise InputError(f"--plots {folder}: cannot create the folder ({exc.strerror})") from exc
    paths = []
    for fig_data in report.figures:
        path = out / f"{fig_data.name}.png"
        path.write_bytes(png_bytes(data_figure(fig_data)))
        paths.append(str(path))
    return paths


def run(args: argparse.Namespace) -> int:
    """Print the tuning report (and write PNGs with --plots)."""
    from tuktuk_tui.jsonout import dumps, to_jsonable

    report, source = build_report(args)
    paths = write_plots(report, args.plots) if args.plots else []
    if args.json:
        data = to_jsonable(report)
        data["source"] = source
        data["plots"] = paths
        print(dumps(data))
    else:
        print(format_report(report, source))
        for p in paths:
            print(f"wrote {p}")
    return 0
