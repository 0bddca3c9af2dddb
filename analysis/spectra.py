"""Spectra of ride vibration: Welch PSD, FFT amplitude spectrum, sprung/unsprung natural-frequency
peaks, band r.m.s., and seat/differential transmissibility (H1) with coherence.

The paper reads the body (sprung, ≈ 1 Hz) and wheel (unsprung, ≈ 10 Hz) natural frequencies off
the FFT of road data; :func:`natural_frequency_peaks` does that in the bands 0.5-3 Hz and 5-20 Hz
and says how finely the frequency is resolved.

Examples
--------
>>> import numpy as np
>>> fs = 250.0
>>> t = np.arange(int(120 * fs)) / fs
>>> x = np.sin(2 * np.pi * 1.1 * t) + 0.3 * np.sin(2 * np.pi * 9.8 * t)
>>> p = natural_frequency_peaks(x, fs)
>>> round(p.sprung.frequency_hz, 1), round(p.unsprung.frequency_hz, 1)
(1.1, 9.8)
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np
from scipy import signal

from analysis.errors import AnalysisInputError

__all__ = [
    "SPRUNG_BAND_HZ",
    "UNSPRUNG_BAND_HZ",
    "PowerSpectrum",
    "welch_psd",
    "AmplitudeSpectrum",
    "amplitude_spectrum",
    "SpectralPeak",
    "find_peak",
    "NaturalFrequencies",
    "natural_frequency_peaks",
    "BandRms",
    "band_rms",
    "Transmissibility",
    "transmissibility",
]

#: Where the sprung (body) and unsprung (wheel) natural frequencies are looked for (issue 2).
SPRUNG_BAND_HZ = (0.5, 3.0)
UNSPRUNG_BAND_HZ = (5.0, 20.0)


def _signal(x, fs: float, name: str = "signal") -> np.ndarray:
    a = np.asarray(x, dtype=float)
    if a.ndim != 1 or a.size < 8:
        raise AnalysisInputError(f"{name}: need a 1-D record of at least 8 samples, got {a.shape}")
    if not np.all(np.isfinite(a)):
        raise AnalysisInputError(f"{name}: contains NaN/inf samples; clean or trim the record")
    if not np.isfinite(fs) or fs <= 0:
        raise AnalysisInputError(f"sample rate {fs!r} is not a positive number")
    return a


def _nperseg(n: int, fs: float, resolution_hz: float, min_averages: int) -> int:
    """Segment length for a wanted resolution, shortened so at least ``min_averages`` fit."""
    if not (np.isfinite(resolution_hz) and resolution_hz > 0):
        raise AnalysisInputError(f"frequency resolution {resolution_hz!r} Hz is not a positive number")
    want = int(round(fs / resolution_hz))
    # With 50 % overlap, k segments need (k + 1)/2 segment lengths.
    nper = max(8, min(want, int(2 * n / (min_averages + 1)) + 1, n))
    while nper > 8 and nper + (min_averages - 1) * (nper - nper // 2) > n:
        nper -= 1
    return nper


@dataclass(frozen=True)
class PowerSpectrum:
    """One-sided power spectral density, (m/s²)²/Hz, by Welch's method (Hann, 50 % overlap)."""

    frequency_hz: np.ndarray = field(repr=False)
    psd: np.ndarray = field(repr=False)
    fs: float
    nperseg: int
    n_averages: int
    resolution_hz: float
    window: str = "hann"
    detrend: str = "constant"


