"""The modal report: every model quantity, the paper's printed values beside it, and the check.

:func:`modal_report` gathers the quarter car (undamped frequencies from det(K − ω²M), damped
poles, ξs and ξu as the paper defines them, G(s) of eq. 35 correct and as printed), the
bounce-pitch model (eqs. 13-34, 49-78), a side-by-side list of the paper's printed values with a
one-line reason for each difference (:data:`PAPER_PRINTED`), and the paper's own validation rule
(model against measured natural frequencies within 10 %, section III.C) with the uniform
stiffness scale that would reconcile them. An identification from field data can be attached.

Everything is a frozen dataclass (``tuktuk modal --json`` serialises it with the one JSON writer).

Examples
--------
>>> from analysis.parameters import quarter_car_preset, bounce_pitch_preset
>>> r = modal_report(quarter_car_preset("normal"), bounce_pitch_preset())
>>> r.validation.passed
False
>>> round(r.validation.uniform_scale, 1)   # k_s and k_t both ~39x too small
38.8
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from analysis.bounce_pitch import BouncePitchModes, FreeResponse, free_response, modal_analysis
from analysis.errors import AnalysisInputError
from analysis.identification import IdentifiedSuspension
from analysis.parameters import (BouncePitchParameters, QUARTER_CAR_PRESETS,
                                 QuarterCarParameters, bounce_pitch_preset,
                                 stiffness_for_frequencies)
from analysis.quarter_car import (QuarterCarModes, characteristic_coefficients,
                                  frequency_response, g_transfer_function, modes, printed_g)

__all__ = [
    "PAPER_MEASURED_HZ",
    "PAPER_INITIAL_CONDITION",
    "PAPER_PRINTED",
    "PaperComparison",
    "ValidationCheck",
    "ModalReport",
    "validation_check",
    "predicted_spectrum_peaks",
    "paper_comparisons",
    "modal_report",
    "modal_figures",
    ]

#: The paper's FFT peaks (section IV.B): body and wheel ranges over soft ... hard, Hz.
PAPER_MEASURED_HZ: tuple[tuple[float, float], tuple[float, float]] = ((1.058, 1.181),
                                                                       (9.428, 10.517))
#: Initial condition of eqs. 70-72: x(0) = 0 m, θ(0) = 0.2617 rad (15°).
PAPER_INITIAL_CONDITION = (0.0, 0.2617)


@dataclass(frozen=True)
class PaperComparison:
    """One quantity: the correct value, the paper's printed value and why they differ."""

    section: str
    quantity: str
    correct: float | str
    printed: float | str | None
    unit: str
    reason: str
    matches: bool


