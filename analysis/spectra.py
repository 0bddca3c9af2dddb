"""Spectra of ride vibration: Welch PSD, FFT amplitude spectrum, band r.m.s., and
seat/differential transmissibility (H1) with coherence, each over the gap-free stretches of a
recording.

Every estimate takes the whole series and, optionally, its gap-free stretches
(``pieces``, :class:`analysis.stretches.Piece`: rows of the series); without them the series is
one stretch. Welch segments lie wholly inside one stretch and never cross a junction or a gap:
each stretch's segments are averaged by :mod:`scipy.signal` (Hann, 50 % overlap, each
segment's mean removed) and the stretches' averages are combined weighted by their number of
segments, which is one Welch average over all the segments. For H1 and coherence the auto- and
cross-spectra are averaged over the same segments before dividing (Bendat & Piersol, Random
Data, 9.2). The band r.m.s. takes each stretch's own FFT. A single stretch gets exactly the
one-record estimate. The result carries the :class:`analysis.stretches.SegmentPlan` (which
segments, which stretches were left out). Peaks of these spectra are in
:mod:`analysis.spectral_peaks`.

Examples
--------
>>> import numpy as np
>>> from analysis.stretches import Piece
>>> fs = 250.0
>>> t = np.arange(int(60 * fs)) / fs
>>> x = np.r_[np.sin(2 * np.pi * 1.1 * t), 5 + np.cos(2 * np.pi * 1.1 * t)]
>>> pieces = (Piece(0, t.size, "lap 1"), Piece(t.size, 2 * t.size, "lap 2"))
>>> psd = welch_psd(x, fs, pieces=pieces, resolution_hz=0.1)
>>> psd.plan.n_segments, psd.plan.nperseg, [p.n_segments for p in psd.plan.used]
(22, 2500, [11, 11])
>>> float(psd.frequency_hz[np.argmax(psd.psd)])
1.1
"""

from __future__ import annotations

import math
from collections import deque
from dataclasses import dataclass, field

import numpy as np
from scipy import signal

from analysis.errors import AnalysisInputError
from analysis.stretches import SegmentPlan, piece_rows, plan_segments, whole_record

__all__ = [
    "PowerSpectrum",
    "welch_psd",
    "AmplitudeSpectrum",
    "amplitude_spectrum",
    "RunningWelch",
    "BandRms",
    "band_rms",
    "Transmissibility",
    "transmissibility",
]

def _signal(x, fs: float, name: str = "signal") -> np.ndarray:
    a = np.asarray(x, dtype=float)
    if a.ndim != 1 or a.size < 8:
        raise AnalysisInputError(f"{name}: need a 1-D record of at least 8 samples, got {a.shape}")
    if not np.all(np.isfinite(a)):
        raise AnalysisInputError(f"{name}: contains NaN/inf samples; clean or trim the record")
    if not np.isfinite(fs) or fs <= 0:
        raise AnalysisInputError(f"sample rate {fs!r} is not a positive number")
    return a


@dataclass(frozen=True)
class PowerSpectrum:
    """One-sided power spectral density, (m/s²)²/Hz, by Welch's method (Hann, 50 % overlap).

    ``n_averages`` is the number of segments over all stretches; ``plan`` says which stretches
    they lie in and which were left out (``None`` for a running estimate, :class:`RunningWelch`).
    """

    frequency_hz: np.ndarray = field(repr=False)
    psd: np.ndarray = field(repr=False)
    fs: float
    nperseg: int
    n_averages: int
    resolution_hz: float
    window: str = "hann"
    detrend: str = "constant"
    plan: SegmentPlan | None = field(default=None, repr=False)


def _series(x, fs: float, pieces, name: str = "signal") -> tuple[np.ndarray, tuple]:
    """The series as floats and its stretches: without ``pieces`` the whole record is checked
    (1-D, at least 8 finite samples) and is one stretch; with them each piece is checked when
    it is read (:func:`analysis.stretches.piece_rows`)."""
    if pieces is None:
        a = _signal(x, fs, name)
        return a, whole_record(a.size)
    a = np.asarray(x, dtype=float)
    if a.ndim != 1:
        raise AnalysisInputError(f"{name}: need a 1-D series, got shape {a.shape}")
    return a, whole_record(a.size, pieces)


