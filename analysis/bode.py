"""The 4-8 Hz band-stop of the paper's eq. 48 and the Bode data of the quarter car G (X_s/R), the
filter H and H·G.

H(s) = (s² + ω0²)/(s² + ωc·s + ω0²), ω0 = 2π√(f1·f2) (geometric centre), ωc = 2π(f2 − f1).
H·G is an *ideal filter* acting on the body response, not a suspension a workshop can fit: a
report shows it as a bound.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from analysis.errors import AnalysisInputError
from analysis.parameters import QuarterCarParameters
from analysis.quarter_car import g_transfer_function

__all__ = ["BandStop", "BodeData", "band_stop", "bode_data"]


@dataclass(frozen=True)
class BandStop:
    """Eq. 48 for a band f1-f2: ω0 = 2π√(f1 f2), ωc = 2π(f2 − f1)."""

    f1_hz: float
    f2_hz: float
    omega0: float
    omega_c: float
    centre_hz: float

    def response(self, f: np.ndarray) -> np.ndarray:
        """H(j2πf)."""
        s = 2j * np.pi * np.asarray(f, dtype=float)
        return (s * s + self.omega0**2) / (s * s + self.omega_c * s + self.omega0**2)

    def transfer_function(self):
        """H(s) as a python-control TransferFunction."""
        import control

        return control.tf([1.0, 0.0, self.omega0**2], [1.0, self.omega_c, self.omega0**2])


def band_stop(f1_hz: float = 4.0, f2_hz: float = 8.0) -> BandStop:
    """The band-stop of eq. 48 for f1-f2 Hz (4-8 Hz: ISO 2631-1's most sensitive band).

    Examples
    --------
    >>> h = band_stop()
    >>> round(h.omega0, 3), round(h.omega_c, 3)
    (35.543, 25.133)
    """
    if not (0 < f1_hz < f2_hz):
        raise AnalysisInputError(f"band-stop {f1_hz:g}-{f2_hz:g} Hz: need 0 < f1 < f2")
    centre = math.sqrt(f1_hz * f2_hz)
    return BandStop(float(f1_hz), float(f2_hz), 2 * math.pi * centre,
                    2 * math.pi * (f2_hz - f1_hz), centre)


@dataclass(frozen=True)
class BodeData:
    """Magnitude (dB) and phase (deg) of G, H and H·G over ``f`` (Hz)."""

    f: np.ndarray = field(repr=False)
    g_db: np.ndarray = field(repr=False)
    g_phase_deg: np.ndarray = field(repr=False)
    h_db: np.ndarray = field(repr=False)
    h_phase_deg: np.ndarray = field(repr=False)
    hg_db: np.ndarray = field(repr=False)
    hg_phase_deg: np.ndarray = field(repr=False)


def bode_data(p: QuarterCarParameters, h: BandStop, f: np.ndarray | None = None) -> BodeData:
    """Bode data of G(s) = X_s/R (eq. 35 corrected), H(s) (eq. 48) and their product, via
    python-control."""
    f = np.geomspace(0.1, 50.0, 400) if f is None else np.asarray(f, dtype=float)
    g_tf = g_transfer_function(p)
    h_tf = h.transfer_function()
    s = 2j * np.pi * f
    out = []
    for sys in (g_tf, h_tf, h_tf * g_tf):
        resp = np.asarray(sys(s)).reshape(-1)
        out += [20 * np.log10(np.abs(resp)), np.degrees(np.unwrap(np.angle(resp)))]
    return BodeData(f, *out)
