"""Digital IIR realisations of the weightings at one sample rate, with their measured accuracy,
and the streaming filter the live view uses.

:func:`design_digital` designs second-order sections for any fs >= 50 Hz and states the band
in which they are within tolerance of the analog H, in magnitude and in phase (a phase error
moves the weighted signal's peaks, so crest factor, MTVV and peak change with it).

Examples
--------
>>> d = design_digital("Wk", 250.0)
>>> d.valid_band_hz[1] > 80.0 and d.covers_nominal_band
True
>>> design_digital("Wk", 100.0).covers_nominal_band   # 100 Hz band limit above Nyquist
False
"""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass, field

import numpy as np
from scipy import signal

from analysis.errors import AnalysisInputError
from analysis.weighting.analog import (MIN_FS_HZ, _definition, analog_magnitude, analog_response,
                                       analog_sections)

__all__ = ["PHASE_TOLERANCE_DEG", "DigitalWeighting", "design_digital", "WeightingFilter",
           "digital_error_table"]

#: Largest phase error against the analog H (over the nominal band below 0.45·fs) for which a
#: digital weighting counts as within tolerance. A phase error θ moves each weighted component by
#: up to 2·sin(θ/2) of its amplitude: 2° keeps that under 3.5 %, so peaks, crest factor and MTVV
#: stay those of the analog weighting to a few per cent (ISO 8041-1 states magnitude tolerances
#: only; the time-domain values of ISO 2631-1 6.3 need the phase as well).
PHASE_TOLERANCE_DEG = 2.0


@dataclass(frozen=True)
class DigitalWeighting:
    """A digital realisation of a weighting at one sample rate, with its measured accuracy.

    Attributes
    ----------
    name, fs, method : the weighting, the sample rate (Hz) and the realisation.
    sos : (n, 6) second-order sections for :func:`scipy.signal.sosfilt`.
    tolerance_db : the magnitude tolerance the valid band is measured against.
    valid_band_hz : the contiguous band around the weighting's centre where
        |20 log10 |H_d| - 20 log10 |H_a|| <= tolerance_db (upper edge at most Nyquist).
    nominal_band_hz : the weighting's frequency range (ISO 2631-1 clause 1).
    max_error_db : the largest |error| over the nominal band below Nyquist.
    max_phase_error_deg : the largest |arg(H_d/H_a)| over the nominal band below 0.45·fs.
    covers_nominal_band : whether the valid band contains the nominal band and the phase is
        within :data:`PHASE_TOLERANCE_DEG` there: only then is the realisation within tolerance.
    warning : ``None`` or one sentence a user should read (the rate cannot represent the band,
        or the phase is off so that peaks, crest factor and MTVV are not the standard's).
    """

    name: str
    fs: float
    method: str
    sos: np.ndarray = field(repr=False)
    tolerance_db: float
    valid_band_hz: tuple[float, float]
    nominal_band_hz: tuple[float, float]
    max_error_db: float
    covers_nominal_band: bool
    warning: str | None
    max_phase_error_deg: float = float("nan")

    def response(self, f_hz) -> np.ndarray:
        """Complex digital response at frequencies ``f_hz`` (Hz)."""
        w = 2 * math.pi * np.asarray(f_hz, dtype=float) / self.fs
        _, h = signal.sosfreqz(self.sos, worN=np.atleast_1d(w))
        return h.reshape(np.shape(f_hz))

    def error_db(self, f_hz) -> np.ndarray:
        """Magnitude error of the digital filter against the analog H, in dB."""
        return 20 * np.log10(np.abs(self.response(f_hz))) - 20 * np.log10(
            analog_magnitude(self.name, f_hz)
        )


def _min_phase(b: np.ndarray) -> np.ndarray:
    """Reflect zeros outside the unit circle inside (z → 1/z*), keeping |B(e^jw)| unchanged.

    A magnitude fit fixes |B| only; the analog stages are minimum phase, so the minimum-phase
    numerator is the one whose phase follows the analog phase.
    """
    b = np.asarray(b, dtype=float)
    if b[0] == 0 or np.all(b[1:] == 0):
        return b
    zeros = np.roots(b)
    gain = b[0]
    out = []
    for z in zeros:
        if abs(z) > 1.0:
            gain *= abs(z)
            z = 1.0 / np.conj(z)
        out.append(z)
    nb = np.real(np.poly(out)) * gain
    return np.pad(nb, (0, 3 - len(nb)))