# Printed values of the paper (Table I inputs) and the reason each differs; the correct values
# are computed, never copied (docs/method.md lists the paper's errata).
#: key -> (equation, quantity, printed, unit, reason)
PAPER_PRINTED: dict[str, tuple[str, str, float | str | None, str, str]] = {
    "K12": ("eq. 49", "K off-diagonal −k1d1 + k2d2", "−(479.92+509.6)(0.64) = −633.29", "N",
            "printed sign error; the paper itself uses 18.9952 afterwards"),
    "K22": ("eq. 49", "K22 = k1d1² + k2d2²", 405.44, "N·m",
            "rounding slip: (479.92 + 509.6)·0.64² = 405.3074"),
    "a": ("eq. 51", "a (λ² coefficient) = M·J0", 49024.5, "",
          "paper rounded J0 to 140.07 and K22 to 405.44"),
    "b": ("eq. 51", "b (λ coefficient)", -280506.0, "", "from the rounded J0 and K22"),
    "c": ("eq. 51", "c = det K", 400830.0, "", "from the rounded K22 (405.44)"),
    "quadratic": ("eq. 15", "quadratic formula", "−b ± √(b²+4ac)/2a", "",
                  "sign and bracket typo: (−b ± √(b² − 4ac)) / 2a"),
    "omega_low": ("eq. 51", "ω (lower)", 1.66394, "rad/s",
                  "agrees to 4 digits; the rounded a, b, c move the 5th"),
    "omega_high": ("eq. 51", "ω (higher)", 1.7184, "rad/s",
                   "agrees to 4 digits; the paper calls this higher one ω1"),
    "f_low": ("—", "f (lower)", None, "Hz", "not printed"),
    "f_high": ("—", "f (higher)", None, "Hz", "not printed"),
    "r_high": ("eq. 53", "r = Θ/X at the higher ω", 2.316, "rad/m",
               "ω rounded before 989.52 − 350ω², which cancels three digits"),
    "r_low": ("eq. 54", "r = Θ/X at the lower ω", -1.078, "rad/m",
              "same cancellation with the rounded ω"),
    "norm_high": ("eq. 61", "normaliser √(M + J0 r²), higher mode", 33.186, "",
                  "follows from the rounded r = 2.316"),
    "norm_low": ("eq. 66", "normaliser √(M + J0 r²), lower mode", 22.644, "",
                 "follows from the rounded r = −1.078"),
    "shape_high": ("eq. 62", "mass-normalised shape, higher mode", "[1/33.186, 2/33.186]", "",
                   "typo 2/33.186 for 2.316/33.186; it propagates into q(0) and X(t)"),
    "shape_low": ("eq. 67", "mass-normalised shape, lower mode", "[1/22.644, −1.078/33.186]",
                  "", "second entry divided by the other mode's normaliser"),
    "q0_high": ("eq. 72", "q(0), higher mode", 2.2091, "", "computed with the eq. 62 typo"),
    "q0_low": ("eq. 72", "q(0), lower mode", -1.7447, "", "from the rounded shape"),
    "q_eq31": ("eq. 31", "q_i(t)", "q_i(0) cos ω_i t + (q_i(0)/ω_i) sin ω_i t", "",
               "the sine term needs the initial velocity q̇_i(0)/ω_i (zero here)"),
    "x_t": ("eq. 78", "x(t) (m)", "0.6657 cos 1.7184t − 0.077 cos 1.66394t", "m",
            "wrong: gives x(0) = 0.589 m although x(0) = 0"),
    "theta_t": ("eq. 78", "θ(t) (rad)", "0.1331 cos 1.7184t + 0.083 cos 1.66394t", "rad",
                "wrong: gives θ(0) = 0.216 rad although θ(0) = 0.2617"),
}

_TABLE_II_PRINTED = {  # preset -> (ξs printed, ξu printed)
    "soft": (0.61, 0.78), "normal": (0.62, 0.79), "hard": (0.69, 0.89), "modified": (0.3, None),
}


def _digits_match(correct: float, printed: float) -> bool:
    """Whether ``correct`` rounds to ``printed`` at the printed number of decimals."""
    text = repr(float(printed))
    decimals = len(text.split(".")[1]) if "." in text and not text.endswith(".0") else 0
    return round(correct, decimals) == round(printed, decimals)


