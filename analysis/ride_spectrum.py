"""Ride on an ISO 8608 road without a simulation: r.m.s. responses of the quarter car from its
frequency response and the road's temporal PSD, mean square = ∫ |H(j2πf)|²·|W(f)|²·Gz(f) df.

The fast path beside :func:`analysis.quarter_car.simulate`: a 20 km/h to 40 km/h study or a
k_s × C_s map costs milliseconds.

Examples
--------
>>> from analysis.parameters import quarter_car_preset
>>> r = spectral_rms(quarter_car_preset("field"), "C", 30.0, fs=250.0)
>>> 0.0 < r.body_acceleration_weighted < r.body_acceleration
True
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Callable

import numpy as np

from analysis.errors import AnalysisInputError
from analysis.parameters import QuarterCarParameters
from analysis.quarter_car import _responses, frequency_response
from analysis.road import N_MAX, N_MIN, speed_ms, temporal_psd

__all__ = ["SpectralRMS", "spectral_rms", "spectral_rms_map", "wk_weighting"]


def wk_weighting(f: np.ndarray) -> np.ndarray:
    """ISO 2631-1 Wk analog frequency response at ``f`` Hz (from :mod:`analysis.weighting`)."""
    from analysis import weighting

    return weighting.analog_response("Wk", np.asarray(f, dtype=float))


@dataclass(frozen=True)
class SpectralRMS:
    """r.m.s. values predicted from |H|² × road PSD (frequency-domain fast path).

    Attributes
    ----------
    body_acceleration, body_acceleration_weighted : float
        m/s², unweighted and weighted (Wk unless another weighting was given).
    wheel_acceleration : float
        m/s².
    suspension_travel : float
        m.
    dynamic_tyre_load : float
        N.
    road_class, speed_kmh : str, float
        The road.
    f_band : tuple of float
        The temporal frequency band integrated, Hz.
    """

    body_acceleration: float
    body_acceleration_weighted: float
    wheel_acceleration: float
    suspension_travel: float
    dynamic_tyre_load: float
    road_class: str
    speed_kmh: float
    f_band: tuple[float, float]


def _band(speed_kmh: float, fs: float | None, n_min: float, n_max: float) -> tuple[float, float]:
    v = speed_ms(speed_kmh)
    f_lo, f_hi = n_min * v, n_max * v
    if fs is not None:
        f_hi = min(f_hi, fs / 2.0)
    return f_lo, f_hi


def _grid(f_lo: float, f_hi: float, n_freq: int) -> np.ndarray:
    return np.geomspace(f_lo, f_hi, n_freq)


def spectral_rms(p: QuarterCarParameters, road_class: str, speed_kmh: float,
                 fs: float | None = None,
                 weighting: Callable[[np.ndarray], np.ndarray] | None = None,
                 n_min: float = N_MIN, n_max: float = N_MAX,
                 n_freq: int = 4000) -> SpectralRMS:
    """r.m.s. responses on an ISO 8608 road from the frequency response (no simulation).

    mean square = ∫ |H(j2πf)|² · |W(f)|² · Gz(f) df over the road's band, by the trapezoid
    rule on a geometric grid of ``n_freq`` points.

    Parameters
    ----------
    p : QuarterCarParameters
    road_class : str
        ISO 8608 class "A" ... "H".
    speed_kmh : float
        Speed, km/h.
    fs : float, optional
        If given, the band stops at fs/2 like a sampled time series does.
    weighting : callable, optional
        f (Hz) -> complex analog weighting; default ISO 2631-1 Wk.
    n_min, n_max : float
        Spatial band of the road, cycle/m (as for :func:`analysis.road.iso8608_profile`).
    n_freq : int
        Grid size.
    """
    f_lo, f_hi = _band(speed_kmh, fs, n_min, n_max)
    f = _grid(f_lo, f_hi, n_freq)
    g = temporal_psd(f, road_class, speed_kmh, n_min, n_max)
    w2 = np.abs((weighting or wk_weighting)(f)) ** 2

    def rms(h: np.ndarray, extra: np.ndarray | float = 1.0) -> float:
        return float(np.sqrt(np.trapezoid(np.abs(h) ** 2 * extra * g, f)))

    acc = frequency_response(p, f, "body_acceleration")
    return SpectralRMS(
        body_acceleration=rms(acc),
        body_acceleration_weighted=rms(acc, w2),
        wheel_acceleration=rms(frequency_response(p, f, "wheel_acceleration")),
        suspension_travel=rms(frequency_response(p, f, "suspension_travel")),
        dynamic_tyre_load=rms(frequency_response(p, f, "dynamic_tyre_load")),
        road_class=str(road_class).upper(),
        speed_kmh=float(speed_kmh),
        f_band=(f_lo, f_hi),
    )


def spectral_rms_map(p: QuarterCarParameters, k_s: np.ndarray, C_s: np.ndarray,
                     road_class: str, speed_kmh: float, fs: float | None = None,
                     weighting: Callable[[np.ndarray], np.ndarray] | None = None,
                     n_freq: int = 600, n_min: float = N_MIN,
                     n_max: float = N_MAX) -> dict[str, np.ndarray]:
    """Weighted body r.m.s., travel and tyre-load r.m.s. over many (k_s, C_s) at once.

    Parameters
    ----------
    p : QuarterCarParameters
        Masses and k_t (k_s and C_s are replaced by the grids).
    k_s, C_s : array_like
        Broadcastable arrays (e.g. from ``np.meshgrid``), N/m and N·s/m.
    road_class, speed_kmh, fs, weighting, n_freq, n_min, n_max
        As for :func:`spectral_rms`.

    Returns
    -------
    dict
        ``body_acceleration_weighted`` (m/s²), ``body_acceleration`` (m/s²),
        ``suspension_travel`` (m), ``dynamic_tyre_load`` (N), each of the broadcast shape.
    """
    k_s = np.asarray(k_s, dtype=float)
    C_s = np.asarray(C_s, dtype=float)
    if np.any(k_s <= 0) or np.any(C_s < 0):
        raise AnalysisInputError("map: k_s must be positive and C_s non-negative")
    f_lo, f_hi = _band(speed_kmh, fs, n_min, n_max)
    f = _grid(f_lo, f_hi, n_freq)
    g = temporal_psd(f, road_class, speed_kmh, n_min, n_max)
    w2 = np.abs((weighting or wk_weighting)(f)) ** 2
    s = 2j * np.pi * f
    # Trapezoid weights: ∫ y df = y @ wt, so each integral is one matrix-vector product.
    wt = np.zeros_like(f)
    wt[1:] += 0.5 * np.diff(f)
    wt[:-1] += 0.5 * np.diff(f)
    gw = g * wt
    s4 = np.abs(s) ** 4
    ks, cs = np.broadcast_arrays(k_s, C_s)
    shape = ks.shape
    ks, cs = ks.ravel(), cs.ravel()
    names = ("body_acceleration_weighted", "body_acceleration", "suspension_travel",
             "dynamic_tyre_load")
    out = {name: np.empty(ks.size) for name in names}
    chunk = 512  # bounded memory and cache-friendly blocks of parameter points
    for i in range(0, ks.size, chunk):
        sl = slice(i, i + chunk)
        xs, xu = _responses(p.m_s, p.m_u, ks[sl, None], p.k_t, cs[sl, None], s)
        xs2 = xs.real ** 2 + xs.imag ** 2
        out["body_acceleration_weighted"][sl] = xs2 @ (s4 * w2 * gw)
        out["body_acceleration"][sl] = xs2 @ (s4 * gw)
        rel = xs - xu
        out["suspension_travel"][sl] = (rel.real ** 2 + rel.imag ** 2) @ gw
        tyre = 1.0 - xu
        out["dynamic_tyre_load"][sl] = (tyre.real ** 2 + tyre.imag ** 2) @ gw * p.k_t ** 2
    return {name: np.sqrt(v).reshape(shape) for name, v in out.items()}
