"""Road input for the vehicle models: ISO 8608 random profiles and discrete events.

ISO 8608 describes road roughness by the displacement PSD
Gd(n) = Gd(n0)·(n/n0)^-w, n0 = 0.1 cycle/m, w = 2, with the class geometric means
Gd(n0) = 16·4^i ·10^-6 m³ for classes A (i = 0) to H (i = 7). At a speed v the time-domain PSD is
Gz(f) = Gd(f/v)/v.

:func:`iso8608_profile` synthesises a profile by the spectral method: the FFT amplitudes are set
from the PSD (deterministic) and the phases are uniform random from ``seed``, so the mean square
of the profile equals the PSD integral exactly and the same seed always gives the same road.

ISO 8608 classifies 0.011-2.83 cycle/m, but the n^-2 law goes on to far shorter wavelengths
(texture aside); a profile for a tyre to roll over needs them, since 2.83 cycle/m is only
15.7 Hz at 20 km/h. :data:`N_MAX_SHORT` (20 cycle/m, a 0.05 m wavelength) is the band end of
such a profile.

A tyre does not follow wavelengths shorter than its contact patch: it bridges them.
:func:`contact_patch_gain` and :func:`contact_patch_filter` model that enveloping as the
moving average of the profile over the patch length L (a uniform contact pressure),

    H(n) = sin(π n L) / (π n L),

the tyre filter of the International Roughness Index (a 250 mm moving average for a
passenger-car tyre: M. W. Sayers, "On the calculation of International Roughness Index from
longitudinal road profile", Transportation Research Record 1501, 1995, pp. 1-12; ASTM E1926).
It passes wavelengths much longer than L, halves the amplitude at n ≈ 0.6/L and has its first
zero at n = 1/L.

Examples
--------
>>> road = iso8608_profile("C", speed_kmh=30, duration_s=10, fs=250, seed=1)
>>> road.z.shape
(2500,)
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from analysis.errors import AnalysisInputError

__all__ = [
    "ISO8608_GD_N0",
    "N0",
    "N_MIN",
    "N_MAX",
    "N_MAX_SHORT",
    "RoadProfile",
    "spatial_psd",
    "temporal_psd",
    "iso8608_profile",
    "bump_profile",
    "pothole_profile",
    "speed_ms",
    "contact_patch_gain",
    "contact_patch_filter",
]

#: ISO 8608 reference spatial frequency, cycle/m.
N0 = 0.1
#: ISO 8608 spatial-frequency range of the classification, cycle/m.
N_MIN, N_MAX = 0.011, 2.83
#: Band end of a profile for a tyre to roll over (0.05 m wavelength), cycle/m.
N_MAX_SHORT = 20.0
#: Class -> Gd(n0) geometric mean, m³ (ISO 8608 Table 1, w = 2).
ISO8608_GD_N0: dict[str, float] = {c: 16e-6 * 4.0**i for i, c in enumerate("ABCDEFGH")}


def speed_ms(speed_kmh: float) -> float:
    """km/h to m/s, refusing speeds that are not positive."""
    if not np.isfinite(speed_kmh) or speed_kmh <= 0:
        raise AnalysisInputError(f"speed {speed_kmh!r} km/h: give a positive speed")
    return float(speed_kmh) / 3.6


def _class(road_class: str) -> str:
    key = str(road_class).strip().upper()
    if key not in ISO8608_GD_N0:
        raise AnalysisInputError(f"road class {road_class!r}: use one of A-H (ISO 8608)")
    return key


@dataclass(frozen=True)
class RoadProfile:
    """A road displacement time series seen by the tyre.

    Attributes
    ----------
    t : ndarray
        Time, s, from 0 at ``fs``.
    z : ndarray
        Road displacement, m (positive up).
    fs : float
        Sample rate, Hz.
    speed_kmh : float
        Vehicle speed.
    description : str
        "ISO 8608 class C, seed 1", "bump 0.05 m x 0.5 m", ...
    road_class : str or None
        The ISO 8608 class of a random profile (None for discrete events).
    gd_n0 : float or None
        Its Gd(n0), m³.
    """

    t: np.ndarray
    z: np.ndarray
    fs: float
    speed_kmh: float
    description: str
    road_class: str | None = None
    gd_n0: float | None = None


def spatial_psd(n: np.ndarray, road_class: str, n_min: float = N_MIN,
                n_max: float = N_MAX) -> np.ndarray:
    """ISO 8608 displacement PSD Gd(n), m³, zero outside ``[n_min, n_max]``.

    Parameters
    ----------
    n : array_like
        Spatial frequency, cycle/m.
    road_class : str
        "A" ... "H".
    n_min, n_max : float
        Band of the profile, cycle/m (ISO 8608 classifies 0.011-2.83).
    """
    gd0 = ISO8608_GD_N0[_class(road_class)]
    n = np.asarray(n, dtype=float)
    with np.errstate(divide="ignore"):
        g = gd0 * (n / N0) ** -2.0
    return np.where((n >= n_min) & (n <= n_max), g, 0.0)


def temporal_psd(f: np.ndarray, road_class: str, speed_kmh: float, n_min: float = N_MIN,
                 n_max: float = N_MAX) -> np.ndarray:
    """One-sided road displacement PSD in time, Gz(f) = Gd(f/v)/v, m²/Hz."""
    v = speed_ms(speed_kmh)
    return spatial_psd(np.asarray(f, dtype=float) / v, road_class, n_min, n_max) / v


def iso8608_profile(road_class: str, speed_kmh: float, duration_s: float, fs: float,
                    seed: int = 0, n_min: float = N_MIN, n_max: float = N_MAX) -> RoadProfile:
    """A random ISO 8608 road at a speed, as a time series, reproducible from ``seed``.

    Parameters
    ----------
    road_class : str
        "A" (very good) ... "H" (very poor).
    speed_kmh : float
        Vehicle speed, km/h.
    duration_s : float
        Length of the series, s.
    fs : float
        Sample rate, Hz.
    seed : int
        Seed of the random phases.
    n_min, n_max : float
        Spatial band, cycle/m.

    Returns
    -------
    RoadProfile
        ``z`` has zero mean and mean square Σ Gz(f_k)·Δf over the FFT bins.
    """
    key = _class(road_class)
    if not (np.isfinite(fs) and fs > 0 and np.isfinite(duration_s) and duration_s > 0):
        raise AnalysisInputError("road: duration and sample rate must be positive")
    n = int(round(duration_s * fs))
    if n < 4:
        raise AnalysisInputError("road: fewer than 4 samples; lengthen the duration")
    df = fs / n
    f = np.fft.rfftfreq(n, 1.0 / fs)
    g = temporal_psd(f, key, speed_kmh, n_min, n_max)
    g[0] = 0.0
    if n % 2 == 0:
        g[-1] = 0.0  # the Nyquist bin has no phase freedom
    rng = np.random.default_rng(seed)
    phase = rng.uniform(0.0, 2.0 * np.pi, f.size)
    # A cosine of amplitude A has mean square A²/2; one-sided PSD: A = sqrt(2·G·Δf).
    amp = np.sqrt(2.0 * g * df)
    spectrum = amp * np.exp(1j * phase) * (n / 2.0)
    z = np.fft.irfft(spectrum, n)
    t = np.arange(n) / fs
    return RoadProfile(t=t, z=z, fs=float(fs), speed_kmh=float(speed_kmh),
                       description=f"ISO 8608 class {key}, {speed_kmh:g} km/h, seed {seed}",
                       road_class=key, gd_n0=ISO8608_GD_N0[key])


def _event(height: float, length: float, speed_kmh: float, fs: float, duration_s: float,
           t_start: float, kind: str) -> RoadProfile:
    v = speed_ms(speed_kmh)
    if not (np.isfinite(length) and length > 0):
        raise AnalysisInputError(f"{kind}: length must be positive (m)")
    if not (np.isfinite(height) and height > 0):
        raise AnalysisInputError(f"{kind}: height/depth must be positive (m)")
    if not (fs > 0 and duration_s > 0 and t_start >= 0):
        raise AnalysisInputError(f"{kind}: fs, duration must be positive and t_start >= 0")
    n = int(round(duration_s * fs))
    t = np.arange(n) / fs
    x = (t - t_start) * v  # distance travelled past the event's start, m
    inside = (x >= 0) & (x <= length)
    # Half-cosine (haversine) shape: smooth entry and exit, the usual discrete-event bump.
    shape = np.where(inside, 0.5 * (1.0 - np.cos(2.0 * np.pi * x / length)), 0.0)
    sign = 1.0 if kind == "bump" else -1.0
    return RoadProfile(t=t, z=sign * height * shape, fs=float(fs), speed_kmh=float(speed_kmh),
                       description=f"{kind} {height:g} m x {length:g} m at {speed_kmh:g} km/h")


def bump_profile(height_m: float, length_m: float, speed_kmh: float, fs: float,
                 duration_s: float, t_start: float = 1.0) -> RoadProfile:
    """A haversine bump of ``height_m`` over ``length_m`` met at ``t_start``.

    Examples
    --------
    >>> r = bump_profile(0.05, 0.5, 20, 250, 4)
    >>> round(float(r.z.max()), 3)
    0.05
    """
    return _event(height_m, length_m, speed_kmh, fs, duration_s, t_start, "bump")


def pothole_profile(depth_m: float, length_m: float, speed_kmh: float, fs: float,
                    duration_s: float, t_start: float = 1.0) -> RoadProfile:
    """A haversine pothole of ``depth_m`` (positive number) over ``length_m``."""
    return _event(depth_m, length_m, speed_kmh, fs, duration_s, t_start, "pothole")


def contact_patch_gain(n: np.ndarray, patch_length_m: float) -> np.ndarray:
    """Gain of the tyre's enveloping at spatial frequency ``n``: sin(π n L)/(π n L).

    The moving average over the contact patch length L (the IRI's tyre filter, Sayers 1995,
    see the module notes). Signed: between its zeros n = k/L the sidelobes invert.

    Parameters
    ----------
    n : array_like
        Spatial frequency, cycle/m.
    patch_length_m : float
        Contact patch length L, m (0 = point contact, gain 1).

    Examples
    --------
    >>> float(contact_patch_gain(0.0, 0.1)), round(float(contact_patch_gain(5.0, 0.1)), 4)
    (1.0, 0.6366)
    """
    length = _patch_length(patch_length_m)
    return np.sinc(np.asarray(n, dtype=float) * length)


def contact_patch_filter(z: np.ndarray, dx_m: float, patch_length_m: float) -> np.ndarray:
    """The profile the tyre follows: ``z`` averaged over the contact patch (circular).

    Applied in the frequency domain with :func:`contact_patch_gain`, so the average is over
    exactly L whatever the spacing; the profile is taken as one period of a loop (its end
    joins its start), as the virtual route's is.

    Parameters
    ----------
    z : array_like
        Road displacement sampled every ``dx_m`` metres, m.
    dx_m : float
        Sample spacing, m.
    patch_length_m : float
        Contact patch length, m.

    Returns
    -------
    ndarray
        The enveloped profile, same length as ``z``.
    """
    z = np.asarray(z, dtype=float)
    if z.ndim != 1 or z.size < 4 or not np.all(np.isfinite(z)):
        raise AnalysisInputError("contact patch: the profile must be a finite 1-D series of "
                                 "at least 4 samples")
    if not (np.isfinite(dx_m) and dx_m > 0):
        raise AnalysisInputError(f"contact patch: spacing {dx_m!r} m must be positive")
    n = np.fft.rfftfreq(z.size, dx_m)
    return np.fft.irfft(np.fft.rfft(z) * contact_patch_gain(n, patch_length_m), z.size)


def _patch_length(patch_length_m: float) -> float:
    if not (np.isfinite(patch_length_m) and patch_length_m >= 0):
        raise AnalysisInputError(f"contact patch length {patch_length_m!r} m: give 0 or a "
                                 "positive length")
    return float(patch_length_m)
