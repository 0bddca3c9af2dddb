"""Natural-frequency peaks of ride-vibration spectra: sprung (body) and unsprung (wheel).

The paper reads the body (sprung, ≈ 1 Hz) and wheel (unsprung, ≈ 10 Hz) natural frequencies off
the FFT of road data; :func:`natural_frequency_peaks` does that in the bands 0.5-3 Hz and 5-20 Hz
of a Welch PSD over the gap-free stretches of a record and says how finely the frequency is
resolved; :func:`spectrum_peaks` gives the same peaks of a PSD already estimated (the live
view), each with the range where it may lie.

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

from dataclasses import dataclass, field

import numpy as np
from scipy import signal

from analysis.spectra import PowerSpectrum, welch_psd

__all__ = [
    "SPRUNG_BAND_HZ",
    "UNSPRUNG_BAND_HZ",
    "SpectralPeak",
    "welch_dof",
    "find_peak",
    "NaturalFrequencies",
    "natural_frequency_peaks",
    "spectrum_peaks",
]

#: Where the sprung (body) and unsprung (wheel) natural frequencies are looked for.
SPRUNG_BAND_HZ = (0.5, 3.0)
UNSPRUNG_BAND_HZ = (5.0, 20.0)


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
    """Sprung (body) and unsprung (wheel) band peaks of one signal's Welch PSD."""

    sprung: SpectralPeak | None
    unsprung: SpectralPeak | None
    spectrum: PowerSpectrum = field(repr=False)
    warnings: tuple[str, ...] = ()

    @property
    def plan(self):
        """The PSD's Welch segments per gap-free stretch (:class:`analysis.stretches.SegmentPlan`)."""
        return self.spectrum.plan


def natural_frequency_peaks(x, fs: float, *, pieces=None, resolution_hz: float = 0.1,
                            sprung_band_hz=SPRUNG_BAND_HZ,
                            unsprung_band_hz=UNSPRUNG_BAND_HZ) -> NaturalFrequencies:
    """Peaks of the PSD in the sprung (0.5-3 Hz) and unsprung (5-20 Hz) bands.

    The PSD is :func:`analysis.spectra.welch_psd` of ``x`` over its gap-free stretches
    (``pieces``; default: all of ``x`` is one stretch); the plan of its segments is
    ``result.plan``.
    """
    psd = welch_psd(x, fs, pieces=pieces, resolution_hz=resolution_hz)
    too_short = ("record too short" if psd.plan is None or len(psd.plan.used) + len(
        psd.plan.skipped) <= 1 else "stretches too short")
    return _peaks(psd, sprung_band_hz, unsprung_band_hz, None, 0.9, too_short=too_short)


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
    """The two band peaks of ``psd`` with their warnings (``too_short`` ends the warning of a
    band with fewer than 3 bins)."""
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