def _mean_over_segments(parts):
    """The mean over every segment of ``(n_segments, spectrum)`` parts, one per stretch.

    A single stretch is returned as it is (exactly the one-record estimate); several are
    weighted by their segment counts.
    """
    if len(parts) == 1:
        return parts[0][1]
    total = None
    for w, spec in parts:
        total = spec * w if total is None else total + spec * w
    return total / sum(w for w, _ in parts)


def welch_psd(x, fs: float, *, pieces=None, resolution_hz: float = 0.1,
              min_averages: int = 8) -> PowerSpectrum:
    """Welch PSD of ``x`` with segments of 1/resolution_hz seconds inside its gap-free stretches.

    Parameters
    ----------
    x : array_like
        Acceleration, m/s²: the whole series.
    fs : float
        Sample rate, Hz.
    pieces : iterable of analysis.stretches.Piece, optional
        Gap-free row ranges of ``x`` (:func:`analysis.stretches.split_pieces`); default: all of
        ``x`` is one stretch. No segment crosses from one piece to the next.
    resolution_hz : float
        Wanted frequency resolution (bin spacing); the actual one is in the result.
    min_averages : int
        At least this many (50 % overlapping) segments over all stretches: shorter segments
        when the stretches are short (:func:`analysis.stretches.plan_segments`).
    """
    a, pcs = _series(x, fs, pieces)
    plan = plan_segments(pcs, fs, resolution_hz=resolution_hz, min_averages=min_averages)
    parts = []
    for p in plan.used:
        f, pxx = signal.welch(piece_rows(a, p, "signal"), fs=fs, window="hann",
                              nperseg=plan.nperseg, noverlap=plan.noverlap, detrend="constant",
                              scaling="density")
        parts.append((p.n_segments, pxx))
    return PowerSpectrum(f, _mean_over_segments(parts), float(fs), plan.nperseg,
                         plan.n_segments, plan.resolution_hz, plan=plan)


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
    """r.m.s. of the part of a signal between two frequencies (FFT, Parseval), m/s².

    ``resolution_hz`` is the coarsest stretch's FFT bin; ``skipped`` are the stretches left out
    as shorter than 8 samples.
    """

    band_hz: tuple[float, float]
    rms: float
    total_rms: float
    fraction_of_power: float
    resolution_hz: float
    skipped: tuple = ()


def _band_power(a: np.ndarray, fs: float, lo: float, hi: float) -> tuple[float, float]:
    """Mean square of ``a`` (its mean removed) in ``lo``-``hi`` and in all, by Parseval."""
    a = a - a.mean()
    spec = np.fft.rfft(a)
    f = np.fft.rfftfreq(a.size, 1.0 / fs)
    power = np.abs(spec) ** 2
    power[1:] *= 2.0
    if a.size % 2 == 0:
        power[-1] /= 2.0
    power /= a.size**2
    sel = (f >= lo) & (f <= hi)
    return float(np.sum(power[sel])), float(np.sum(power))


