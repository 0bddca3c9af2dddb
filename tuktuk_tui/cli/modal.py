"""Modal report: natural frequencies, damping, bounce-pitch modes, the paper's 10 % check.

PARAMS is a preset (soft, normal, hard, modified, table1, field, field-soft, field-hard;
default normal) or a TOML/JSON parameter file, e.g.

    [quarter_car]
    base = "normal"        # start from a preset
    k_s = "18.2 kN/m"      # numbers are SI; strings may carry a unit
    C_s = "1.5 kN*s/m"
    [bounce_pitch]
    base = "table1"
    d1 = "640 mm"

Every quantity is shown with the paper's printed value beside the correct one and the reason for
each difference. The paper's validation rule (model natural frequencies within 10 % of the
measured FFT peaks) is applied against the paper's measured peaks, or --measured-hz F1,F2, or
the peaks of a recording (--measured DIR, which also identifies k_s, C_s and k_t from the
seat/differential transmissibility).

examples:
  tuktuk modal normal
  tuktuk modal field --measured-hz 1.1,9.9
  tuktuk modal my_tuktuk.toml --measured recordings/2026-03-01_tuktuk_straight --json
"""

from __future__ import annotations

import argparse
import math

from tuktuk_tui.errors import InputError

__all__ = ["add_arguments", "run", "build_report", "format_report"]


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """Options of ``tuktuk modal``."""
    parser.add_argument("params", nargs="?", default="normal", metavar="PARAMS",
                        help="preset name or .toml/.json parameter file (default: normal)")
    group = parser.add_mutually_exclusive_group()
    group.add_argument("--measured", metavar="RECORDING",
                       help="session folder: measure the peaks and identify k_s, C_s, k_t")
    group.add_argument("--measured-hz", metavar="F1,F2",
                       help="measured body and wheel natural frequencies, Hz")
    parser.add_argument("--lap", type=int, default=None,
                        help="with --measured: use only this lap")
    parser.add_argument("--speed", type=float, default=None, metavar="KMH",
                        help="with --measured: speed of the record (bounds the k_t fit)")
    parser.add_argument("--tolerance", type=float, default=10.0, metavar="PERCENT",
                        help="validation tolerance in %% (the paper: 10)")
    parser.add_argument("--calibrate-gravity", action="store_true",
                        help="scale each sensor so that its static gravity is 1 g (the factor "
                             "per sensor is printed and in the JSON)")
    parser.add_argument("--json", action="store_true", help="machine-readable output")


def _parse_hz(text: str) -> tuple[float, float]:
    try:
        parts = [float(x) for x in text.split(",")]
    except ValueError:
        parts = []
    if len(parts) != 2 or not all(math.isfinite(x) and x > 0 for x in parts):
        raise InputError(f"--measured-hz {text!r}: give two positive numbers, e.g. 1.1,9.9")
    return parts[0], parts[1]


