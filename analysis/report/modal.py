"""The modal section: the paper's 10 % check of model against measured natural
frequencies, and the suspension identified from the transmissibility.

Examples
--------
>>> import numpy as np
>>> from analysis.report.build import build_report
>>> from analysis.report.recording import G0, Lap, RecordingData
>>> t = np.arange(6000) / 100.0
>>> road = np.random.default_rng(0).standard_normal(t.size)
>>> seat = np.column_stack([0.2 * np.sin(2 * np.pi * 2.0 * t), 0.1 * np.sin(2 * np.pi * 3.0 * t),
...                         G0 + 0.5 * np.sin(2 * np.pi * 1.5 * t)])
>>> diff = np.column_stack([0.1 * road, 0.1 * road,
...                         G0 + np.sin(2 * np.pi * 10.0 * t) + 0.3 * road])
>>> data = RecordingData.from_arrays(t, seat, diff, fs=100.0, name="demo",
...                                  laps=(Lap(1, 30.0, 1, 500.0, 0.0, 60.0),))
>>> modal = build_report(data).modal
>>> body = [c for c in modal.checks if c.model == "field"][0]
>>> body.mode, body.measured_hz.value, body.passed
('body (sprung)', 1.5, False)
>>> modal.verdict
'the 10 % rule: normal FAILS (worst: body (sprung) -88 %); field FAILS (worst: body (sprung) -25 %)'
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from analysis.errors import AnalysisInputError
from analysis.report.spectra import SpectraSection, SpeedSpectrum, _pieces
from analysis.report.values import CLAUSES, NAN, Trace, Value, _value

__all__ = ["ModalCheck", "ModalSection"]


@dataclass(frozen=True)
class ModalCheck:
    """The paper's validation rule for one mode of one model: within 10 % of the measurement.

    ``measured_hz`` is the geometric centre of ``measured_range_hz``, the range of the peaks
    over this recording's speeds (the paper's measured ranges are over conditions too).
    ``relative_difference`` = (model − measured)/measured against the nearest end of the
    range (0 inside it), as :func:`analysis.modal.validation_check` defines it; ``passed``
    when its magnitude is within ``tolerance``. Like for like, ``predicted_peak_hz`` is where
    the model's own acceleration spectrum peaks on an ISO 8608 road (a damped car's response
    peak is not its undamped frequency), with its ``predicted_deviation`` and
    ``predicted_passed`` (False too when the model's maximum sits at a band edge).
    """

    mode: str
    measured_hz: Value
    measured_range_hz: tuple[float, float]
    model_hz: Value
    model: str
    relative_difference: float
    tolerance: float
    passed: bool
    predicted_peak_hz: float = float("nan")
    predicted_deviation: float = float("nan")
    predicted_passed: bool = False


@dataclass(frozen=True)
class ModalSection:
    """Identified parameters and natural frequencies against the models (10 % check).

    ``verdicts`` holds one (model, line) pair per model from
    :func:`analysis.modal.validation_check`, ``verdict`` the summary line.
    """

    available: bool
    reason: str
    identified: tuple[Value, ...]
    checks: tuple[ModalCheck, ...]
    verdict: str
    verdicts: tuple[tuple[str, str], ...] = ()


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