def _bp_correct(m: BouncePitchModes, free: FreeResponse) -> dict[str, float | str]:
    lo, hi = 0, 1
    xs = free.cos_coefficients
    return {
        "K12": float(m.K[0, 1]), "K22": float(m.K[1, 1]),
        "a": m.coefficients[0], "b": m.coefficients[1], "c": m.coefficients[2],
        "quadratic": "(−b ± √(b² − 4ac)) / 2a",
        "omega_low": m.omega[lo], "omega_high": m.omega[hi],
        "f_low": m.frequency_hz[lo], "f_high": m.frequency_hz[hi],
        "r_high": m.ratios[hi], "r_low": m.ratios[lo],
        "norm_high": m.normalisers[hi], "norm_low": m.normalisers[lo],
        "shape_high": f"[{m.modal_matrix[0, hi]:.6f}, {m.modal_matrix[1, hi]:.6f}]",
        "shape_low": f"[{m.modal_matrix[0, lo]:.6f}, {m.modal_matrix[1, lo]:.6f}]",
        "q0_high": float(free.q0[hi]), "q0_low": float(free.q0[lo]),
        "q_eq31": "q_i(0) cos ω_i t + (q̇_i(0)/ω_i) sin ω_i t",
        "x_t": (f"{xs[0, hi]:.5f} cos {m.omega[hi]:.5f}t {'+' if xs[0, lo] >= 0 else '−'} "
                f"{abs(xs[0, lo]):.5f} cos {m.omega[lo]:.5f}t"),
        "theta_t": (f"{xs[1, hi]:.5f} cos {m.omega[hi]:.5f}t {'+' if xs[1, lo] >= 0 else '−'} "
                    f"{abs(xs[1, lo]):.5f} cos {m.omega[lo]:.5f}t"),
    }


def paper_comparisons(qc: QuarterCarParameters | None,
                      bp: BouncePitchParameters | None) -> tuple[PaperComparison, ...]:
    """The paper's printed values beside the correct ones (Table I/II inputs only).

    Bounce-pitch rows appear when ``bp`` is Table I; quarter-car rows when ``qc`` equals a
    Table II preset (its numbers, whatever its name). Other parameters have nothing printed to
    compare against, and an empty tuple is returned for them.
    """
    rows: list[PaperComparison] = []
    if bp is not None and bp.as_dict() | {"name": ""} == bounce_pitch_preset().as_dict() | {
            "name": ""}:
        m = modal_analysis(bp)
        free = free_response(bp, PAPER_INITIAL_CONDITION)
        correct = _bp_correct(m, free)
        for key, (eq, quantity, printed, unit, reason) in PAPER_PRINTED.items():
            value = correct[key]
            if isinstance(value, float) and isinstance(printed, float):
                same = _digits_match(value, printed)
            else:
                same = printed is None
            rows.append(PaperComparison(eq, quantity, value, printed, unit,
                                        "matches" if same and printed is not None else reason,
                                        same and printed is not None))
    if qc is not None:
        for name, (xs_p, xu_p) in _TABLE_II_PRINTED.items():
            preset = QUARTER_CAR_PRESETS[name]
            if all(getattr(qc, k) == getattr(preset, k) for k in ("m_s", "m_u", "k_s", "k_t",
                                                                   "C_s")):
                rows.append(PaperComparison(
                    "Table II", f"ξs ({name})", qc.xi_s, xs_p, "",
                    ("target 0.3; C_s = 253 gives 0.307 (0.3 needs C_s = "
                     f"{0.6 * math.sqrt(qc.k_s * qc.m_s):.1f})") if name == "modified"
                    else "printed to two digits", _digits_match(qc.xi_s, xs_p)))
                rows.append(PaperComparison(
                    "Table II", f"ξu ({name})", qc.xi_u, xu_p, "",
                    "not printed" if xu_p is None else (
                        "printed to two digits" if _digits_match(qc.xi_u, xu_p)
                        else "truncated, not rounded, to two digits"),
                    xu_p is not None and _digits_match(qc.xi_u, xu_p)))
                break
        rows.append(PaperComparison(
            "eq. 35", "G(s) = X_s/R", "k_t (C_s s + k_s) / Δ(s)", "k_t / Δ(s)", "",
            "numerator factor (C_s s + k_s) missing: the printed G has DC gain 1/k_s, not 1",
            False))
    return tuple(rows)