def _fit_numerator(target_mag: np.ndarray, w: np.ndarray, a: np.ndarray) -> np.ndarray | None:
    """Least-squares numerator b (3 taps) so that |B/A| ≈ target on the grid ``w`` (rad/sample).

    |B(e^jw)|² = B0·cos²(w/2) + B1·sin²(w/2) + B2·sin²(w) (Vicanek 2016, "Matched second order
    digital filters") is linear in (B0, B1, B2), so the fit of the squared magnitude, weighted to
    relative error, is a linear least-squares problem. Returns None when the fitted |B|² has no
    real 3-tap factor.
    """
    _, ha = signal.freqz([1.0], a, worN=w)
    power = (target_mag / np.abs(ha)) ** 2  # |B|² wanted
    phi = np.column_stack([np.cos(w / 2) ** 2, np.sin(w / 2) ** 2, np.sin(w) ** 2])
    coef, *_ = np.linalg.lstsq(phi / power[:, None], np.ones_like(power), rcond=None)
    b0s, b1s, b2s = coef
    if b0s < 0 or b1s < 0:
        return None
    sum_all, sum_alt = math.sqrt(b0s), math.sqrt(b1s)  # b0+b1+b2 and b0-b1+b2
    best = None
    for sign in (1.0, -1.0):
        s = (sum_all + sign * sum_alt) / 2.0  # b0 + b2
        b1 = (sum_all - sign * sum_alt) / 2.0
        prod = -b2s / 4.0  # b0·b2
        disc = s * s - 4 * prod
        if disc < 0:
            continue
        r1, r2 = (s + math.sqrt(disc)) / 2, (s - math.sqrt(disc)) / 2
        b0, b2 = (r1, r2) if abs(r1) >= abs(r2) else (r2, r1)  # minimum phase: |b2| <= |b0|
        cand = _min_phase(np.array([b0, b1, b2]))
        _, hb = signal.freqz(cand, a, worN=w)
        err = float(np.max(np.abs(np.log(np.abs(hb) / target_mag))))
        if best is None or err < best[0]:
            best = (err, cand)
    return None if best is None else best[1]


def _matched_section(b: np.ndarray, a: np.ndarray, fs: float, fit_hi: float) -> np.ndarray:
    """One analog stage → one digital biquad: exact pole mapping, least-squares numerator.

    The numerator is fitted up to ``fit_hi`` (a little above the weighting's band) so that its
    three coefficients are not spent on frequencies nobody evaluates.
    """
    nyq = fs / 2
    poles = np.roots(a)
    crit = max([abs(p) for p in poles] + [abs(z) for z in np.roots(b)] + [0.0]) / (2 * math.pi)
    if len(b) == len(a) and crit < fs / 40:
        # A stage with as many zeros as poles (Hh, Hs) far below Nyquist: the bilinear transform
        # is exact to < 0.001 dB there. Stages with excess poles (Hl, Ht) roll off to infinity and
        # the bilinear transform puts a zero at Nyquist instead, so they are fitted.
        bz, az = signal.bilinear(b, a, fs)
        return np.concatenate([np.pad(bz, (0, 3 - len(bz))), np.pad(az, (0, 3 - len(az)))])
    if all(abs(p) / (2 * math.pi) < 0.95 * nyq for p in poles):
        zp = np.exp(poles / fs)  # matched z: z = e^(pT), keeps the resonance where it belongs
        az = np.real(np.poly(zp))
    else:
        # The stage's poles lie above Nyquist (e.g. the 100 Hz band limit at fs = 100 Hz): what is
        # left of it below Nyquist is a gentle roll-off that a 3-tap FIR reproduces.
        az = np.array([1.0])
    az = np.pad(az, (0, 3 - len(az)))
    f_grid = np.geomspace(max(crit / 50, 1e-3), min(0.97 * nyq, fit_hi), 400)
    w = 2 * math.pi * f_grid / fs
    target = np.abs(np.polyval(b, 2j * math.pi * f_grid) / np.polyval(a, 2j * math.pi * f_grid))
    bz = _fit_numerator(target, w, az)
    if bz is None:
        bz_, az_ = signal.bilinear(b, a, fs)
        return np.concatenate([np.pad(bz_, (0, 3 - len(bz_))), np.pad(az_, (0, 3 - len(az_)))])
    return np.concatenate([bz, az])


