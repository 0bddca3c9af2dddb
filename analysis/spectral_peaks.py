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
    "no_peak_reason",
    "NOISE_FLOOR_RATIO",
    "ModePeak",
    "RideModes",
    "peak_name",
    "ride_modes",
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
    """Peaks of one signal's Welch PSD in the sprung (body) and unsprung (wheel) bands.

    A band without a peak (:func:`no_peak_reason`) holds ``None`` and says why in
    ``sprung_reason`` / ``unsprung_reason`` ("" when there is a peak). Which of these is a
    natural frequency depends on the sensor: :func:`ride_modes`.
    """

    sprung: SpectralPeak | None
    unsprung: SpectralPeak | None
    spectrum: PowerSpectrum = field(repr=False)
    warnings: tuple[str, ...] = ()
    sprung_reason: str = ""
    unsprung_reason: str = ""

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
    warnings, peaks, reasons = [], [], []
    # Warnings name the band by its edges: on the seat the 5-20 Hz maximum is not the wheel
    # mode, so "unsprung" would say what it is not (which peak is which mode: ride_modes).
    for band in (sprung_band_hz, unsprung_band_hz):
        if band[1] > fs / 2:
            warnings.append(f"{band[0]:g}-{band[1]:g} Hz band reaches above Nyquist "
                            f"({fs / 2:g} Hz); searched only up to Nyquist")
        searched = (band[0], min(band[1], fs / 2))
        pk = find_peak(psd.frequency_hz, psd.psd, searched,
                       resolution_hz=psd.resolution_hz, dof=dof, confidence=confidence)
        reason = ""
        if pk is None:
            reason = (f"no peak in band: {band[0]:g}-{band[1]:g} Hz has fewer than 3 bins at "
                      f"{psd.resolution_hz:.3g} Hz resolution; {too_short}")
        else:
            reason = no_peak_reason(psd, pk, searched)
            if reason:
                pk = None
            elif pk.at_band_edge:
                warnings.append(f"{band[0]:g}-{band[1]:g} Hz maximum at the band edge "
                                f"({pk.frequency_hz:.2f} Hz) "
                                "with the spectrum falling beyond it: a peak on the edge, "
                                "known only to its bin")
        if reason:
            warnings.append(f"{band[0]:g}-{band[1]:g} Hz band: {reason}")
        peaks.append(pk)
        reasons.append(reason)
    return NaturalFrequencies(peaks[0], peaks[1], psd, tuple(warnings), reasons[0], reasons[1])


#: A band maximum below this fraction of the spectrum's largest bin is no measured power:
#: 100 dB, beyond the 96 dB dynamic range of a 16-bit sensor (the MPU-6050's ADC).
NOISE_FLOOR_RATIO = 1e-10
#: Confidence of the prominence and band-edge tests (the quantile of F(ν, ν)).
PEAK_CONFIDENCE = 0.9
#: A maximum this many bins or fewer from a band edge must fall beyond the edge to be a peak.
EDGE_BINS = 2


def no_peak_reason(psd: PowerSpectrum, peak: SpectralPeak, band_hz) -> str:
    """Why the maximum ``peak`` of ``psd`` in ``band_hz`` is no peak, or "" if it is one.

    Three rules, each a statement about the Welch estimate, whose bins scatter as χ²_ν / ν
    with ν = :func:`welch_dof` (the ratio of two bins of equal true level is F(ν, ν), and
    F_q is its ``PEAK_CONFIDENCE`` quantile):

    1. **Noise floor**: the maximum must exceed ``NOISE_FLOOR_RATIO`` (1e-10) of the largest
       bin of the whole spectrum (above 0 Hz). Below it there is no measured power, only
       leakage and rounding (a pure 4 Hz sine leaves 1e-21 (m/s²)²/Hz in 0.5-3 Hz).
    2. **Prominence**: the maximum must stand out of the band's own level: maximum / median
       of the band's bins ≥ F_q. A flat band's highest bin is chance.
    3. **Band edge**: a maximum within ``EDGE_BINS`` (2) bins of an edge is a peak only if
       the spectrum falls beyond that edge: every one of the 2 bins just outside the band is
       significantly lower (< maximum / F_q). Otherwise the spectrum rises toward the edge
       (a slope whose top lies outside the band), or the spectrum ends there.
    """
    from scipy.special import fdtri

    f, v = psd.frequency_hz, psd.psd
    positive = v[f > 0]
    top = float(np.max(positive)) if positive.size else 0.0
    if not peak.value > NOISE_FLOOR_RATIO * top:
        return (f"no peak in band: no power above the noise floor (maximum "
                f"{peak.value:.2g} (m/s²)²/Hz, at most {NOISE_FLOOR_RATIO:g} of the spectrum's "
                f"largest bin)")
    dof = welch_dof(psd.n_averages, psd.nperseg, psd.window)
    f_q = float(fdtri(dof, dof, PEAK_CONFIDENCE))
    if peak.prominence < f_q:
        return (f"no peak in band: the maximum at {peak.bin_frequency_hz:.2f} Hz does not stand "
                f"out of the band (maximum / median {peak.prominence:.2f} < {f_q:.2f}, the "
                f"{PEAK_CONFIDENCE:.0%} scatter of {psd.n_averages} averages)")
    sel = np.flatnonzero((f >= band_hz[0]) & (f <= band_hz[1]))
    i = int(np.flatnonzero(f == peak.bin_frequency_hz)[0])
    for edge, k, beyond in ((band_hz[0], i - sel[0], range(sel[0] - EDGE_BINS, sel[0])),
                            (band_hz[1], sel[-1] - i, range(sel[-1] + 1, sel[-1] + 1 + EDGE_BINS))):
        if k > EDGE_BINS:
            continue
        out = [j for j in beyond if 0 <= j < f.size and f[j] > 0]
        if not out or max(v[j] for j in out) >= peak.value / f_q:
            return (f"no peak in band: maximum at {peak.bin_frequency_hz:.2f} Hz, within "
                    f"{EDGE_BINS} bins of the {edge:g} Hz band edge, and the spectrum "
                    + ("ends there" if not out else "rises toward the edge (a slope)"))
    return ""