@dataclass(frozen=True)
class ValidationCheck:
    """The paper's rule (section III.C): model natural frequencies within 10 % of measured.

    Attributes
    ----------
    measured_hz : tuple of (float, float)
        (low, high) for body and wheel; a single measurement has low == high.
    model_hz : tuple of float
        Undamped (body, wheel) of the model.
    deviation : tuple of float
        (model − measured)/measured against the nearest measured value (0 inside a range).
    within : tuple of bool
        Each mode within the tolerance.
    tolerance : float
        0.10.
    passed : bool
        Both modes within.
    verdict : str
        One line.
    uniform_scale : float
        α that multiplies k_s and k_t together so that √α·f_model best matches the measured
        centres (least squares on log f): α = (f_body,meas/f_body)·(f_wheel,meas/f_wheel).
    scaled_hz : tuple of float
        Model frequencies after the uniform scale.
    scaled_passed : bool
        Whether the scaled model passes the rule.
    exact_k_s, exact_k_t : float
        The stiffnesses that reproduce the measured centres exactly (masses kept).
    predicted_peak_hz : tuple of float
        Like for like: where the *model's* body and wheel acceleration spectra peak on an
        ISO 8608 road (slope w = 2) in the same bands a spectrum peak is searched in
        (0.5-3 Hz, 5-20 Hz). A damped car's response peaks are not its undamped frequencies.
    predicted_at_band_edge : tuple of bool
        The model's maximum lies at a band edge (no resonance peak in that band).
    predicted_deviation : tuple of float
        (predicted − measured)/measured against the nearest measured value.
    predicted_passed : bool
        Both within the tolerance and neither at a band edge.
    """

    measured_hz: tuple[tuple[float, float], tuple[float, float]]
    model_hz: tuple[float, float]
    deviation: tuple[float, float]
    within: tuple[bool, bool]
    tolerance: float
    passed: bool
    verdict: str
    uniform_scale: float
    scaled_hz: tuple[float, float]
    scaled_passed: bool
    exact_k_s: float
    exact_k_t: float
    predicted_peak_hz: tuple[float, float]
    predicted_at_band_edge: tuple[bool, bool]
    predicted_deviation: tuple[float, float]
    predicted_passed: bool


def predicted_spectrum_peaks(qc: QuarterCarParameters,
                             bands=((0.5, 3.0), (5.0, 20.0))) -> tuple[tuple[float, float],
                                                                       tuple[bool, bool]]:
    """Peaks of the model's body and wheel acceleration PSD on an ISO 8608 road (w = 2).

    PSD ∝ |s²·H(j2πf)|²·f^-2 (the road level does not move the peak).
    """
    peaks, edges = [], []
    for (lo, hi), output in zip(bands, ("body_acceleration", "wheel_acceleration")):
        f = np.geomspace(lo, hi, 4000)
        psd = np.abs(frequency_response(qc, f, output)) ** 2 / f**2
        i = int(np.argmax(psd))
        peaks.append(float(f[i]))
        edges.append(i in (0, f.size - 1))
    return (peaks[0], peaks[1]), (edges[0], edges[1])


def _as_range(value) -> tuple[float, float]:
    if isinstance(value, (int, float)):
        return (float(value), float(value))
    lo, hi = value
    return (float(min(lo, hi)), float(max(lo, hi)))


def _deviation(model: float, rng: tuple[float, float]) -> float:
    lo, hi = rng
    if lo <= model <= hi:
        return 0.0
    ref = lo if model < lo else hi
    return (model - ref) / ref


