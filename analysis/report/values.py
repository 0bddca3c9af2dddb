"""Numbers with their origin: :class:`Trace` (which samples, weighting, clause) and
:class:`Value`, and the clause behind each kind of number.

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
>>> a_v = build_report(data).comfort.laps()[0].a_v
>>> a_v.name, round(a_v.value, 3), a_v.unit
('a_v', 0.219, 'm/s²')
>>> a_v.trace.n_samples, a_v.trace.weighting, a_v.trace.clause == CLAUSES["a_v"]
(4000, 'Wd x, Wd y, Wk z', True)
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from analysis.report.recording import EvaluatedRows

__all__ = ["Trace", "Value", "CLAUSES"]


@dataclass(frozen=True)
class Trace:
    """Where a number comes from.

    Attributes
    ----------
    t_start, t_end : float
        Time range of the samples used (device seconds).
    n_samples : int
        Number of samples used.
    sensor : str
        ``"seat"``, ``"diff"``, ``"seat+diff"`` or ``"model"``.
    weighting : str
        Frequency weighting applied (``"Wk"``, ``"Wd"``, ``"none"``, ...).
    clause : str
        Clause or equation: ``"ISO 2631-1 6.1 eq. (1)"``, ``"paper eq. 35"``.
    """

    t_start: float
    t_end: float
    n_samples: int
    sensor: str
    weighting: str
    clause: str


@dataclass(frozen=True)
class Value:
    """One reported number with its unit and its :class:`Trace`.

    ``value`` is NaN (and ``valid`` False, with a ``note``) when it cannot be computed from
    what was recorded, e.g. a_v without the x and y axes.
    """

    name: str
    value: float
    unit: str
    trace: Trace
    valid: bool = True
    note: str = ""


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