def build_report(args: argparse.Namespace):
    """The :class:`analysis.modal.ModalReport` for parsed arguments."""
    from analysis.errors import AnalysisInputError
    from analysis.identification import identify
    from analysis.modal import modal_report
    from analysis.spectral_peaks import natural_frequency_peaks, ride_modes
    from tuktuk_tui.recording.loader import open_recording
    from tuktuk_tui.recording.params_file import load_parameters

    if not (0 < args.tolerance < 100):
        raise InputError(f"--tolerance {args.tolerance}: give a percentage between 0 and 100")
    params = load_parameters(args.params)
    qc, bp = params.quarter_car, params.bounce_pitch
    measured = None
    source = ""
    fit = None
    notes: list[str] = list(params.notes)
    if args.measured_hz:
        measured = _parse_hz(args.measured_hz)
        source = "--measured-hz"
    elif args.measured:
        # The lap is a slice of the recording's one preparation; Welch segments lie inside each
        # gap-free stretch, as in analyze and report.
        rec = open_recording(args.measured, calibrate_gravity=getattr(
            args, "calibrate_gravity", False)).field_record(args.lap)
        pieces = rec.pieces
        try:
            seat_nf = natural_frequency_peaks(rec.seat_z, rec.fs, pieces=pieces)
            plan = seat_nf.plan
            modes = ride_modes(seat_nf, natural_frequency_peaks(rec.diff_z, rec.fs,
                                                                pieces=pieces))
        except AnalysisInputError as exc:
            raise InputError(f"{args.measured}: {exc}") from exc
        body, wheel = modes.body.peak, modes.wheel.peak
        if body is None or wheel is None:
            missing = modes.body if body is None else modes.wheel
            raise InputError(f"{args.measured}: {missing.name}: {missing.reason}; record "
                             "longer laps or give --measured-hz")
        measured = (body.frequency_hz, wheel.frequency_hz)
        n = len(plan.used)
        source = (f"FFT peaks of {rec.description} (seat sprung, differential unsprung; "
                  f"{plan.n_segments} Welch segments of {plan.nperseg / plan.fs:.3g} s inside "
                  f"{n} gap-free stretch{'es' if n != 1 else ''}"
                  + (f"; {rec.calibration_text}" if rec.calibration_text else "") + ")")
        try:
            fit = identify(rec.seat_z, rec.diff_z, rec.fs, m_s=qc.m_s, m_u=qc.m_u,
                           speed_kmh=args.speed or rec.speed_kmh,
                           pieces=pieces if len(pieces) > 1 else None)
        except AnalysisInputError as exc:
            notes.append(f"identification not possible: {exc}")
        notes.extend(rec.notes)
    report = modal_report(qc, bp, measured_hz=measured, measured_source=source,
                          identification=fit, tolerance=args.tolerance / 100.0)
    return report, params.source, notes


def _num(value) -> str:
    if isinstance(value, float):
        if value == 0 or 1e-3 <= abs(value) < 1e6:
            return f"{value:.8g}"
        return f"{value:.4e}"
    return "—" if value is None else str(value)