def validation_check(qc: QuarterCarParameters, measured_hz=PAPER_MEASURED_HZ,
                     tolerance: float = 0.10) -> ValidationCheck:
    """Apply the paper's 10 % rule to ``qc`` against measured (body, wheel) frequencies.

    Parameters
    ----------
    qc : QuarterCarParameters
    measured_hz : ((lo, hi), (lo, hi)) or (f_body, f_wheel)
        Measured FFT peaks, Hz; default the paper's ranges.
    tolerance : float
        Relative tolerance (the paper: 10 %).
    """
    body, wheel = (_as_range(v) for v in measured_hz)
    for lo, _ in (body, wheel):
        if not (math.isfinite(lo) and lo > 0):
            raise AnalysisInputError("measured frequencies must be positive (Hz)")
    if body[1] >= wheel[0]:
        raise AnalysisInputError("measured body frequency must be below the wheel frequency")
    model = modes(qc).undamped_hz
    dev = (_deviation(model[0], body), _deviation(model[1], wheel))
    within = tuple(abs(d) <= tolerance for d in dev)
    centres = (math.sqrt(body[0] * body[1]), math.sqrt(wheel[0] * wheel[1]))
    # Uniform k_s, k_t scale α multiplies both frequencies by √α (masses fixed): the least
    # squares fit in log f gives √α = geometric mean of the ratios.
    alpha = (centres[0] / model[0]) * (centres[1] / model[1])
    scaled = (model[0] * math.sqrt(alpha), model[1] * math.sqrt(alpha))
    scaled_dev = (_deviation(scaled[0], body), _deviation(scaled[1], wheel))
    scaled_ok = all(abs(d) <= tolerance for d in scaled_dev)
    k_s, k_t = stiffness_for_frequencies(centres[0], centres[1], qc.m_s, qc.m_u)
    pred, pred_edge = predicted_spectrum_peaks(qc)
    pred_dev = (_deviation(pred[0], body), _deviation(pred[1], wheel))
    pred_ok = all(abs(d) <= tolerance for d in pred_dev) and not any(pred_edge)
    passed = all(within)
    if passed:
        verdict = (f"PASS: model {model[0]:.3f} / {model[1]:.3f} Hz within "
                   f"{tolerance:.0%} of the measured peaks")
    else:
        verdict = (f"FAIL: model {model[0]:.3f} / {model[1]:.3f} Hz vs measured "
                   f"{_fmt_range(body)} / {_fmt_range(wheel)} Hz "
                   f"(off by {dev[0]:+.0%} / {dev[1]:+.0%}; the rule allows {tolerance:.0%}); "
                   f"k_s and k_t × {alpha:.3g} would reconcile both")
    return ValidationCheck(measured_hz=(body, wheel), model_hz=model, deviation=dev,
                           within=within, tolerance=tolerance, passed=passed, verdict=verdict,
                           uniform_scale=alpha, scaled_hz=scaled, scaled_passed=scaled_ok,
                           exact_k_s=k_s, exact_k_t=k_t, predicted_peak_hz=pred,
                           predicted_at_band_edge=pred_edge, predicted_deviation=pred_dev,
                           predicted_passed=pred_ok)


def _fmt_range(r: tuple[float, float]) -> str:
    return f"{r[0]:.3f}" if r[0] == r[1] else f"{r[0]:.3f}–{r[1]:.3f}"


@dataclass(frozen=True)
class ModalReport:
    """Everything ``tuktuk modal`` shows.

    Attributes
    ----------
    quarter_car : QuarterCarParameters
    quarter_car_modes : QuarterCarModes
    quarter_car_characteristic : tuple of float
        (a, b, c) of det(K − λM) for the quarter car.
    g_numerator, g_denominator : tuple of float
        G(s) = X_s/R, correct (descending powers of s).
    g_printed_numerator : tuple of float
        Eq. 35 as printed (same denominator).
    bounce_pitch : BouncePitchParameters or None
    bounce_pitch_modes : BouncePitchModes or None
    free_response : FreeResponse or None
        From the paper's initial condition X(0) = [0, 0.2617 rad].
    comparisons : tuple of PaperComparison
    validation : ValidationCheck
    measured_source : str
        Where the measured frequencies came from.
    identification : IdentifiedSuspension or None
    notes : tuple of str
    """

    quarter_car: QuarterCarParameters
    quarter_car_modes: QuarterCarModes
    quarter_car_characteristic: tuple[float, float, float]
    g_numerator: tuple[float, ...]
    g_denominator: tuple[float, ...]
    g_printed_numerator: tuple[float, ...]
    bounce_pitch: BouncePitchParameters | None
    bounce_pitch_modes: BouncePitchModes | None
    free_response: FreeResponse | None
    comparisons: tuple[PaperComparison, ...]
    validation: ValidationCheck
    measured_source: str
    identification: IdentifiedSuspension | None = None
    notes: tuple[str, ...] = ()


