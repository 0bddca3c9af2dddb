"""Identify the suspension from two-sensor field data (seat = sprung, differential = unsprung).

The quarter car's sprung half gives the seat/differential transmissibility exactly:

    T(s) = A_seat / A_diff = X_s / X_u = (C_s s + k_s) / (m_s s² + C_s s + k_s)      (eq. 4)

so the measured T (H1 estimator, cross-spectrum over auto-spectrum) fixes k_s/m_s and C_s/m_s;
with an assumed sprung mass (Table II: 350 kg) that is k_s and C_s. The fit is linear first
(T·m_s s² = (1 − T)(C_s s + k_s) is linear in k_s and C_s) and then refined by weighted
nonlinear least squares on the complex T, each frequency weighted by the H1 estimator's random
error √((1 − γ²)/(2 n_d γ²))·|T| (Bendat & Piersol, Random Data, 9.2), with a standard error
from the Jacobian.

The measured T is the ratio of two sensors, so it carries their gain ratio: a seat sensor 0.5 %
more sensitive than the differential's scales T by 1.005, which moves C_s by about 0.4 %, far
more than the statistical error of a 20-minute record. The stated uncertainty therefore adds
the change of k_s and C_s when T is scaled by 1 ± σ_g, σ_g being the 1σ uncertainty of the gain
ratio: by default from the MPU-6050's sensitivity tolerance (±3 % per sensor, taken as uniform:
σ_g = √2·3 %/√3 = 2.45 %), or the value a calibration gives (``gain_ratio_std``).

The tyre stiffness is not in T. It shapes the differential's own spectrum, which is
|s² X_u/Z|²·Gz(f); assuming the road follows ISO 8608's slope (Gz ∝ f^-2, w = 2) the wheel
spectrum's shape fixes k_t (with k_s, C_s, m_u known) and its level fixes the road roughness.
This is "where the data allow": a road whose slope is not 2 biases k_t; the result says so.

Examples
--------
>>> from analysis.parameters import quarter_car_preset
>>> from analysis.road import iso8608_profile
>>> from analysis.quarter_car import simulate
>>> p = quarter_car_preset("field")
>>> road = iso8608_profile("C", 30, 600, 250, seed=5)
>>> r = simulate(p, road.z, 250)
>>> fit = identify(r.body_acceleration, r.wheel_acceleration, 250, speed_kmh=30)
>>> abs(fit.k_s / p.k_s - 1) < 0.05
True
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np
from scipy import optimize

from analysis.errors import AnalysisInputError
from analysis.road import N_MAX

__all__ = [
    "MPU6050_GAIN_RATIO_STD",
    "IdentifiedSuspension",
    "transmissibility_model",
    "measured_transmissibility",
    "fit_transmissibility",
    "fit_tyre_stiffness",
    "identify",
]

#: 1σ uncertainty of the seat/differential gain ratio of two uncalibrated MPU-6050s: each
#: sensor's sensitivity is within ±3 % (datasheet, "initial calibration tolerance"), taken as
#: uniform (σ = 3 %/√3) and independent, so the ratio's σ is √2 times that.
MPU6050_GAIN_RATIO_STD = math.sqrt(2.0) * 0.03 / math.sqrt(3.0)


@dataclass(frozen=True)
class IdentifiedSuspension:
    """Suspension parameters fitted to field data, with one-sigma standard errors.

    Attributes
    ----------
    k_s, C_s : float
        Spring stiffness N/m and damping N·s/m (for the assumed ``m_s``).
    k_s_std, C_s_std : float
        Standard uncertainty, same units: the fit's statistical error combined with the
        change of the estimate when the spectral resolution is halved (Welch leakage bias) and
        with the change when T is scaled by the sensors' gain-ratio uncertainty.
    k_t, k_t_std : float or None
        Tyre stiffness N/m and its standard error, or None when the data do not allow it.
    m_s, m_u : float
        The masses assumed, kg.
    xi_s : float
        C_s / (2√(k_s m_s)).
    f_body_hz : float
        √(k_s/m_s)/2π, the sprung natural frequency on a rigid wheel.
    band_hz : tuple of float
        Frequencies used for the transmissibility fit.
    mean_coherence : float
        Mean seat/differential coherence in that band.
    f, t_measured, t_fitted : ndarray
        Frequency (Hz) and complex transmissibility measured and fitted (figure data).
    notes : tuple of str
        Assumptions and warnings, one line each.
    gain_ratio_std : float
        The 1σ seat/differential gain-ratio uncertainty included in ``k_s_std``, ``C_s_std``.
    """

    k_s: float
    C_s: float
    k_s_std: float
    C_s_std: float
    k_t: float | None
    k_t_std: float | None
    m_s: float
    m_u: float
    xi_s: float
    f_body_hz: float
    band_hz: tuple[float, float]
    mean_coherence: float
    f: np.ndarray = field(repr=False)
    t_measured: np.ndarray = field(repr=False)
    t_fitted: np.ndarray = field(repr=False)
    notes: tuple[str, ...] = ()
    gain_ratio_std: float = MPU6050_GAIN_RATIO_STD


def transmissibility_model(f: np.ndarray, m_s: float, k_s: float, C_s: float) -> np.ndarray:
    """(C_s s + k_s)/(m_s s² + C_s s + k_s) at ``f`` Hz: body over wheel motion."""
    s = 2j * np.pi * np.asarray(f, dtype=float)
    return (C_s * s + k_s) / (m_s * s * s + C_s * s + k_s)


def measured_transmissibility(seat: np.ndarray, diff: np.ndarray, fs: float,
                              resolution_hz: float | None = None, *, pieces=None):
    """H1 transmissibility seat/differential, its coherence and the number of averages.

    The estimator is :func:`analysis.spectra.transmissibility` (Welch, Hann, 50 % overlap),
    the differential being the input and the seat the output. With ``pieces`` (gap-free row
    ranges, :class:`analysis.stretches.Piece`) segments never cross from one piece to the
    next, and the spectra are averaged over all of them before dividing.

    Returns
    -------
    f : ndarray, Hz
    t : ndarray, complex
    coherence : ndarray
    n_averages : int
    """
    from analysis import spectra

    seat = np.asarray(seat, dtype=float)
    diff = np.asarray(diff, dtype=float)
    if seat.shape != diff.shape or seat.ndim != 1:
        raise AnalysisInputError("seat and differential series must be 1-D and the same length")
    n = seat.size if pieces is None else sum(p.n_samples for p in pieces)
    if resolution_hz is None:
        # 0.05 Hz resolves a body resonance at ~1 Hz with ξ ≥ 0.1; shorter records get coarser.
        resolution_hz = max(0.05, 16.0 / (n / fs))
    tr = spectra.transmissibility(diff, seat, fs, pieces=pieces, resolution_hz=resolution_hz,
                                  min_averages=8)
    return tr.frequency_hz, tr.h1, np.nan_to_num(tr.coherence), tr.n_averages


def fit_transmissibility(f: np.ndarray, t: np.ndarray, coherence: np.ndarray, m_s: float,
                         n_averages: int) -> tuple[float, float, np.ndarray]:
    """Fit k_s and C_s to a measured transmissibility.

    Returns
    -------
    k_s, C_s : float
    covariance : ndarray (2, 2)
        Of (k_s, C_s), scaled by the reduced chi-square when that exceeds 1.
    """
    f = np.asarray(f, dtype=float)
    t = np.asarray(t, dtype=complex)
    coh = np.clip(np.asarray(coherence, dtype=float), 1e-6, 1 - 1e-9)
    if f.size < 4:
        raise AnalysisInputError("too few frequencies for the transmissibility fit; record longer")
    s = 2j * np.pi * f
    # Linear start: (1 − T)(C s + k) = T m s²
    lin = np.column_stack([(1 - t) * s, (1 - t)])
    rhs = t * m_s * s * s
    a = np.vstack([lin.real, lin.imag])
    b = np.concatenate([rhs.real, rhs.imag])
    (c0, k0), *_ = np.linalg.lstsq(a, b, rcond=None)
    if not (k0 > 0):
        k0 = m_s * (2 * np.pi * f[np.argmax(np.abs(t))]) ** 2
    if not (c0 > 0):
        c0 = 0.3 * 2 * math.sqrt(k0 * m_s)
    sigma = np.abs(t) * np.sqrt((1 - coh) / (2 * max(n_averages, 1) * coh)) + 1e-3 * np.abs(t)

    def residual(x: np.ndarray) -> np.ndarray:
        k, c = np.exp(x)
        r = (transmissibility_model(f, m_s, k, c) - t) / sigma
        return np.concatenate([r.real, r.imag])

    sol = optimize.least_squares(residual, np.log([k0, c0]), method="lm")
    k, c = np.exp(sol.x)
    jac = sol.jac * np.array([k, c])[None, :] ** -1  # d r / d(k, c) from d r / d(log k, log c)
    dof = max(residual(sol.x).size - 2, 1)
    chi2 = float(np.sum(sol.fun ** 2) / dof)
    cov = np.linalg.pinv(jac.T @ jac) * max(chi2, 1.0)
    return float(k), float(c), cov


def _wheel_shape(f: np.ndarray, m_s: float, m_u: float, k_s: float, C_s: float,
                 k_t: float) -> np.ndarray:
    """|s² X_u/Z|² · f^-2: the wheel acceleration PSD shape on an ISO 8608 (w = 2) road."""
    s = 2j * np.pi * f
    body = m_s * s * s + C_s * s + k_s
    couple = C_s * s + k_s
    delta = body * (m_u * s * s + couple + k_t) - couple * couple
    return np.abs(s * s * k_t * body / delta) ** 2 / f ** 2


def fit_tyre_stiffness(f: np.ndarray, wheel_psd: np.ndarray, m_s: float, m_u: float,
                       k_s: float, C_s: float, k_t_guess: float | None = None,
                       n_averages: int = 1) -> tuple[float, float]:
    """k_t (and its standard error) from the shape of the wheel acceleration PSD.

    Fits log PSD = log A + log shape(f; k_t), A = road level, over the given bins.
    """
    f = np.asarray(f, dtype=float)
    psd = np.asarray(wheel_psd, dtype=float)
    good = (psd > 0) & (f > 0)
    f, psd = f[good], psd[good]
    if f.size < 6:
        raise AnalysisInputError("too few wheel-spectrum bins to fit the tyre stiffness")
    y = np.log(psd)
    guess = k_t_guess or m_u * (2 * np.pi * f[np.argmax(psd * f ** 2)]) ** 2

    def residual(x: np.ndarray) -> np.ndarray:
        return x[0] + np.log(_wheel_shape(f, m_s, m_u, k_s, C_s, math.exp(x[1]))) - y

    x0 = np.array([float(np.mean(y - np.log(_wheel_shape(f, m_s, m_u, k_s, C_s, guess)))),
                   math.log(guess)])
    sol = optimize.least_squares(residual, x0, method="lm")
    k_t = math.exp(sol.x[1])
    dof = max(f.size - 2, 1)
    s2 = float(np.sum(sol.fun ** 2) / dof)
    cov = np.linalg.pinv(sol.jac.T @ sol.jac) * s2
    return k_t, k_t * math.sqrt(max(cov[1, 1], 0.0))


def _in_band(f, t, coh, band_hz, fs, min_coherence) -> np.ndarray:
    return ((f >= band_hz[0]) & (f <= min(band_hz[1], fs / 2)) & (coh >= min_coherence)
            & np.isfinite(t))


def _fit_k_c(seat, diff, fs, m_s, band_hz, min_coherence, resolution_hz, pieces,
             gain_ratio_std, notes):
    """k_s, C_s and their uncertainty: statistical ⊕ resolution change ⊕ gain-ratio change."""
    f, t, coh, n_avg = measured_transmissibility(seat, diff, fs, resolution_hz, pieces=pieces)
    use = _in_band(f, t, coh, band_hz, fs, min_coherence)
    if use.sum() < 4:
        raise AnalysisInputError(
            "seat/differential coherence too low for a fit; check that both sensors move and "
            "the record is from a drive")
    if pieces is not None:
        notes.append(f"H1 and coherence averaged over {n_avg} Welch segments inside the "
                     f"{len(pieces)} gap-free stretches given (none crosses a lap junction or a "
                     "gap; stretches shorter than a segment add nothing)")
    k_s, c_s, cov = fit_transmissibility(f[use], t[use], coh[use], m_s, n_avg)
    k_std, c_std = (math.sqrt(max(cov[0, 0], 0.0)), math.sqrt(max(cov[1, 1], 0.0)))
    # The Welch estimate of a resonance is biased by its resolution (leakage, ∝ Δf²); the
    # statistical error alone understates that. Refit at half the resolution and add the
    # change as a systematic term, so the stated uncertainty covers it.
    res_used = float(f[1] - f[0])
    f2, t2, coh2, n2 = measured_transmissibility(seat, diff, fs, 2.0 * res_used, pieces=pieces)
    use2 = _in_band(f2, t2, coh2, band_hz, fs, min_coherence)
    if use2.sum() >= 4:
        k2, c2, _ = fit_transmissibility(f2[use2], t2[use2], coh2[use2], m_s, n2)
        k_std, c_std = math.hypot(k_std, k2 - k_s), math.hypot(c_std, c2 - c_s)
        notes.append(f"uncertainty = statistical ⊕ change when the resolution doubles "
                     f"({res_used:.3g} → {2 * res_used:.3g} Hz) ⊕ sensor gain ratio")
    # T is seat over differential: a gain-ratio error g scales it. Refit T·(1 ± σ_g) and add
    # half the spread (the first-order change per σ_g) as a systematic term.
    if gain_ratio_std > 0:
        shifted = [fit_transmissibility(f[use], t[use] * g, coh[use], m_s, n_avg)[:2]
                   for g in (1.0 + gain_ratio_std, 1.0 - gain_ratio_std)]
        k_std = math.hypot(k_std, (shifted[0][0] - shifted[1][0]) / 2)
        c_std = math.hypot(c_std, (shifted[0][1] - shifted[1][1]) / 2)
    notes.append(f"the uncertainty includes a seat/differential gain-ratio uncertainty of "
                 f"{100 * gain_ratio_std:.2g} % (1σ"
                 + ("; two uncalibrated MPU-6050s, ±3 % each)" if
                    gain_ratio_std == MPU6050_GAIN_RATIO_STD else ")"))
    return k_s, c_s, k_std, c_std, f[use], t[use], float(np.mean(coh[use]))


def _fit_k_t(diff, fs, m_s, m_u, k_s, c_s, band_hz, speed_kmh, pieces, notes):
    """k_t and its uncertainty from the wheel spectrum's shape (ISO 8608 slope assumed), or
    (None, None) with a note saying why not."""
    from analysis import spectra

    wheel_psd = spectra.welch_psd(diff, fs, pieces=pieces, resolution_hz=0.25)
    f_w, p_dd = wheel_psd.frequency_hz, wheel_psd.psd
    lo, hi = band_hz
    hi_w = min(hi if hi > 15 else 25.0, 0.45 * fs)
    if speed_kmh is not None:
        hi_w = min(hi_w, 0.9 * N_MAX * speed_kmh / 3.6)
    lo_w = max(2.0, lo)
    use_w = (f_w >= lo_w) & (f_w <= hi_w)
    try:
        k_t, k_t_std = fit_tyre_stiffness(f_w[use_w], p_dd[use_w], m_s, m_u, k_s, c_s)
    except AnalysisInputError as exc:
        notes.append(f"k_t not identified: {exc}")
        return None, None
    # The road-slope assumption is the weak point: refit on the band's lower three quarters
    # and add the change, so a road (or sensor filter) that bends the spectrum shows up in the
    # uncertainty instead of hiding in the estimate.
    narrow = use_w & (f_w <= lo_w + 0.75 * (hi_w - lo_w))
    if narrow.sum() >= 6:
        try:
            k_t2, _ = fit_tyre_stiffness(f_w[narrow], p_dd[narrow], m_s, m_u, k_s, c_s, k_t)
            k_t_std = math.hypot(k_t_std, k_t2 - k_t)
        except AnalysisInputError as exc:
            notes.append(f"k_t not identified: {exc}")
            return None, None
    notes.append("k_t from the wheel spectrum's shape assumes an ISO 8608 road (slope w = 2); "
                 "its uncertainty includes the change on a narrower band")
    if speed_kmh is None:
        notes.append("speed not given: the k_t fit may reach beyond the road's band")
    return k_t, k_t_std


def identify(seat_acc: np.ndarray, diff_acc: np.ndarray, fs: float, m_s: float = 350.0,
             m_u: float = 35.0, band_hz: tuple[float, float] = (0.3, 20.0),
             speed_kmh: float | None = None, min_coherence: float = 0.5,
             resolution_hz: float | None = None, *, pieces=None,
             gain_ratio_std: float = MPU6050_GAIN_RATIO_STD) -> IdentifiedSuspension:
    """Fit k_s, C_s (and k_t where possible) to seat and differential vertical acceleration.

    Parameters
    ----------
    seat_acc, diff_acc : array_like
        Vertical acceleration of the seat (sprung) and differential (unsprung), m/s², same
        length and clock (gravity may be included: the mean is removed).
    fs : float
        Sample rate, Hz.
    m_s, m_u : float
        Assumed sprung and unsprung mass, kg (T only fixes k_s/m_s and C_s/m_s).
    band_hz : (float, float)
        Frequencies used.
    speed_kmh : float, optional
        The speed: the k_t fit stops below the ISO 8608 band end 2.83 cycle/m × v.
    min_coherence : float
        Bins below this seat/differential coherence are left out of the fit.
    resolution_hz : float, optional
        Welch resolution of the transmissibility (default 0.05 Hz for long records).
    pieces : sequence of analysis.stretches.Piece, optional
        Gap-free row ranges of the series (laps, split at gaps). Every spectrum (H1, coherence,
        the wheel PSD) is then averaged over Welch segments inside the pieces, never across a
        junction; the 60 s minimum counts the pieces' rows. Default: one continuous record.
    gain_ratio_std : float
        1σ relative uncertainty of the seat/differential sensitivity ratio, included in the
        uncertainty of k_s and C_s. Default :data:`MPU6050_GAIN_RATIO_STD` (2.45 %, two
        uncalibrated MPU-6050s); give the value a calibration of both sensors supports.

    Returns
    -------
    IdentifiedSuspension
    """
    if not (np.isfinite(fs) and fs > 0):
        raise AnalysisInputError(f"sample rate {fs!r} must be positive")
    if not (np.isfinite(gain_ratio_std) and 0 <= gain_ratio_std < 0.5):
        raise AnalysisInputError(
            f"gain ratio uncertainty {gain_ratio_std!r} must be a fraction from 0 to 0.5")
    seat = np.asarray(seat_acc, dtype=float)
    diff = np.asarray(diff_acc, dtype=float)
    if pieces is not None:
        pieces = tuple(pieces)
    n_rows = seat.size if pieces is None else sum(p.n_samples for p in pieces)
    if n_rows < 60 * fs:
        raise AnalysisInputError(
            f"{n_rows / fs:.0f} s of data: identification needs at least 60 s (ideally the "
            "1,200 s straight run)")
    notes = [f"k_s and C_s assume m_s = {m_s:g} kg (the transmissibility fixes k_s/m_s, C_s/m_s)",
             "the seat is taken as the sprung mass (seat cushion dynamics not modelled)"]
    k_s, c_s, k_std, c_std, f, t, coherence = _fit_k_c(
        seat, diff, fs, m_s, band_hz, min_coherence, resolution_hz, pieces, gain_ratio_std, notes)
    k_t, k_t_std = _fit_k_t(diff, fs, m_s, m_u, k_s, c_s, band_hz, speed_kmh, pieces, notes)
    return IdentifiedSuspension(
        k_s=k_s, C_s=c_s, k_s_std=k_std, C_s_std=c_std, k_t=k_t, k_t_std=k_t_std,
        m_s=float(m_s), m_u=float(m_u), xi_s=c_s / (2 * math.sqrt(k_s * m_s)),
        f_body_hz=math.sqrt(k_s / m_s) / (2 * math.pi),
        band_hz=(float(band_hz[0]), float(band_hz[1])), mean_coherence=coherence, f=f,
        t_measured=t, t_fitted=transmissibility_model(f, m_s, k_s, c_s), notes=tuple(notes),
        gain_ratio_std=float(gain_ratio_std))