def _refine_cascade(name: str, sos: np.ndarray, fs: float, phase_weight: float) -> np.ndarray | None:
    """Jointly fit all stages but the 0.4 Hz high-pass to the analog response (least squares).

    Unknowns: b0, b1, b2, a1, a2 of every stage after the first. Residual: the complex log error
    ln(H_d/H_a) on a log grid over the weighting's band up to min(0.98 Nyquist, 1.25·f_high); its
    real part is the magnitude error (Np), its imaginary part the phase error (rad), weighted by
    ``phase_weight`` (0: magnitude only). The Jacobian is analytic (∂ln B/∂b_k = z^-k/B,
    ∂ln A/∂a_k = z^-k/A). Starting from the matched design it converges in tens of iterations.
    Returns None if the fit diverges or is not stable.
    """
    from scipy import optimize

    d = _definition(name)
    hi = min(0.98 * fs / 2, 1.25 * d.band_hz[1])
    f = np.geomspace(d.band_hz[0] / 2, hi, 250)
    zinv = np.exp(-2j * math.pi * f / fs)
    powers = np.stack([np.ones_like(zinv), zinv, zinv * zinv])  # z^0, z^-1, z^-2
    target = np.log(analog_response(name, f))
    free = np.arange(1, sos.shape[0])
    fixed = np.sum(np.log(sos[:1, 0:3] @ powers) - np.log(sos[:1, 3:6] @ powers), axis=0)

    def unpack(p):
        out = sos.copy()
        q = p.reshape(-1, 5)
        out[free, 0:3] = q[:, 0:3]
        out[free, 4:6] = q[:, 3:5]
        return out

    def residual(p):
        s_ = unpack(p)[free]
        r = fixed + np.sum(np.log(s_[:, 0:3] @ powers) - np.log(s_[:, 3:6] @ powers), axis=0)
        r = r - target
        im = np.angle(np.exp(1j * r.imag))  # wrap the phase error to (-π, π]
        return np.concatenate([r.real, phase_weight * im]) if phase_weight else r.real

    def jacobian(p):
        s_ = unpack(p)[free]
        b = s_[:, 0:3] @ powers
        a = s_[:, 3:6] @ powers
        jb = powers[None, :, :] / b[:, None, :]
        ja = -powers[None, 1:, :] / a[:, None, :]
        jac = np.concatenate([jb, ja], axis=1).reshape(-1, len(zinv)).T
        return np.concatenate([jac.real, phase_weight * jac.imag]) if phase_weight else jac.real

    p0 = np.concatenate([np.r_[sos[i, 0:3], sos[i, 4:6]] for i in free])
    try:
        with np.errstate(all="ignore"):
            out = optimize.least_squares(residual, p0, jac=jacobian, method="lm", max_nfev=300,
                                         xtol=1e-12, ftol=1e-12)
    except (ValueError, np.linalg.LinAlgError):
        return None
    refined = unpack(out.x)
    if not np.all(np.isfinite(refined)):
        return None
    for row in refined:
        if np.max(np.abs(np.roots(np.r_[1.0, row[4:6]]))) >= 0.9995:
            return None  # a pole on or outside the unit circle: keep the matched design
    if not phase_weight:
        for row in refined[1:]:
            row[0:3] = _min_phase(row[0:3])
    return refined


def _phase_error_deg(name: str, sos: np.ndarray, fs: float) -> float:
    """Largest |arg(H_d/H_a)| in degrees over the nominal band below 0.45·fs."""
    lo, hi = _definition(name).band_hz
    f = np.geomspace(lo, min(hi, 0.45 * fs), 200)
    _, hd = signal.sosfreqz(sos, worN=2 * math.pi * f / fs)
    return float(np.degrees(np.max(np.abs(np.angle(hd / analog_response(name, f))))))


def _match_sign(name: str, sos: np.ndarray, fs: float) -> np.ndarray:
    """A magnitude fit cannot see the sign: make the digital phase agree with the analog one at
    the weighting's band centre (otherwise the weighted signal would come out inverted)."""
    d = _definition(name)
    fc = math.sqrt(d.band_hz[0] * d.band_hz[1])
    _, hd = signal.sosfreqz(sos, worN=[2 * math.pi * fc / fs])
    if np.real(hd[0] * np.conj(analog_response(name, fc))) < 0:
        sos = sos.copy()
        sos[-1, 0:3] *= -1.0
    return sos


