"""ISO 2631-1:1997 clause 6 metrics of one axis: a_w, running r.m.s., MTVV, VDV, crest factor,
the total value, and the motion sickness dose value (clause 9).

Layers:

* plain functions on an already weighted signal (:func:`weighted_rms`, :func:`running_rms`,
  :func:`vibration_dose_value`, ...);
* :func:`weight_continuous` - weight one axis once per continuous stretch (split at gaps, never
  across one) with its running r.m.s., so laps and segments are evaluated as slices of it;
* :func:`evaluate_weighted` - the clause 6 quantities of an already weighted signal (or a slice
  of one, with the running r.m.s. of its whole stretch);
* :func:`evaluate_axis` - weight one axis and compute everything clause 6 asks for.

Examples
--------
>>> import numpy as np
>>> fs = 250.0
>>> t = np.arange(int(60 * fs)) / fs
>>> z = 1.0 * np.sqrt(2) * np.sin(2 * np.pi * 6.3 * t)
>>> r = evaluate_axis(z, fs, axis="z")
>>> round(r.weighted_rms, 2)    # |Wk(6.3 Hz)| = 1.054
1.05
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from analysis.errors import AnalysisInputError
from analysis.weighting import WEIGHTINGS, band_coverage, weight

__all__ = [
    "TAU_S",
    "weighted_rms",
    "running_rms",
    "vibration_dose_value",
    "combine_vdv",
    "crest_factor",
    "AxisEvaluation",
    "WeightedSignal",
    "weight_continuous",
    "evaluate_weighted",
    "evaluate_axis",
    "TotalValue",
    "total_value",
    "MotionSicknessDose",
    "motion_sickness_dose",
]

#: Integration time of the running r.m.s., s (ISO 2631-1 6.3.1, "1 s recommended").
TAU_S = 1.0

_MTVV_RATIO = 1.5  # ISO 2631-1 6.3.3 Eq. (6)
_VDV_RATIO = 1.75  # ISO 2631-1 6.3.3 Eq. (7)
_CREST_LIMIT = 9.0  # ISO 2631-1 6.2.1: the basic method is normally sufficient for CF <= 9


def _as_signal(x, fs: float, *, min_duration_s: float = 0.0) -> np.ndarray:
    a = np.asarray(x, dtype=float)
    if a.ndim != 1:
        raise AnalysisInputError(f"expected a 1-D signal, got shape {a.shape}")
    if a.size == 0:
        raise AnalysisInputError("empty signal: no samples to evaluate")
    if not np.all(np.isfinite(a)):
        raise AnalysisInputError(
            f"signal has {int(np.sum(~np.isfinite(a)))} NaN/inf samples; clean or trim the record"
        )
    if not np.isfinite(fs) or fs <= 0:
        raise AnalysisInputError(f"sample rate {fs!r} is not a positive number")
    if a.size / fs < min_duration_s:
        raise AnalysisInputError(
            f"record is {a.size / fs:.3g} s long; at least {min_duration_s:g} s is needed for the "
            f"{TAU_S:g} s running r.m.s. (ISO 2631-1 6.3.1); use a longer record"
        )
    return a


def weighted_rms(aw) -> float:
    """a_w = √((1/T)∫a_w² dt) of an already weighted signal, m/s² (ISO 2631-1 6.1, Eq. 1)."""
    a = np.asarray(aw, dtype=float)
    return float(np.sqrt(np.mean(a * a)))


def running_rms(aw, fs: float, *, tau_s: float = TAU_S, method: str = "linear") -> np.ndarray:
    """Running r.m.s. of a weighted signal (ISO 2631-1 6.3.1).

    ``method="linear"``: Eq. (2), √((1/τ)∫_{t0-τ}^{t0} a_w² dt); the first τ seconds integrate only
    what exists (so they read low, never high). ``method="exponential"``: Eq. (3) as in ISO 8041,
    P[n] = (1-α)P[n-1] + α·x[n]², α = 1 - e^(-1/(τ fs)), starting from P = 0.
    """
    a = np.asarray(aw, dtype=float)
    sq = a * a
    if method == "linear":
        n = max(1, int(round(tau_s * fs)))
        c = np.concatenate([[0.0], np.cumsum(sq)])
        start = np.maximum(np.arange(1, len(a) + 1) - n, 0)
        win = c[1:] - c[start]
        return np.sqrt(np.maximum(win, 0.0) / n)
    if method == "exponential":
        from scipy.signal import lfilter

        alpha = 1.0 - math.exp(-1.0 / (tau_s * fs))
        return np.sqrt(np.maximum(lfilter([alpha], [1.0, alpha - 1.0], sq), 0.0))
    raise AnalysisInputError(f"unknown running r.m.s. method {method!r}; use linear or exponential")


def vibration_dose_value(aw, fs: float) -> float:
    """VDV = (∫a_w⁴ dt)^¼ in m/s^1.75 (ISO 2631-1 6.3.2, Eq. 5)."""
    a = np.asarray(aw, dtype=float)
    sq = a * a  # (a²)² is several times faster than a**4
    return float((np.sum(sq * sq) / fs) ** 0.25)


def combine_vdv(vdvs) -> float:
    """VDV_tot = (Σ VDV_i⁴)^¼ over several periods (ISO 2631-1 6.3.2)."""
    v = np.asarray(list(vdvs), dtype=float)
    return float(np.sum(v**4) ** 0.25)


def crest_factor(aw) -> float:
    """Crest factor = max|a_w(t)| / a_w on the weighted signal (ISO 2631-1 6.2.1)."""
    a = np.asarray(aw, dtype=float)
    rms = weighted_rms(a)
    return float(np.max(np.abs(a)) / rms) if rms > 0 else float("nan")


@dataclass(frozen=True)
class AxisEvaluation:
    """Clause 6 quantities of one axis.

    Attributes
    ----------
    axis, weighting : e.g. ``"z"``, ``"Wk"``.
    filter_method : ``"fft"`` (analog H per bin), ``"fitted"``, ``"matched"`` or ``"bilinear"`` IIR.
    fs, n_samples, duration_s : the record.
    weighted_rms : a_w, m/s² (6.1 Eq. 1).
    mtvv, mtvv_time_s : max of the running r.m.s. (6.3.1 Eq. 4) with ``running_method`` and τ.
    mtvv_linear, mtvv_exponential : both running r.m.s. variants (Eq. 2 and Eq. 3).
    vdv : m/s^1.75 (6.3.2 Eq. 5).
    peak : max |a_w(t)|, m/s². peak_unweighted : max |a(t)| of the input.
    crest_factor : peak / a_w (6.2.1).
    mtvv_ratio, vdv_ratio : MTVV/a_w and VDV/(a_w T^¼) (6.3.3 Eqs. 6, 7).
    additional_methods_needed : any of CF > 9, MTVV/a_w > 1.5, VDV/(a_w T^¼) > 1.75.
    reasons : which criteria fired, in words.
    valid_band_hz : the band the weighting is realised correctly in at this fs.
    warnings : sentences for the user (rate cannot represent the band, ...).
    """

    axis: str
    weighting: str
    filter_method: str
    fs: float
    n_samples: int
    duration_s: float
    weighted_rms: float
    mtvv: float
    mtvv_time_s: float
    running_method: str
    tau_s: float
    mtvv_linear: float
    mtvv_exponential: float
    vdv: float
    peak: float
    peak_unweighted: float
    crest_factor: float
    mtvv_ratio: float
    vdv_ratio: float
    additional_methods_needed: bool
    reasons: tuple[str, ...]
    valid_band_hz: tuple[float, float]
    warnings: tuple[str, ...]
    clause: str = "ISO 2631-1:1997 6.1 (Eq. 1), 6.2.1, 6.3.1 (Eqs. 2-4), 6.3.2 (Eq. 5), 6.3.3"


@dataclass(frozen=True)
class WeightedSignal:
    """One axis weighted once per continuous stretch, with its running r.m.s.

    Attributes
    ----------
    weighted : (n,) weighted acceleration a_w(t), m/s²; NaN where the input was missing or a
        stretch was too short to weight.
    running_linear, running_exponential : (n,) running r.m.s. (ISO 2631-1 6.3.1 Eqs. 2, 3) of
        each stretch, restarted at every stretch.
    full_window : (n,) True where the linear running r.m.s. integrates a full ``tau_s`` inside
        its stretch (only those count for MTVV, 6.3.1 Eq. 4).
    stretches : ``(start, stop)`` index pairs of the continuous stretches that were weighted.
    weighting, filter_method, tau_s : how.
    """

    weighted: np.ndarray = field(repr=False)
    running_linear: np.ndarray = field(repr=False)
    running_exponential: np.ndarray = field(repr=False)
    full_window: np.ndarray = field(repr=False)
    stretches: tuple[tuple[int, int], ...]
    weighting: str
    filter_method: str
    tau_s: float

    def running(self, sl: slice) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """``(linear, exponential, full_window)`` over ``sl``, for :func:`evaluate_weighted`."""
        return self.running_linear[sl], self.running_exponential[sl], self.full_window[sl]

    def stretches_in(self, sl: slice) -> tuple[tuple[int, int], ...]:
        """The stretches ``(start, stop)`` that the index range ``sl`` overlaps."""
        return tuple((a, b) for a, b in self.stretches if a < sl.stop and b > sl.start)


def weight_continuous(x, fs: float, weighting: str, *, breaks=(), filter_method: str = "fft",
                      tau_s: float = TAU_S) -> WeightedSignal:
    """Weight a whole record once per continuous stretch; never filter across a gap.

    Weighting a short stretch on its own differs from the same samples weighted inside the
    continuous record (start-up of the 0.4 Hz high-pass and the FFT padding at the edges), so
    laps and segments are evaluated as slices of this signal (:func:`evaluate_weighted`).

    Parameters
    ----------
    x : array_like, shape (n,)
        Acceleration in m/s²; non-finite samples split the record too (they stay NaN).
    fs : float
        Sample rate in Hz.
    weighting : str
        ``"Wk"``, ``"Wd"``, ...
    breaks : sequence of int
        Indices where a new continuous stretch starts (a recorded gap lies before them).
    filter_method : str
        Realisation of the weighting (see :func:`analysis.weighting.weight`).
    tau_s : float
        Running r.m.s. integration time (1 s, 6.3.1).

    Returns
    -------
    WeightedSignal

    Examples
    --------
    >>> import numpy as np
    >>> x = np.random.default_rng(1).normal(size=2500)
    >>> w = weight_continuous(x, 250.0, "Wk", breaks=[1000])
    >>> w.stretches
    ((0, 1000), (1000, 2500))
    """
    a = np.asarray(x, dtype=float)
    if a.ndim != 1:
        raise AnalysisInputError(f"expected a 1-D signal, got shape {a.shape}")
    if not np.isfinite(fs) or fs <= 0:
        raise AnalysisInputError(f"sample rate {fs!r} is not a positive number")
    if weighting not in WEIGHTINGS:
        raise AnalysisInputError(f"unknown weighting {weighting!r}; use one of {', '.join(WEIGHTINGS)}")
    n = a.size
    finite = np.isfinite(a)
    # Stretch edges: the given breaks and the edges of every run of finite samples.
    edges = {0, n}
    edges.update(int(b) for b in breaks if 0 < int(b) < n)
    change = np.flatnonzero(np.diff(finite.astype(np.int8))) + 1
    edges.update(int(c) for c in change)
    edges = sorted(edges)
    aw = np.full(n, np.nan)
    lin = np.full(n, np.nan)
    expo = np.full(n, np.nan)
    full = np.zeros(n, bool)
    n_tau = max(1, int(round(tau_s * fs)))
    stretches = []
    for lo, hi in zip(edges[:-1], edges[1:]):
        if hi <= lo or not finite[lo]:
            continue
        try:
            seg = weight(a[lo:hi], fs, weighting, method=filter_method)
        except AnalysisInputError:
            continue  # too short to weight: stays NaN, so a slice over it is "not evaluated"
        stretches.append((lo, hi))
        aw[lo:hi] = seg
        lin[lo:hi] = running_rms(seg, fs, tau_s=tau_s, method="linear")
        expo[lo:hi] = running_rms(seg, fs, tau_s=tau_s, method="exponential")
        full[lo + n_tau - 1:hi] = True
    return WeightedSignal(aw, lin, expo, full, tuple(stretches), weighting, filter_method,
                          float(tau_s))


def evaluate_weighted(aw, fs: float, *, axis: str = "z", weighting: str | None = None,
                      running=None, unweighted=None, filter_method: str = "fft",
                      running_method: str = "linear", tau_s: float = TAU_S) -> AxisEvaluation:
    """The clause 6 quantities of an already weighted signal (or a slice of one).

    a_w, VDV, peak and crest factor are computed over ``aw``; MTVV is the maximum of the
    running r.m.s. over the same samples. Give ``running`` when ``aw`` is a slice of a longer
    weighted stretch: the running r.m.s. of the whole stretch over the slice's samples, so the
    first second of a segment integrates the second before it (6.3.1).

    Parameters
    ----------
    aw : array_like, shape (n,)
        Weighted acceleration, m/s².
    fs : float
        Sample rate in Hz.
    axis, weighting : str
        Labels (the weighting was applied already); weighting defaults to Wk for z, Wd else.
    running : tuple of 3 arrays, optional
        ``(linear, exponential, full_window)`` over the same samples, e.g.
        :meth:`WeightedSignal.running`; default: computed from ``aw`` itself.
    unweighted : array_like, optional
        The input acceleration over the same samples, for ``peak_unweighted`` (NaN without).
    filter_method, running_method, tau_s
        As in :func:`evaluate_axis`.

    Returns
    -------
    AxisEvaluation

    Examples
    --------
    >>> import numpy as np
    >>> from analysis.weighting import weight
    >>> x = np.random.default_rng(0).normal(size=25000)
    >>> w = weight_continuous(x, 250.0, "Wk")
    >>> sl = slice(5000, 6000)
    >>> r = evaluate_weighted(w.weighted[sl], 250.0, running=w.running(sl))
    >>> bool(np.isclose(r.weighted_rms, np.sqrt(np.mean(w.weighted[sl] ** 2))))
    True
    """
    aw = _as_signal(aw, fs, min_duration_s=tau_s)
    w_name = weighting or ("Wk" if axis == "z" else "Wd")
    if w_name not in WEIGHTINGS:
        raise AnalysisInputError(f"unknown weighting {w_name!r}; use one of {', '.join(WEIGHTINGS)}")
    if running_method not in ("linear", "exponential"):
        raise AnalysisInputError(f"unknown running r.m.s. method {running_method!r}")
    n = len(aw)
    if running is None:
        lin = running_rms(aw, fs, tau_s=tau_s, method="linear")
        expo = running_rms(aw, fs, tau_s=tau_s, method="exponential")
        full = np.arange(n) >= max(0, int(round(tau_s * fs)) - 1)
    else:
        lin, expo, full = (np.asarray(r) for r in running)
        full = full.astype(bool)
        if not (lin.shape == expo.shape == full.shape == (n,)):
            raise AnalysisInputError("running r.m.s. must cover the same samples as the signal")
    # MTVV: only running values with a full window count (the first tau_s integrates less);
    # a slice with none (inside a stretch's first second) takes what there is.
    if not np.any(full):
        full = np.zeros(n, bool)
        full[-1] = True
    idx = np.flatnonzero(full)
    run = lin if running_method == "linear" else expo
    i_max = int(idx[int(np.argmax(run[idx]))])
    a = None if unweighted is None else np.asarray(unweighted, dtype=float)
    peak_unweighted = (float(np.max(np.abs(a - np.mean(a)))) if a is not None and a.size
                       else float("nan"))
    return _clause6(aw, fs, axis, w_name, filter_method, running_method, tau_s,
                    float(run[i_max]), i_max, float(np.max(lin[idx])), float(np.max(expo[idx])),
                    peak_unweighted)


def evaluate_axis(x, fs: float, *, axis: str = "z", weighting: str | None = None,
                  filter_method: str = "fft", running_method: str = "linear",
                  tau_s: float = TAU_S) -> AxisEvaluation:
    """Weight one axis of acceleration and compute the clause 6 quantities.

    Parameters
    ----------
    x : array_like
        Acceleration in m/s² (gravity may be present: the weighting removes DC).
    fs : float
        Sample rate in Hz.
    axis : str
        ``"x"``, ``"y"`` or ``"z"`` (chooses the default weighting: Wd for x/y, Wk for z).
    weighting : str, optional
        Override the weighting (``"Wk"``, ``"Wd"``, ``"Wc"``, ...).
    filter_method : {"fft", "fitted", "matched", "bilinear"}
        Realisation of the weighting (see :func:`analysis.weighting.weight`).
    running_method : {"linear", "exponential"}
        Which running r.m.s. defines :attr:`AxisEvaluation.mtvv`; both are reported.
    tau_s : float
        Running r.m.s. integration time (1 s).

    Returns
    -------
    AxisEvaluation
    """
    a = _as_signal(x, fs, min_duration_s=tau_s)
    w_name = weighting or ("Wk" if axis == "z" else "Wd")
    if w_name not in WEIGHTINGS:
        raise AnalysisInputError(f"unknown weighting {w_name!r}; use one of {', '.join(WEIGHTINGS)}")
    aw = weight(a, fs, w_name, method=filter_method)
    return evaluate_weighted(aw, fs, axis=axis, weighting=w_name, unweighted=a,
                             filter_method=filter_method, running_method=running_method,
                             tau_s=tau_s)


def _clause6(aw, fs, axis, w_name, filter_method, running_method, tau_s, mtvv, i_max,
             mtvv_linear, mtvv_exponential, peak_unweighted) -> AxisEvaluation:
    valid, band_warning = band_coverage(w_name, fs, filter_method)
    n = len(aw)
    duration = n / fs
    rms = weighted_rms(aw)
    vdv = vibration_dose_value(aw, fs)
    peak = float(np.max(np.abs(aw)))
    cf = peak / rms if rms > 0 else float("nan")
    mtvv_ratio = mtvv / rms if rms > 0 else float("nan")
    vdv_ratio = vdv / (rms * duration**0.25) if rms > 0 else float("nan")
    reasons = []
    if cf > _CREST_LIMIT:
        reasons.append(f"crest factor {cf:.2f} > {_CREST_LIMIT:g} (6.2.1)")
    if mtvv_ratio > _MTVV_RATIO:
        reasons.append(f"MTVV/a_w = {mtvv_ratio:.2f} > {_MTVV_RATIO:g} (6.3.3 Eq. 6)")
    if vdv_ratio > _VDV_RATIO:
        reasons.append(f"VDV/(a_w T^1/4) = {vdv_ratio:.2f} > {_VDV_RATIO:g} (6.3.3 Eq. 7)")
    warnings = [band_warning] if band_warning else []
    if rms == 0:
        warnings.append(f"{axis}: the weighted signal is zero (a constant input?)")
    return AxisEvaluation(
        axis=axis, weighting=w_name, filter_method=filter_method, fs=float(fs), n_samples=n,
        duration_s=duration, weighted_rms=rms, mtvv=mtvv, mtvv_time_s=i_max / fs,
        running_method=running_method, tau_s=tau_s,
        mtvv_linear=mtvv_linear, mtvv_exponential=mtvv_exponential,
        vdv=vdv, peak=peak, peak_unweighted=peak_unweighted,
        crest_factor=cf, mtvv_ratio=mtvv_ratio, vdv_ratio=vdv_ratio,
        additional_methods_needed=bool(reasons), reasons=tuple(reasons),
        valid_band_hz=(float(valid[0]), float(valid[1])), warnings=tuple(warnings),
    )


@dataclass(frozen=True)
class TotalValue:
    """Vibration total value a_v = √(Σ k_i² a_wi²) (ISO 2631-1 6.5, Eq. 10), also for VDV."""

    purpose: str
    value: float
    k: tuple[float, ...]
    axes: tuple[str, ...]
    weightings: tuple[str, ...]
    components: tuple[float, ...]
    clause: str = "ISO 2631-1:1997 6.5 Eq. (10)"


def total_value(values, k, *, axes=("x", "y", "z"), weightings=("Wd", "Wd", "Wk"),
                purpose: str = "comfort_seat") -> TotalValue:
    """Root-sum-of-squares total value with multiplying factors ``k``."""
    v = np.asarray(values, dtype=float)
    kk = np.asarray(k, dtype=float)
    return TotalValue(purpose, float(np.sqrt(np.sum((kk * v) ** 2))), tuple(float(i) for i in kk),
                      tuple(axes), tuple(weightings), tuple(float(i) for i in v))



@dataclass(frozen=True)
class MotionSicknessDose:
    """MSDV_z = √(∫a_w² dt) with Wf, m/s^1.5 (ISO 2631-1 clause 9, Eq. 12)."""

    msdv: float
    weighted_rms: float
    duration_s: float
    weighting: str = "Wf"
    filter_method: str = "fft"
    warnings: tuple[str, ...] = ()
    clause: str = "ISO 2631-1:1997 9.2.2 / Annex D"


def motion_sickness_dose(z, fs: float, *, filter_method: str = "fft",
                         weighted=None) -> MotionSicknessDose:
    """MSDV of vertical acceleration ``z`` (m/s²) with the Wf weighting.

    ``weighted``: the Wf-weighted signal over the same samples when ``z`` is a slice of a longer
    continuous record (a slice of :func:`weight_continuous`); default: weight ``z`` itself.
    """
    a = _as_signal(z, fs)
    aw = weight(a, fs, "Wf", method=filter_method) if weighted is None else _as_signal(weighted, fs)
    if aw.shape != a.shape:
        raise AnalysisInputError("the weighted signal must cover the same samples as z")
    warnings = []
    if len(a) / fs < 20.0:
        warnings.append(f"MSDV over {len(a) / fs:.1f} s: Wf covers 0.1-0.5 Hz, which needs minutes "
                        f"of record to mean much")
    return MotionSicknessDose(float(np.sqrt(np.sum(aw * aw) / fs)), weighted_rms(aw),
                              len(a) / fs, "Wf", filter_method, tuple(warnings))
