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
from collections import deque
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
    "spectrum_peaks",
    "RunningWelch",
    "welch_dof",
    "BandRms",
    "band_rms",
    "Transmissibility",
    "transmissibility",
]

#: Where the sprung (body) and unsprung (wheel) natural frequencies are looked for.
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
    range_hz : only when the number of averages is known (:func:`spectrum_peaks`): from the
        lowest to the highest bin of the band whose level is statistically compatible with it
        (within the ``confidence`` quantile of the ratio of two averaged estimates, F(ν, ν)),
        i.e. where the true peak may lie. A resolved line spans one or two bins; a broad,
        damped mode (the tuk-tuk's wheel hop, ζ ≈ 0.4) spans several Hz.
    confidence : the confidence of ``range_hz``.
    """

    band_hz: tuple[float, float]
    frequency_hz: float
    bin_frequency_hz: float
    resolution_hz: float
    value: float
    prominence: float
    at_band_edge: bool
    source: str
    range_hz: tuple[float, float] | None = None
    confidence: float | None = None

    @property
    def uncertainty_hz(self) -> float | None:
        """Half the width of ``range_hz`` (at least half a bin); ``None`` without a range."""
        if self.range_hz is None:
            return None
        return max(0.5 * (self.range_hz[1] - self.range_hz[0]), 0.5 * self.resolution_hz)

    @property
    def resolved(self) -> bool | None:
        """Whether the peak is a line resolved to its bin (``range_hz`` spans at most 2 bins)."""
        if self.range_hz is None:
            return None
        return self.range_hz[1] - self.range_hz[0] <= 1.01 * self.resolution_hz


def welch_dof(n_averages: int, nperseg: int, window: str = "hann") -> float:
    """Equivalent degrees of freedom of a Welch PSD bin (50 % overlap), Welch (1967) eq. 12.

    Each segment's periodogram is χ² with 2 dof; overlapping segments are correlated by
    ρ = Σ w(n) w(n + S) ² / (Σ w²)² (Hann at 50 %: ρ ≈ 0.167² ≈ 0.028), which lowers the
    variance reduction of the average below 1/K.
    """
    k = max(1, int(n_averages))
    w = signal.get_window(window, int(nperseg))
    hop = int(nperseg) - int(nperseg) // 2
    rho = float(np.sum(w[hop:] * w[:w.size - hop]) ** 2 / np.sum(w * w) ** 2)
    return 2.0 * k / (1.0 + 2.0 * rho * (k - 1) / k)


def find_peak(frequency_hz, values, band_hz: tuple[float, float], *, resolution_hz: float,
              source: str = "welch_psd", dof: float | None = None,
              confidence: float = 0.9) -> SpectralPeak | None:
    """Largest value of a spectrum inside ``band_hz``; ``None`` if the band has < 3 bins.

    With ``dof`` (the equivalent degrees of freedom of each bin, :func:`welch_dof`), the
    result also carries ``range_hz``: the span of the band's bins that are not significantly
    lower than the maximum. Over a broad span (3 bins or more) the highest bin is chance (the
    others are as high within the estimate's scatter), so the peak frequency is the power
    centroid of those bins instead of the 3-bin parabola, which on a flat top only follows the
    noise; a resolved line (1–2 bins) keeps the parabola.
    """
    f = np.asarray(frequency_hz, dtype=float)
    v = np.asarray(values, dtype=float)
    sel = np.flatnonzero((f >= band_hz[0]) & (f <= band_hz[1]))
    if sel.size < 3:
        return None
    i = sel[int(np.argmax(v[sel]))]
    edge = i in (sel[0], sel[-1])
    fi = float(f[i])
    span = None
    broad = False
    if dof is not None and v[i] > 0:
        from scipy.special import fdtri

        # The ratio of two independent estimates of equal true level is F(ν, ν): a bin above
        # max / F_q may hold the true peak as well as the highest one does.
        # Every bin of the band counts, not only those next to the maximum: the scatter
        # dips single bins of a flat top below the threshold, and a range cut at such a dip
        # made the centroid jump by Hz from one second to the next.
        threshold = v[i] / float(fdtri(dof, dof, confidence))
        near = sel[v[sel] >= threshold]
        a, b = int(near[0]), int(near[-1])
        span = (float(f[a]), float(f[b]))
        broad = b - a >= 2
        if broad:
            fi = float(np.sum(f[near] * v[near]) / np.sum(v[near]))
    if not broad and not edge and 0 < i < len(v) - 1 and np.all(v[i - 1:i + 2] > 0):
        # Parabola through the log of the top three bins; the vertex lies within ± half a bin.
        ya, yb, yc = np.log(v[i - 1:i + 2])
        den = ya - 2 * yb + yc
        if den < 0:
            shift = float(np.clip(0.5 * (ya - yc) / den, -0.5, 0.5))
            fi = float(f[i] + shift * (f[1] - f[0]))
    med = float(np.median(v[sel]))
    return SpectralPeak((float(band_hz[0]), float(band_hz[1])), fi, float(f[i]),
                        float(resolution_hz), float(v[i]),
                        float(v[i] / med) if med > 0 else float("inf"), bool(edge), source,
                        span, float(confidence) if span is not None else None)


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
    return _peaks(psd, sprung_band_hz, unsprung_band_hz, None, 0.9)


def spectrum_peaks(psd: PowerSpectrum, *, sprung_band_hz=SPRUNG_BAND_HZ,
                   unsprung_band_hz=UNSPRUNG_BAND_HZ, confidence: float = 0.9
                   ) -> NaturalFrequencies:
    """Sprung and unsprung peaks of a given Welch PSD, each with the range where it may lie.

    Unlike :func:`natural_frequency_peaks` (the highest bin, parabola-refined), this uses the
    number of averages the PSD has: every peak carries ``range_hz`` (bins statistically
    compatible with the maximum at ``confidence``), and a broad peak is placed at the power
    centroid of that range (:func:`find_peak`). For live readouts, whose PSD of a heavily
    damped mode otherwise jumps between the bins of its flat top from one second to the next.

    Examples
    --------
    >>> fs = 250.0
    >>> t = np.arange(int(60 * fs)) / fs
    >>> x = np.sin(2 * np.pi * 1.1 * t) + 0.3 * np.sin(2 * np.pi * 9.8 * t)
    >>> p = spectrum_peaks(welch_psd(x, fs, resolution_hz=0.25))
    >>> round(p.unsprung.frequency_hz, 1), p.unsprung.resolved
    (9.8, True)
    """
    return _peaks(psd, sprung_band_hz, unsprung_band_hz,
                  welch_dof(psd.n_averages, psd.nperseg, psd.window), confidence)


def _peaks(psd: PowerSpectrum, sprung_band_hz, unsprung_band_hz, dof: float | None,
           confidence: float, *, too_short: str = "record too short") -> NaturalFrequencies:
    """The two band peaks of ``psd`` with their warnings (also used by
    :func:`analysis.stretches.natural_frequency_peaks`, whose ``too_short`` names stretches)."""
    fs = psd.fs
    warnings = []
    peaks = []
    for name, band in (("sprung", sprung_band_hz), ("unsprung", unsprung_band_hz)):
        if band[1] > fs / 2:
            warnings.append(f"{name} band {band[0]:g}-{band[1]:g} Hz reaches above Nyquist "
                            f"({fs / 2:g} Hz); searched only up to Nyquist")
        pk = find_peak(psd.frequency_hz, psd.psd, (band[0], min(band[1], fs / 2)),
                       resolution_hz=psd.resolution_hz, dof=dof, confidence=confidence)
        if pk is None:
            warnings.append(f"{name} band {band[0]:g}-{band[1]:g} Hz has fewer than 3 bins at "
                            f"{psd.resolution_hz:.3g} Hz resolution; {too_short}")
        elif pk.at_band_edge:
            warnings.append(f"{name} maximum at the band edge ({pk.frequency_hz:.2f} Hz): "
                            f"a slope, not a resonance peak")
        peaks.append(pk)
    return NaturalFrequencies(peaks[0], peaks[1], psd, tuple(warnings))


class RunningWelch:
    """Welch's PSD of a stream: each segment's periodogram is computed once, when its last
    sample arrives, and the PSD is the mean of the last ``seconds`` worth of them.

    The same estimate as :func:`welch_psd` over the same samples (Hann, 50 % overlap, mean
    removed per segment, fixed segment length ``fs / resolution_hz``), at the cost of the new
    segments only. Samples are placed by their sequence number: a gap (lost frames) or a
    restart drops the unfinished segment, so no segment spans missing samples (gaps are never
    papered over).

    Parameters
    ----------
    fs : float
        Sample rate, Hz.
    resolution_hz : float
        Bin spacing; the segment length is ``round(fs / resolution_hz)`` samples.
    seconds : float
        The average covers the segments of about the last ``seconds``.
    channels : int
        Signals fed side by side (columns of ``x`` in :meth:`update`).

    Examples
    --------
    >>> fs = 250.0
    >>> t = np.arange(int(30 * fs)) / fs
    >>> x = np.sin(2 * np.pi * 9.75 * t)[:, None]
    >>> rw = RunningWelch(fs, resolution_hz=0.25, seconds=20.0)
    >>> for k in range(0, t.size, 250):  # one second at a time
    ...     done = rw.update(np.arange(k, min(k + 250, t.size)), x[k:k + 250])
    >>> p = rw.spectrum(0)
    >>> p.n_averages, p.resolution_hz, float(p.frequency_hz[np.argmax(p.psd)])
    (9, 0.25, 9.75)
    """

    def __init__(self, fs: float, *, resolution_hz: float = 0.25, seconds: float = 60.0,
                 channels: int = 1) -> None:
        if not (np.isfinite(fs) and fs > 0):
            raise AnalysisInputError(f"sample rate {fs!r} is not a positive number")
        if not (np.isfinite(resolution_hz) and resolution_hz > 0):
            raise AnalysisInputError(
                f"frequency resolution {resolution_hz!r} Hz is not a positive number")
        self.fs = float(fs)
        self.nperseg = max(8, int(round(fs / resolution_hz)))
        self.hop = self.nperseg - self.nperseg // 2
        self.channels = int(channels)
        self.max_segments = max(1, int((seconds * fs - self.nperseg) // self.hop) + 1)
        self.frequency_hz = np.fft.rfftfreq(self.nperseg, 1.0 / self.fs)
        self._segments: deque[np.ndarray] = deque(maxlen=self.max_segments)
        self._pending = np.empty((0, self.channels))
        self._next_seq: int | None = None

    @property
    def n_averages(self) -> int:
        """Segments in the average now."""
        return len(self._segments)

    def reset(self) -> None:
        """Forget every segment and the unfinished one."""
        self._segments.clear()
        self._pending = np.empty((0, self.channels))
        self._next_seq = None

    def update(self, seq, x) -> int:
        """Feed samples ``x`` (n, channels) with their sequence numbers ``seq`` (n,), in order.

        Returns the number of segments completed by this call.
        """
        seq = np.asarray(seq, dtype=np.int64).ravel()
        x = np.asarray(x, dtype=float).reshape(seq.size, self.channels)
        if seq.size == 0:
            return 0
        if not np.all(np.isfinite(x)):
            raise AnalysisInputError("running spectrum: samples contain NaN/inf")
        # Contiguous runs of sequence numbers; a break (gap, restart) starts a new segment.
        breaks = np.flatnonzero(np.diff(seq) != 1) + 1
        done = 0
        for run_seq, run_x in zip(np.split(seq, breaks), np.split(x, breaks)):
            if self._next_seq is None or int(run_seq[0]) != self._next_seq:
                self._pending = np.empty((0, self.channels))
            self._pending = np.concatenate([self._pending, run_x])
            self._next_seq = int(run_seq[-1]) + 1
            done += self._segment()
        return done

    def _segment(self) -> int:
        n = (self._pending.shape[0] - self.nperseg) // self.hop + 1 if (
            self._pending.shape[0] >= self.nperseg) else 0
        if n <= 0:
            return 0
        starts = np.arange(n) * self.hop
        frames = self._pending[starts[:, None] + np.arange(self.nperseg)]  # (n, nperseg, ch)
        # One periodogram per segment, scaled exactly as scipy's welch (density, one-sided).
        _, p = signal.welch(np.moveaxis(frames, 1, -1), fs=self.fs, window="hann",
                            nperseg=self.nperseg, noverlap=0, detrend="constant", axis=-1)
        self._segments.extend(p)  # (n, channels, bins): the oldest fall out of the deque
        self._pending = self._pending[n * self.hop:]
        return n

    def spectrum(self, channel: int = 0) -> PowerSpectrum | None:
        """The mean of the segments held, for one channel; ``None`` before the first segment."""
        k = len(self._segments)
        if k == 0:
            return None
        psd = np.mean([seg[channel] for seg in self._segments], axis=0)
        return PowerSpectrum(self.frequency_hz, psd, self.fs, self.nperseg, k,
                             self.fs / self.nperseg)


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