def _valid_band(name: str, sos: np.ndarray, fs: float, tol_db: float):
    d = _definition(name)
    lo_n, hi_n = d.band_hz
    centre = math.sqrt(lo_n * hi_n)
    f = np.geomspace(lo_n / 20, 0.999 * fs / 2, 3000)
    _, hd = signal.sosfreqz(sos, worN=2 * math.pi * f / fs)
    err = 20 * np.log10(np.abs(hd)) - 20 * np.log10(analog_magnitude(name, f))
    ok = np.abs(err) <= tol_db
    ic = int(np.searchsorted(f, centre))
    ic = min(ic, len(f) - 1)
    if not ok[ic]:
        valid = (float("nan"), float("nan"))
    else:
        lo_i = ic
        while lo_i > 0 and ok[lo_i - 1]:
            lo_i -= 1
        hi_i = ic
        while hi_i < len(f) - 1 and ok[hi_i + 1]:
            hi_i += 1
        valid = (float(f[lo_i]), float(f[hi_i]))  # the grid ends at 0.999·Nyquist
    in_band = (f >= lo_n) & (f <= hi_n)
    max_err = float(np.max(np.abs(err[in_band]))) if in_band.any() else float("nan")
    return valid, max_err


def design_digital(name: str, fs: float, *, method: str = "fitted",
                   tolerance_db: float = 0.1) -> DigitalWeighting:
    """Design the digital weighting filter for sample rate ``fs`` and measure its accuracy.

    Parameters
    ----------
    name : str
        Weighting name (see :data:`WEIGHTINGS`).
    fs : float
        Sample rate in Hz, at least :data:`MIN_FS_HZ`.
    method : {"fitted", "matched", "bilinear"}
        ``"fitted"`` (default): the matched design, then all stages but the high-pass fitted
        jointly to the analog response (magnitude and phase) by least squares; magnitude only
        where the joint fit cannot stay within ``tolerance_db``. ``"matched"``: poles by
        z = e^(pT), each stage's numerator fitted to its analog magnitude. ``"bilinear"``:
        bilinear transform of each stage, no pre-warping.
    tolerance_db : float
        Magnitude tolerance for :attr:`DigitalWeighting.valid_band_hz`.

    Returns
    -------
    DigitalWeighting
        Deterministic for its arguments; designs are memoised (the fit takes 0.05-0.5 s) and their
        ``sos`` arrays are read-only.
    """
    if not np.isfinite(fs) or fs < MIN_FS_HZ:
        raise AnalysisInputError(
            f"sample rate {fs:g} Hz is below {MIN_FS_HZ:g} Hz; the ISO 2631-1 weightings need "
            f"fs >= {MIN_FS_HZ:g} Hz (resample or record faster)"
        )
    _definition(name)
    return _design_memo(name, float(fs), method, float(tolerance_db))


@functools.lru_cache(maxsize=128)
def _design_memo(name: str, fs: float, method: str, tolerance_db: float) -> DigitalWeighting:
    d = _design(name, fs, method=method, tolerance_db=tolerance_db)
    d.sos.flags.writeable = False
    return d


def _design(name: str, fs: float, *, method: str = "fitted",
            tolerance_db: float = 0.1) -> DigitalWeighting:
    """The design behind :func:`design_digital` (not memoised)."""
    if method not in ("fitted", "matched", "bilinear"):
        raise AnalysisInputError(
            f"unknown filter method {method!r}; use 'fitted', 'matched' or 'bilinear'")
    rows = []
    # A weighting whose whole band lies far below Nyquist (Wf: 0.1-0.5 Hz) is exact under the
    # bilinear transform in its band, phase included; only the high band edges need more care.
    low_band = _definition(name).band_hz[1] < fs / 50
    for b, a, _stage in analog_sections(name):
        if method == "bilinear" or low_band:
            bz, az = signal.bilinear(b, a, fs)
            rows.append(np.concatenate([np.pad(bz, (0, 3 - len(bz))), np.pad(az, (0, 3 - len(az)))]))
        else:
            rows.append(_matched_section(b, a, fs, 1.25 * _definition(name).band_hz[1]))
    sos = np.array(rows, dtype=float)
    sos[:, :3] /= sos[:, 3:4]
    sos[:, 3:] /= sos[:, 3:4]
    sos = _match_sign(name, sos, fs)
    valid, max_err = _valid_band(name, sos, fs, tolerance_db)
    if method == "fitted" and (max_err > 0.001 or _phase_error_deg(name, sos, fs) > 0.1):
        # Fit the cascade as a whole, magnitude and phase (phase weighted 0.1: 1° costs as much
        # as 0.015 dB); where that cannot stay within the tolerance (fs = 100 Hz: the 100 Hz band
        # limit has no room below Nyquist), fit the magnitude alone, which ISO 8041 specifies.
        for phase_weight in (0.1, 0.0):
            refined = _refine_cascade(name, sos, fs, phase_weight)
            if refined is None:
                continue
            refined = _match_sign(name, refined, fs)
            v2, e2 = _valid_band(name, refined, fs, tolerance_db)
            if e2 <= max(tolerance_db, 0.0) or (phase_weight == 0.0 and e2 < max_err):
                sos, valid, max_err = refined, v2, e2
                break
    nominal = _definition(name).band_hz
    phase_err = _phase_error_deg(name, sos, fs)
    magnitude_ok = bool(np.isfinite(valid[0]) and valid[0] <= nominal[0] * 1.0001
                        and valid[1] >= nominal[1] * 0.9999)
    phase_ok = phase_err <= PHASE_TOLERANCE_DEG
    covers = magnitude_ok and phase_ok
    problems = []
    if not magnitude_ok:
        hi = min(valid[1], fs / 2) if np.isfinite(valid[1]) else float("nan")
        problems.append(
            f"is within {tolerance_db:g} dB of ISO 2631-1 only over {valid[0]:.2f}-{hi:.1f} Hz, "
            f"not the whole {nominal[0]:g}-{nominal[1]:g} Hz band"
            + (f" (Nyquist is {fs / 2:g} Hz: content above it is not in the data)"
               if fs / 2 < nominal[1] else ""))
    if not phase_ok:
        problems.append(
            f"has a phase up to {phase_err:.1f}° off the analog weighting (tolerance "
            f"{PHASE_TOLERANCE_DEG:g}°), which moves peaks: crest factor, MTVV and peak values are "
            f"not those of ISO 2631-1 (the FFT weighting is exact in phase)")
    warning = (f"at fs = {fs:g} Hz the {method} {name} filter " + "; and ".join(problems)
               if problems else None)
    return DigitalWeighting(name, float(fs), method, sos, tolerance_db, valid, nominal,
                            max_err, covers, warning, phase_err)