def band_rms(x, fs: float, band_hz: tuple[float, float] = (4.0, 8.0), *, pieces=None) -> BandRms:
    """r.m.s. of ``x`` between ``band_hz`` (inclusive), from each gap-free stretch's FFT.

    Each stretch's FFT has its own mean removed, and the stretches' band and total mean
    squares are averaged weighted by their samples, so a junction's step adds no power; a
    single stretch is the record's FFT. Stretches shorter than 8 samples are left out
    (``skipped``). The paper's 4-8 Hz band is where the seated human body resonates (the
    band-stop target).

    Parameters
    ----------
    x : array_like
        The whole series, m/s².
    fs : float
        Sample rate, Hz.
    band_hz : tuple
        Low and high edge, Hz (inclusive).
    pieces : iterable of analysis.stretches.Piece, optional
        Gap-free row ranges of ``x``; default: all of ``x`` is one stretch.
    """
    lo, hi = band_hz
    a, pcs = _series(x, fs, pieces)
    if not 0 <= lo < hi:
        raise AnalysisInputError(f"band {band_hz} must have 0 <= low < high")
    used = pcs if len(pcs) == 1 else tuple(p for p in pcs if p.n_samples >= 8)
    if not used:
        raise AnalysisInputError("no gap-free stretch of at least 8 samples for the band r.m.s.")
    parts = [(p.n_samples, _band_power(_signal(a[p.start:p.stop], fs), fs, lo, hi))
             for p in used]
    skipped = tuple(p for p in pcs if p not in used)
    if len(parts) == 1:
        pb, total = parts[0][1]
    else:
        # Weighted by samples: the mean square over every sample of every stretch.
        n = sum(k for k, _ in parts)
        pb = sum(k * math.sqrt(b) ** 2 for k, (b, _) in parts) / n
        total = sum(k * math.sqrt(t) ** 2 for k, (_, t) in parts) / n
    return BandRms((float(lo), float(hi)), math.sqrt(pb), math.sqrt(total),
                   pb / total if total > 0 else float("nan"),
                   max(fs / k for k, _ in parts), skipped)


@dataclass(frozen=True)
class Transmissibility:
    """Seat/differential transmissibility H1 = G_xy / G_xx with coherence γ² (Welch).

    x is the input (differential, unsprung), y the output (seat). ``magnitude`` = |H1|,
    ``phase_deg`` = arg H1; ``coherence`` near 1 where the seat motion is linearly explained by the
    differential motion. ``plan``: the Welch segments per gap-free stretch.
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
    plan: SegmentPlan | None = field(default=None, repr=False)


def transmissibility(input_x, output_y, fs: float, *, pieces=None, resolution_hz: float = 0.25,
                     min_averages: int = 16) -> Transmissibility:
    """H1 = G_xy / G_xx and γ² = |G_xy|² / (G_xx G_yy) over segments inside the stretches.

    ``input_x`` is the differential (unsprung), ``output_y`` the seat: whole series on the same
    rows; ``pieces`` (gap-free row ranges, default: all rows one stretch) index into both. The
    spectra are averaged over all segments first and divided once: a coherence averaged piece
    by piece would be biased upwards by the few segments of each piece.
    """
    x, pcs = _series(input_x, fs, pieces, "input")
    y, _ = _series(output_y, fs, pieces, "output")
    if x.size != y.size:
        raise AnalysisInputError(f"input and output lengths differ ({x.size} vs {y.size})")
    plan = plan_segments(pcs, fs, resolution_hz=resolution_hz, min_averages=min_averages)
    kw = dict(fs=fs, window="hann", nperseg=plan.nperseg, noverlap=plan.noverlap,
              detrend="constant")
    sxx, syy, sxy = [], [], []
    for p in plan.used:
        xs, ys = piece_rows(x, p, "input"), piece_rows(y, p, "output")
        f, pxx = signal.welch(xs, **kw)
        sxx.append((p.n_segments, pxx))
        syy.append((p.n_segments, signal.welch(ys, **kw)[1]))
        sxy.append((p.n_segments, signal.csd(xs, ys, **kw)[1]))
    pxx, pyy, pxy = (_mean_over_segments(s) for s in (sxx, syy, sxy))
    with np.errstate(divide="ignore", invalid="ignore"):
        h1 = pxy / pxx
        coh = np.abs(pxy) ** 2 / (pxx * pyy)
    h1 = np.where(np.isfinite(h1), h1, np.nan)
    coh = np.clip(np.where(np.isfinite(coh), coh, np.nan), 0.0, 1.0)
    return Transmissibility(f, h1, np.abs(h1), np.degrees(np.angle(h1)), coh, float(fs),
                            plan.nperseg, plan.n_segments, plan.resolution_hz, plan=plan)