@dataclass(frozen=True)
class ModePeak:
    """A band maximum named by what it is: a natural frequency, or only a band's maximum.

    name : "body (sprung)" (the seat's 0.5-3 Hz peak), "wheel (unsprung)" (the
        differential's 5-20 Hz peak), or what else it is ("seat 5-20 Hz maximum").
    sensor : the sensor whose spectrum it is from ("seat", "diff"); None if not recorded.
    frequency_hz : the peak's frequency, Hz; None without a peak.
    peak : the :class:`SpectralPeak`, or None with ``reason`` saying why ("no peak in band:
        ...", "differential z not recorded").
    """

    name: str
    sensor: str | None
    band_hz: tuple[float, float]
    frequency_hz: float | None
    peak: SpectralPeak | None
    reason: str = ""


@dataclass(frozen=True)
class RideModes:
    """The body and wheel modes of a record and the seat's 5-20 Hz maximum, each named.

    ``body`` is read off the seat (sprung mass), ``wheel`` off the differential (unsprung
    mass) and only there; ``seat_band_max`` is the seat's maximum in the unsprung band, which
    is the seat's response (body mode's tail, seat cushion) and not the wheel mode.
    """

    body: ModePeak
    wheel: ModePeak
    seat_band_max: ModePeak


def peak_name(sensor: str | None, band: str, band_hz) -> str:
    """What a band maximum of a sensor's spectrum is: a mode's name or "<sensor> a-b Hz maximum".

    Examples
    --------
    >>> peak_name("diff", "unsprung", (5.0, 20.0)), peak_name("seat", "unsprung", (5.0, 20.0))
    ('wheel (unsprung)', 'seat 5-20 Hz maximum')
    """
    if (sensor, band) == ("seat", "sprung"):
        return "body (sprung)"
    if (sensor, band) == ("diff", "unsprung"):
        return "wheel (unsprung)"
    who = {"diff": "differential"}.get(sensor or "", sensor or "")
    return f"{who} {band_hz[0]:g}-{band_hz[1]:g} Hz maximum"


def _mode(nf: NaturalFrequencies | None, sensor: str, band: str, band_hz, missing: str
          ) -> ModePeak:
    if nf is None:
        return ModePeak(peak_name(sensor, band, band_hz), None, tuple(band_hz), None, None,
                        missing)
    pk = getattr(nf, band)
    hz = pk.band_hz if pk is not None else tuple(float(b) for b in band_hz)
    if pk is None:
        return ModePeak(peak_name(sensor, band, hz), sensor, hz, None, None,
                        getattr(nf, f"{band}_reason") or "no peak in band")
    return ModePeak(peak_name(sensor, band, hz), sensor, hz, pk.frequency_hz, pk)


def ride_modes(seat: NaturalFrequencies | None, diff: NaturalFrequencies | None, *,
               sprung_band_hz=SPRUNG_BAND_HZ, unsprung_band_hz=UNSPRUNG_BAND_HZ) -> RideModes:
    """The body mode from the seat's spectrum, the wheel mode from the differential's.

    The one place that decides which peak is which mode (``analyze``, reports, the catalog,
    ``modal --measured`` and the live view all call it). Without a differential sensor there
    is no wheel mode: the seat's 5-20 Hz maximum is the seat's response, reported as
    ``seat_band_max`` under that name.

    Examples
    --------
    >>> fs = 250.0
    >>> t = np.arange(int(120 * fs)) / fs
    >>> seat = np.sin(2 * np.pi * 1.1 * t) + 0.1 * np.sin(2 * np.pi * 6.0 * t)
    >>> m = ride_modes(natural_frequency_peaks(seat, fs), None)
    >>> m.body.name, round(m.body.frequency_hz, 1), m.wheel.frequency_hz, m.wheel.reason
    ('body (sprung)', 1.1, None, 'differential z not recorded')
    >>> m.seat_band_max.name, round(m.seat_band_max.frequency_hz, 1)
    ('seat 5-20 Hz maximum', 6.0)
    """
    return RideModes(
        _mode(seat, "seat", "sprung", sprung_band_hz, "seat z not recorded"),
        _mode(diff, "diff", "unsprung", unsprung_band_hz, "differential z not recorded"),
        _mode(seat, "seat", "unsprung", unsprung_band_hz, "seat z not recorded"))