def format_report(report, source: str, notes: list[str]) -> str:
    """The report as plain text (fits 100 columns)."""
    qc, m = report.quarter_car, report.quarter_car_modes
    lines = [f"Modal report — {qc.name} ({source})", ""]
    lines.append("Quarter car (eqs. 4-12, 35)")
    lines.append(f"  m_s {qc.m_s:g} kg, m_u {qc.m_u:g} kg, k_s {qc.k_s:.6g} N/m, "
                 f"k_t {qc.k_t:.6g} N/m, C_s {qc.C_s:.6g} N·s/m")
    lines.append(f"  undamped natural frequencies det(K − ω²M) = 0: body {m.undamped_hz[0]:.4f} Hz,"
                 f" wheel {m.undamped_hz[1]:.4f} Hz")
    lines.append(f"  ξs = C_s/(2√(k_s m_s)) = {m.xi_s:.4f}   ξu = C_s/(2√(k_t m_u)) = {m.xi_u:.4f}")
    for fn, zeta, fd in zip(m.pole_natural_hz, m.pole_damping_ratio, m.pole_damped_hz):
        lines.append(f"  pole: natural {fn:.4f} Hz, damping ratio {zeta:.4f}, damped {fd:.4f} Hz")
    num = " ".join(f"{x:.6g}" for x in report.g_numerator)
    den = " ".join(f"{x:.6g}" for x in report.g_denominator)
    lines.append(f"  G(s) = X_s/R: num [{num}] / den [{den}]")
    bm = report.bounce_pitch_modes
    if bm is not None:
        fr = report.free_response
        lines += ["", f"Bounce-pitch (Table I, eqs. 13-34, 49-78) — {report.bounce_pitch.name}"]
        lines.append(f"  K = [[{bm.K[0, 0]:.6g}, {bm.K[0, 1]:.6g}], [{bm.K[1, 0]:.6g}, "
                     f"{bm.K[1, 1]:.7g}]], M = diag({bm.M[0, 0]:g}, {bm.M[1, 1]:g})")
        a, b, c = bm.coefficients
        lines.append(f"  det(K − λM) = {a:.7g} λ² {b:+.7g} λ {c:+.8g}")
        for i in range(2):
            lines.append(
                f"  mode {i + 1}: ω {bm.omega[i]:.5f} rad/s ({bm.frequency_hz[i]:.5f} Hz), "
                f"r = Θ/X {bm.ratios[i]:+.4f}, shape [{bm.modal_matrix[0, i]:.6f}, "
                f"{bm.modal_matrix[1, i]:+.6f}] (1/{bm.normalisers[i]:.3f}), node "
                f"{bm.nodes_m[i]:+.4f} m ({'inside' if bm.node_inside_wheelbase[i] else 'outside'}"
                " the springs)")
        lines.append(f"  X(0) = [0 m, 0.2617 rad]: q(0) = [{fr.q0[0]:.4f}, {fr.q0[1]:.4f}]")
        xc = fr.cos_coefficients
        lines.append(f"  x(t) = {xc[0, 1]:.5f} cos {bm.omega[1]:.5f}t {xc[0, 0]:+.5f} cos "
                     f"{bm.omega[0]:.5f}t  m")
        lines.append(f"  θ(t) = {xc[1, 1]:.5f} cos {bm.omega[1]:.5f}t {xc[1, 0]:+.5f} cos "
                     f"{bm.omega[0]:.5f}t  rad")
    if report.comparisons:
        lines += ["", "The paper's printed values beside the correct ones"]
        width = max(len(r.quantity) for r in report.comparisons)
        for r in report.comparisons:
            mark = "=" if r.matches else "≠"
            lines.append(f"  {r.section:<8} {r.quantity:<{width}}  {_num(r.correct):>12} "
                         f"{mark} {_num(r.printed):<12} {r.reason}")
    v = report.validation
    lines += ["", "Validation rule of the paper (section III.C: model within "
              f"{v.tolerance:.0%} of measured)"]
    lines.append(f"  measured: {report.measured_source}")
    lines.append(f"  {v.verdict}")
    lines.append(f"  uniform stiffness scale ×{v.uniform_scale:.4g} on k_s and k_t gives "
                 f"{v.scaled_hz[0]:.3f} / {v.scaled_hz[1]:.3f} Hz "
                 f"({'passes' if v.scaled_passed else 'still fails'}); exact match: "
                 f"k_s {v.exact_k_s:.4g} N/m, k_t {v.exact_k_t:.4g} N/m")
    edge = [" (band edge: no peak)" if e else "" for e in v.predicted_at_band_edge]
    lines.append(f"  like for like: the model's acceleration spectra on an ISO 8608 road peak at "
                 f"{v.predicted_peak_hz[0]:.3f}{edge[0]} / {v.predicted_peak_hz[1]:.3f}{edge[1]} Hz"
                 f" ({v.predicted_deviation[0]:+.0%} / {v.predicted_deviation[1]:+.0%}: "
                 f"{'within' if v.predicted_passed else 'outside'} {v.tolerance:.0%})")
    fit = report.identification
    if fit is not None:
        lines += ["", "Identification from the seat/differential transmissibility"]
        lines.append(f"  k_s = {fit.k_s:.5g} ± {fit.k_s_std:.2g} N/m, C_s = {fit.C_s:.5g} ± "
                     f"{fit.C_s_std:.2g} N·s/m (ξs {fit.xi_s:.3f}, body on rigid wheel "
                     f"{fit.f_body_hz:.3f} Hz), coherence {fit.mean_coherence:.2f}")
        if fit.k_t is not None:
            lines.append(f"  k_t = {fit.k_t:.5g} ± {fit.k_t_std:.2g} N/m")
        lines += [f"  note: {n}" for n in fit.notes]
    lines += [""] + [f"note: {n}" for n in list(report.notes) + list(notes)]
    return "\n".join(lines)


def run(args: argparse.Namespace) -> int:
    """Print the modal report."""
    from analysis.modal import modal_figures
    from tuktuk_tui.jsonout import dumps, to_jsonable

    report, source, notes = build_report(args)
    if args.json:
        data = to_jsonable(report)
        data["figures"] = to_jsonable(modal_figures(report))
        data["source"] = source
        data["notes"] = list(data.get("notes", [])) + notes
        print(dumps(data, indent=2))
    else:
        print(format_report(report, source, notes))
    return 0