def _tf_coeffs(tf) -> tuple[tuple[float, ...], tuple[float, ...]]:
    num, den = tf.num[0][0], tf.den[0][0]
    return tuple(float(x) for x in num), tuple(float(x) for x in den)


def modal_report(qc: QuarterCarParameters, bp: BouncePitchParameters | None = None,
                 measured_hz=None, measured_source: str = "",
                 identification: IdentifiedSuspension | None = None,
                 tolerance: float = 0.10) -> ModalReport:
    """Build the modal report.

    Parameters
    ----------
    qc : QuarterCarParameters
    bp : BouncePitchParameters, optional
        Bounce-pitch parameters (Table I when None).
    measured_hz : optional
        (f_body, f_wheel) or ((lo, hi), (lo, hi)); default the paper's measured ranges.
    measured_source : str
        Where they came from ("paper section IV.B", a recording path, "--measured-hz").
    identification : IdentifiedSuspension, optional
        A fit from field data to attach.
    tolerance : float
        The validation rule's tolerance.
    """
    bp = bounce_pitch_preset() if bp is None else bp
    if measured_hz is None:
        measured_hz = PAPER_MEASURED_HZ
        measured_source = measured_source or "paper section IV.B (FFT of the road test)"
    g_num, g_den = _tf_coeffs(g_transfer_function(qc))
    p_num, _ = _tf_coeffs(printed_g(qc))
    bp_modes = modal_analysis(bp)
    notes = [
        "modes are in ascending frequency; the paper labels the higher bounce-pitch mode ω1",
        "a node is the point (from the centre of mass, + toward spring 2) that does not move",
    ]
    return ModalReport(
        quarter_car=qc, quarter_car_modes=modes(qc),
        quarter_car_characteristic=characteristic_coefficients(qc),
        g_numerator=g_num, g_denominator=g_den, g_printed_numerator=p_num,
        bounce_pitch=bp, bounce_pitch_modes=bp_modes,
        free_response=free_response(bp, PAPER_INITIAL_CONDITION),
        comparisons=paper_comparisons(qc, bp),
        validation=validation_check(qc, measured_hz, tolerance),
        measured_source=measured_source, identification=identification, notes=tuple(notes))


def modal_figures(report: ModalReport, duration_s: float = 60.0, n: int = 1200) -> tuple:
    """Figure data of a modal report (for the app): free response and, if identified, the fit.

    Returns
    -------
    tuple of :class:`analysis.tuning.Figure`
        ``free_response`` (x in mm and θ in mrad against t, the paper's X(0)), and
        ``transmissibility`` (|T| measured and fitted against f) when an identification is
        attached.
    """
    from analysis.tuning import Figure

    figs = []
    if report.free_response is not None:
        t = np.linspace(0.0, duration_s, n)
        x = report.free_response.evaluate(t)
        figs.append(Figure("free_response", "Bounce-pitch free response from X(0) = [0, 0.2617 rad]",
                           "lines", "time (s)", "x (mm), θ (mrad)", t,
                           {"x (mm)": 1e3 * x[0], "θ (mrad)": 1e3 * x[1]}))
    fit = report.identification
    if fit is not None:
        figs.append(Figure("transmissibility", "Seat/differential transmissibility |T|", "lines",
                           "frequency (Hz)", "|T|", fit.f,
                           {"measured": np.abs(fit.t_measured), "fitted": np.abs(fit.t_fitted)},
                           log_x=True, log_y=True))
    return tuple(figs)