def welch_psd(x, fs: float, *, resolution_hz: float = 0.1, min_averages: int = 8) -> PowerSpectrum:
    """Welch PSD with segments of 1/resolution_hz seconds (fewer if the record is short).

    Parameters
    ----------
    x : array_like
        Acceleration, m/s².
    fs : float
        Sample rate, Hz.
    resolution_hz : float
        Wanted frequency resolution (bin spacing); the actual one is in the result.
    min_averages : int
        At least this many (50 % overlapping) segments: shorter segments on short records.
    """
    a = _signal(x, fs)
    nper = _nperseg(a.size, fs, resolution_hz, min_averages)
    f, p = signal.welch(a, fs=fs, window="hann", nperseg=nper, noverlap=nper // 2,
                        detrend="constant", scaling="density")
    n_avg = max(1, 1 + (a.size - nper) // (nper - nper // 2))
    return PowerSpectrum(f, p, float(fs), nper, n_avg, fs / nper)


@dataclass(frozen=True)
class AmplitudeSpectrum:
    """Single-sided FFT amplitude spectrum (peak amplitude of a sine, m/s²), Hann window."""

    frequency_hz: np.ndarray = field(repr=False)
    amplitude: np.ndarray = field(repr=False)
    fs: float
    n: int
    resolution_hz: float
    window: str = "hann"


def amplitude_spectrum(x, fs: float, *, window: str = "hann") -> AmplitudeSpectrum:
    """Amplitude spectrum of the whole record, mean removed, window-gain corrected.

    A sine of amplitude A at a bin frequency reads A (Hann: coherent gain 0.5 corrected).
    """
    a = _signal(x, fs)
    a = a - a.mean()
    w = signal.get_window(window, a.size)
    spec = np.fft.rfft(a * w)
    amp = 2.0 * np.abs(spec) / np.sum(w)
    amp[0] /= 2.0
    if a.size % 2 == 0:
        amp[-1] /= 2.0
    return AmplitudeSpectrum(np.fft.rfftfreq(a.size, 1.0 / fs), amp, float(fs), a.size,
                             fs / a.size, window)


@dataclass(frozen=True)
class SpectralPeak:
    """The largest spectral peak in a band.

    frequency_hz : refined by parabolic interpolation of the log spectrum over 3 bins (not at a
        band edge, where it is the edge bin's frequency).
    bin_frequency_hz : the frequency of the highest bin itself.
    resolution_hz : bin spacing; the peak is known to about ± resolution/2 at best.
    value : PSD (or amplitude) at the highest bin. prominence : value / median of the band.
    at_band_edge : True if the maximum is at the band's edge (a slope, not a peak).
    """

    band_hz: tuple[float, float]
    frequency_hz: float
    bin_frequency_hz: float
    resolution_hz: float
    value: float
    prominence: float
    at_band_edge: bool
    source: str


def find_peak(frequency_hz, values, band_hz: tuple[float, float], *, resolution_hz: float,
              source: str = "welch_psd") -> SpectralPeak | None:
    """Largest value of a spectrum inside ``band_hz``; ``None`` if the band has < 3 bins."""
    f = np.asarray(frequency_hz, dtype=float)
    v = np.asarray(values, dtype=float)
    sel = np.flatnonzero((f >= band_hz[0]) & (f <= band_hz[1]))
    if sel.size < 3:
        return None
    i = sel[int(np.argmax(v[sel]))]
    edge = i in (sel[0], sel[-1])
    fi = float(f[i])
    if not edge and 0 < i < len(v) - 1 and np.all(v[i - 1:i + 2] > 0):
        # Parabola through the log of the top three bins; the vertex lies within ± half a bin.
        ya, yb, yc = np.log(v[i - 1:i + 2])
        den = ya - 2 * yb + yc
        if den < 0:
            shift = float(np.clip(0.5 * (ya - yc) / den, -0.5, 0.5))
            fi = float(f[i] + shift * (f[1] - f[0]))
    med = float(np.median(v[sel]))
    return SpectralPeak((float(band_hz[0]), float(band_hz[1])), fi, float(f[i]),
                        float(resolution_hz), float(v[i]),
                        float(v[i] / med) if med > 0 else float("inf"), bool(edge), source)


@dataclass(frozen=True)
class NaturalFrequencies:
    """Sprung (body) and unsprung (wheel) peaks of one signal's Welch PSD."""

    sprung: SpectralPeak | None
    unsprung: SpectralPeak | None
    spectrum: PowerSpectrum = field(repr=False)
    warnings: tuple[str, ...] = ()


def natural_frequency_peaks(x, fs: float, *, resolution_hz: float = 0.1,
                            sprung_band_hz=SPRUNG_BAND_HZ,
                            unsprung_band_hz=UNSPRUNG_BAND_HZ) -> NaturalFrequencies:
    """Peaks of the PSD in the sprung (0.5-3 Hz) and unsprung (5-20 Hz) bands."""
    psd = welch_psd(x, fs, resolution_hz=resolution_hz)
    warnings = []
    peaks = []
    for name, band in (("sprung", sprung_band_hz), ("unsprung", unsprung_band_hz)):
        if band[1] > fs / 2:
            warnings.append(f"{name} band {band[0]:g}-{band[1]:g} Hz reaches above Nyquist "
                            f"({fs / 2:g} Hz); searched only up to Nyquist")
        pk = find_peak(psd.frequency_hz, psd.psd, (band[0], min(band[1], fs / 2)),
                       resolution_hz=psd.resolution_hz)
        if pk is None:
            warnings.append(f"{name} band {band[0]:g}-{band[1]:g} Hz has fewer than 3 bins at "
                            f"{psd.resolution_hz:.3g} Hz resolution; record too short")
        elif pk.at_band_edge:
            warnings.append(f"{name} maximum at the band edge ({pk.frequency_hz:.2f} Hz): "
                            f"a slope, not a resonance peak")
        peaks.append(pk)
    return NaturalFrequencies(peaks[0], peaks[1], psd, tuple(warnings))


@dataclass(frozen=True)
class BandRms:
    """r.m.s. of the part of a signal between two frequencies (FFT, Parseval), m/s²."""

    band_hz: tuple[float, float]
    rms: float
    total_rms: float
    fraction_of_power: float
    resolution_hz: float


def band_rms(x, fs: float, band_hz: tuple[float, float] = (4.0, 8.0)) -> BandRms:
    """r.m.s. of ``x`` between ``band_hz`` (inclusive), from the record's FFT (mean removed).

    The paper's 4-8 Hz band is where the seated human body resonates (the band-stop target).
    """
    a = _signal(x, fs)
    a = a - a.mean()
    lo, hi = band_hz
    if not 0 <= lo < hi:
        raise AnalysisInputError(f"band {band_hz} must have 0 <= low < high")
    spec = np.fft.rfft(a)
    f = np.fft.rfftfreq(a.size, 1.0 / fs)
    power = np.abs(spec) ** 2
    power[1:] *= 2.0
    if a.size % 2 == 0:
        power[-1] /= 2.0
    power /= a.size**2
    total = float(np.sum(power))
    sel = (f >= lo) & (f <= hi)
    pb = float(np.sum(power[sel]))
    return BandRms((float(lo), float(hi)), math.sqrt(pb), math.sqrt(total),
                   pb / total if total > 0 else float("nan"), fs / a.size)


@dataclass(frozen=True)
class Transmissibility:
    """Seat/differential transmissibility H1 = G_xy / G_xx with coherence γ² (Welch).

    x is the input (differential, unsprung), y the output (seat). ``magnitude`` = |H1|,
    ``phase_deg`` = arg H1; ``coherence`` near 1 where the seat motion is linearly explained by the
    differential motion.
    """

    frequency_hz: np.ndarray = field(repr=False)
    h1: np.ndarray = field(repr=False)
    magnitude: np.ndarray = field(repr=False)
    phase_deg: np.ndarray = field(repr=False)
    coherence: np.ndarray = field(repr=False)
    fs: float
    nperseg: int
    n_averages: int
    resolution_hz: float
    estimator: str = "H1"


def transmissibility(input_x, output_y, fs: float, *, resolution_hz: float = 0.25,
                     min_averages: int = 16) -> Transmissibility:
    """H1 transmissibility and coherence from ``input_x`` (differential) to ``output_y`` (seat)."""
    x = _signal(input_x, fs, "input")
    y = _signal(output_y, fs, "output")
    if x.size != y.size:
        raise AnalysisInputError(f"input and output lengths differ ({x.size} vs {y.size})")
    nper = _nperseg(x.size, fs, resolution_hz, min_averages)
    kw = dict(fs=fs, window="hann", nperseg=nper, noverlap=nper // 2, detrend="constant")
    f, pxx = signal.welch(x, **kw)
    _, pyy = signal.welch(y, **kw)
    _, pxy = signal.csd(x, y, **kw)
    with np.errstate(divide="ignore", invalid="ignore"):
        h1 = pxy / pxx
        coh = np.abs(pxy) ** 2 / (pxx * pyy)
    h1 = np.where(np.isfinite(h1), h1, np.nan)
    coh = np.clip(np.where(np.isfinite(coh), coh, np.nan), 0.0, 1.0)
    n_avg = max(1, 1 + (x.size - nper) // (nper - nper // 2))
    return Transmissibility(f, h1, np.abs(h1), np.degrees(np.angle(h1)), coh, float(fs), nper,
                            n_avg, fs / nper)
