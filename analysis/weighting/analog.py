"""The ISO 2631-1 Annex A weightings as analog transfer functions (identical in ISO 8041-1):
their parameters and the exact response H(p) = K·Hh·Hl·Ht·Hs at any frequency.

This is the reference the digital realisations are measured against (within 0.01 dB of
ISO 8041-1 Annex B by construction).

Examples
--------
>>> round(float(analog_magnitude("Wk", 6.3)), 3)
1.054
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Mapping

import numpy as np

from analysis.errors import AnalysisInputError

__all__ = ["MIN_FS_HZ", "WeightingDefinition", "WEIGHTINGS", "analog_sections", "analog_response",
           "analog_magnitude"]

#: The lowest sample rate a digital weighting is designed for (lower rates are refused).
MIN_FS_HZ = 50.0
_SQRT2 = math.sqrt(2.0)


@dataclass(frozen=True)
class WeightingDefinition:
    """Parameters of one weighting (ISO 2631-1 Annex A Table A.1; ISO 8041-1 Table 3).

    ``None`` means an infinite corner frequency: that stage is omitted (unity).
    ``band_hz`` is the frequency range the weighting is used over (ISO 2631-1 clause 1:
    0.5-80 Hz health/comfort/perception, 0.1-0.5 Hz motion sickness).
    """

    name: str
    f1: float
    f2: float
    f3: float | None
    f4: float | None
    q4: float | None
    f5: float | None
    q5: float | None
    f6: float | None
    q6: float | None
    gain: float
    band_hz: tuple[float, float]
    use: str
    source: str = "ISO 2631-1:1997 Annex A; ISO 8041-1:2017 Table 3"


#: The seven weightings, keyed by name.
WEIGHTINGS: Mapping[str, WeightingDefinition] = {
    w.name: w
    for w in (
        WeightingDefinition("Wk", 0.4, 100.0, 12.5, 12.5, 0.63, 2.37, 0.91, 3.35, 0.91, 1.0,
                            (0.5, 80.0), "vertical (z) seat surface: health, comfort, perception"),
        WeightingDefinition("Wd", 0.4, 100.0, 2.0, 2.0, 0.63, None, None, None, None, 1.0,
                            (0.5, 80.0), "horizontal (x, y) seat surface: health, comfort"),
        WeightingDefinition("Wf", 0.08, 0.63, None, 0.25, 0.86, 0.0625, 0.80, 0.10, 0.80, 1.0,
                            (0.1, 0.5), "vertical (z) motion sickness"),
        WeightingDefinition("Wc", 0.4, 100.0, 8.0, 8.0, 0.63, None, None, None, None, 1.0,
                            (0.5, 80.0), "seat-back x"),
        WeightingDefinition("We", 0.4, 100.0, 1.0, 1.0, 0.63, None, None, None, None, 1.0,
                            (0.5, 80.0), "rotational (rx, ry, rz) seat surface"),
        WeightingDefinition("Wj", 0.4, 100.0, None, None, None, 3.75, 0.91, 5.32, 0.91, 1.0,
                            (0.5, 80.0), "recumbent, vertical under the head"),
        WeightingDefinition("Wb", 0.4, 100.0, 16.0, 16.0, 0.55, 2.5, 0.90, 4.0, 0.95, 1.024,
                            (0.5, 80.0), "BS 6841 / ISO 2631-4 vertical (not ISO 2631-1)",
                            "ISO 8041-1:2017 Table 3 (K = 1.024)"),
    )
}


def _definition(name: str) -> WeightingDefinition:
    try:
        return WEIGHTINGS[name]
    except KeyError:
        raise AnalysisInputError(
            f"unknown weighting {name!r}; use one of {', '.join(WEIGHTINGS)}"
        ) from None


def analog_sections(name: str) -> list[tuple[np.ndarray, np.ndarray, str]]:
    """The analog stages of a weighting as polynomials in s (highest power first).

    Returns a list of ``(b, a, stage)`` with ``stage`` one of ``"Hh"``, ``"Hl"``, ``"Ht"``,
    ``"Hs"``; the overall gain K is folded into the first stage. The product of the stages is
    H(s) of ISO 2631-1 Annex A (ISO 8041-1 Formula (5)).
    """
    d = _definition(name)
    w1, w2 = 2 * math.pi * d.f1, 2 * math.pi * d.f2
    stages: list[tuple[np.ndarray, np.ndarray, str]] = [
        # A.2 band limiting: 2nd-order Butterworth high-pass at f1 and low-pass at f2 (Q = 1/sqrt 2).
        (np.array([d.gain, 0.0, 0.0]), np.array([1.0, _SQRT2 * w1, w1 * w1]), "Hh"),
        (np.array([w2 * w2]), np.array([1.0, _SQRT2 * w2, w2 * w2]), "Hl"),
    ]
    if d.f4 is not None:
        # A.3 acceleration-velocity transition; numerator 1 when f3 is infinite (Wf).
        w4 = 2 * math.pi * d.f4
        num = np.array([1.0]) if d.f3 is None else np.array([1.0 / (2 * math.pi * d.f3), 1.0])
        stages.append((num, np.array([1.0 / w4**2, 1.0 / (d.q4 * w4), 1.0]), "Ht"))
    if d.f5 is not None:
        # A.4 upward step, with the (w5/w6)^2 factor of ISO 2631-1 (high-frequency gain 1).
        w5, w6 = 2 * math.pi * d.f5, 2 * math.pi * d.f6
        stages.append(
            (np.array([1.0, w5 / d.q5, w5 * w5]), np.array([1.0, w6 / d.q6, w6 * w6]), "Hs")
        )
    return stages


def analog_response(name: str, f_hz) -> np.ndarray:
    """Complex analog response H(j2πf) of weighting ``name`` (ISO 2631-1 Annex A).

    Parameters
    ----------
    name : str
        ``"Wk"``, ``"Wd"``, ``"Wf"``, ``"Wc"``, ``"We"``, ``"Wj"`` or ``"Wb"``.
    f_hz : array_like
        Frequencies in Hz.

    Returns
    -------
    numpy.ndarray of complex
    """
    w = 2 * math.pi * np.asarray(f_hz, dtype=float)
    w2 = w * w
    h = np.ones(w.shape, dtype=complex)
    for b, a, _ in analog_sections(name):
        # Polynomials of degree <= 2 at s = jw: c0·s² + c1·s + c2 = (c2 - c0·w²) + j·c1·w, in real
        # arithmetic (4x faster than polyval on complex arrays of a million FFT bins).
        h *= _poly_jw(b, w, w2) / _poly_jw(a, w, w2)
    return h


def _poly_jw(c: np.ndarray, w: np.ndarray, w2: np.ndarray) -> np.ndarray:
    c = np.pad(np.asarray(c, dtype=float), (3 - len(c), 0))
    out = np.empty(w.shape, dtype=complex)
    out.real = c[2] - c[0] * w2
    out.imag = c[1] * w
    return out


def analog_magnitude(name: str, f_hz) -> np.ndarray:
    """|H(j2πf)|, the weighting factor (ISO 2631-1 Tables 3/4 as a factor, not ×1000)."""
    return np.abs(analog_response(name, f_hz))