class WeightingFilter:
    """Streaming weighting filter: feed chunks, get the weighted chunks; state kept in between.

    The output of any chunking equals the one-shot :func:`weight` with the same IIR ``method``
    (default ``"fitted"``) on the concatenated input. The state is initialised from the
    first sample as if the signal had been constant before it (``scipy.signal.sosfilt_zi``), so
    a gravity offset does not ring through the 0.4 Hz high-pass.

    Parameters
    ----------
    name : str
        Weighting name.
    fs : float
        Sample rate in Hz.
    channels : int
        Number of columns of each chunk (1 for a 1-D stream).
    method : {"fitted", "matched", "bilinear"}
        IIR realisation (see :func:`design_digital`).

    Examples
    --------
    >>> import numpy as np
    >>> f = WeightingFilter("Wk", 250.0)
    >>> y = np.concatenate([f.process(np.ones(100)), f.process(np.ones(100))])
    >>> float(abs(y).max()) < 1e-9  # a constant (gravity) passes as nothing
    True
    """

    def __init__(self, name: str, fs: float, *, channels: int = 1, method: str = "fitted"):
        self.design = design_digital(name, fs, method=method)
        self._sos = np.array(self.design.sos)  # scipy's sosfilt wants a writable buffer
        self.channels = int(channels)
        self._zi: np.ndarray | None = None

    def reset(self) -> None:
        """Forget the state: the next chunk starts a new stream."""
        self._zi = None

    def process(self, chunk) -> np.ndarray:
        """Filter one chunk, shape (n,) or (n, channels); returns the same shape."""
        x = np.asarray(chunk, dtype=float)
        if x.shape[0] == 0:
            return x.copy()
        x2 = x.reshape(len(x), -1)
        if self._zi is None:
            # sosfilt(axis=0) keeps zi as (sections, 2, channels); steady state for x[0].
            zi0 = signal.sosfilt_zi(self._sos)
            self._zi = zi0[:, :, None] * x2[0][None, None, :]
        y, self._zi = signal.sosfilt(self._sos, x2, axis=0, zi=self._zi)
        return y.reshape(x.shape)




def digital_error_table(names=("Wk", "Wd", "Wf", "Wc", "We", "Wj", "Wb"),
                        rates=(100.0, 250.0, 500.0, 1000.0),
                        methods=("fitted", "matched", "bilinear"), tolerance_db: float = 0.1):
    """Measured accuracy of the digital filters: a list of :class:`DigitalWeighting` rows.

    One row per (weighting, rate, method); each row holds ``max_error_db`` over the nominal band
    (below Nyquist) and ``valid_band_hz`` at ``tolerance_db``.
    """
    return [design_digital(n, fs, method=m, tolerance_db=tolerance_db)
            for n in names for fs in rates for m in methods]
