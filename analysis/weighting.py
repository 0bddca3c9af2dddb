"""Frequency weightings of ISO 2631-1 Annex A (identical in ISO 8041-1): Wk, Wd, Wf, Wc, We, Wj, Wb.

Three realisations of the same definition:

* :func:`analog_response` - the Annex A transfer function H(p) = K·Hh·Hl·Ht·Hs at any frequency
  (the reference; within 0.01 dB of ISO 8041-1 Annex B by construction).
* :func:`design_digital` - a digital IIR filter (second-order sections) for any fs >= 50 Hz, with the
  band it is valid in at that rate (magnitude within ``tolerance_db`` of the analog H) measured on a
  dense grid and stored in the result. ``method="matched"`` maps the analog poles exactly
  (z = e^(pT)) and fits each section's numerator to the analog magnitude by linear least squares;
  ``method="fitted"`` (default) then fits the cascade jointly (nonlinear least squares on the
  complex log response, magnitude and phase), which at 250 Hz brings Wk within 0.003 dB and
  1.2° of the analog H over 0.5-80 Hz;
  ``method="bilinear"`` is the textbook bilinear transform, kept for comparison (it warps the
  100 Hz band limit and the 12.5 Hz transition: 7.8 dB off at 80 Hz when fs = 250 Hz).
* :func:`weight` with ``method="fft"`` - offline frequency-domain weighting: the analog H applied
  exactly at every FFT bin (the record extended by odd reflection and padded, so the circular
  convolution is linear and the edges do not ring). Exact magnitude and phase
  up to Nyquist; used for whole-record evaluation. Streaming uses :class:`WeightingFilter`.

A rate that cannot represent the weighting's frequency range (0.5-80 Hz for Wk/Wd/..., ISO 2631-1
clause 1) is not an error, but the result says so: :attr:`DigitalWeighting.warning`.

Examples
--------
>>> from analysis.weighting import analog_magnitude, design_digital
>>> round(float(analog_magnitude("Wk", 6.3)), 3)
1.054
>>> d = design_digital("Wk", 250.0)
>>> d.valid_band_hz[1] > 80.0
True
"""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass, field
from typing import Mapping

import numpy as np
from scipy import signal

from analysis.errors import AnalysisInputError

__all__ = [
    "WeightingDefinition",
    "WEIGHTINGS",
    "DigitalWeighting",
    "WeightingFilter",
    "analog_response",
    "analog_magnitude",
    "analog_sections",
    "design_digital",
    "weight",
    "digital_error_table",
    "band_coverage",
    "MIN_FS_HZ",
]

#: The lowest sample rate a digital weighting is designed for (lower rates are refused).
MIN_FS_HZ = 50.0
_SQRT2 = math.sqrt(2.0)


@dataclass(frozen=True)
class WeightingDefinition:
    """Parameters of one weighting (ISO 2631-1 Annex A Table A.1; ISO 8041-1 Table 3).

    ``None`` means an infinite corner frequency: that stage is omitted (unity).
    ``band_hz`` is the frequency range the weighting is used over (ISO 2631-1 clause 1:
    0.5-80 Hz health/comfort/perception, 0.1-0.5 Hz motion sickness).
    """

    name: str
    f1: float
    f2: float
    f3: float | None
    f4: float | None
    q4: float | None
    f5: float | None
    q5: float | None
    f6: float | None
    q6: float | None
    gain: float
    band_hz: tuple[float, float]
    use: str
    source: str = "ISO 2631-1:1997 Annex A; ISO 8041-1:2017 Table 3"


#: The seven weightings, keyed by name.
WEIGHTINGS: Mapping[str, WeightingDefinition] = {
    w.name: w
    for w in (
        WeightingDefinition("Wk", 0.4, 100.0, 12.5, 12.5, 0.63, 2.37, 0.91, 3.35, 0.91, 1.0,
                            (0.5, 80.0), "vertical (z) seat surface: health, comfort, perception"),
        WeightingDefinition("Wd", 0.4, 100.0, 2.0, 2.0, 0.63, None, None, None, None, 1.0,
                            (0.5, 80.0), "horizontal (x, y) seat surface: health, comfort"),
        WeightingDefinition("Wf", 0.08, 0.63, None, 0.25, 0.86, 0.0625, 0.80, 0.10, 0.80, 1.0,
                            (0.1, 0.5), "vertical (z) motion sickness"),
        WeightingDefinition("Wc", 0.4, 100.0, 8.0, 8.0, 0.63, None, None, None, None, 1.0,
                            (0.5, 80.0), "seat-back x"),
        WeightingDefinition("We", 0.4, 100.0, 1.0, 1.0, 0.63, None, None, None, None, 1.0,
                            (0.5, 80.0), "rotational (rx, ry, rz) seat surface"),
        WeightingDefinition("Wj", 0.4, 100.0, None, None, None, 3.75, 0.91, 5.32, 0.91, 1.0,
                            (0.5, 80.0), "recumbent, vertical under the head"),
        WeightingDefinition("Wb", 0.4, 100.0, 16.0, 16.0, 0.55, 2.5, 0.90, 4.0, 0.95, 1.024,
                            (0.5, 80.0), "BS 6841 / ISO 2631-4 vertical (not ISO 2631-1)",
                            "ISO 8041-1:2017 Table 3 (K = 1.024)"),
    )
}


def _definition(name: str) -> WeightingDefinition:
    try:
        return WEIGHTINGS[name]
    except KeyError:
        raise AnalysisInputError(
            f"unknown weighting {name!r}; use one of {', '.join(WEIGHTINGS)}"
        ) from None


def analog_sections(name: str) -> list[tuple[np.ndarray, np.ndarray, str]]:
    """The analog stages of a weighting as polynomials in s (highest power first).

    Returns a list of ``(b, a, stage)`` with ``stage`` one of ``"Hh"``, ``"Hl"``, ``"Ht"``,
    ``"Hs"``; the overall gain K is folded into the first stage. The product of the stages is
    H(s) of ISO 2631-1 Annex A (ISO 8041-1 Formula (5)).
    """
    d = _definition(name)
    w1, w2 = 2 * math.pi * d.f1, 2 * math.pi * d.f2
    stages: list[tuple[np.ndarray, np.ndarray, str]] = [
        # A.2 band limiting: 2nd-order Butterworth high-pass at f1 and low-pass at f2 (Q = 1/sqrt 2).
        (np.array([d.gain, 0.0, 0.0]), np.array([1.0, _SQRT2 * w1, w1 * w1]), "Hh"),
        (np.array([w2 * w2]), np.array([1.0, _SQRT2 * w2, w2 * w2]), "Hl"),
    ]
    if d.f4 is not None:
        # A.3 acceleration-velocity transition; numerator 1 when f3 is infinite (Wf).
        w4 = 2 * math.pi * d.f4
        num = np.array([1.0]) if d.f3 is None else np.array([1.0 / (2 * math.pi * d.f3), 1.0])
        stages.append((num, np.array([1.0 / w4**2, 1.0 / (d.q4 * w4), 1.0]), "Ht"))
    if d.f5 is not None:
        # A.4 upward step, with the (w5/w6)^2 factor of ISO 2631-1 (high-frequency gain 1).
        w5, w6 = 2 * math.pi * d.f5, 2 * math.pi * d.f6
        stages.append(
            (np.array([1.0, w5 / d.q5, w5 * w5]), np.array([1.0, w6 / d.q6, w6 * w6]), "Hs")
        )
    return stages


def analog_response(name: str, f_hz) -> np.ndarray:
    """Complex analog response H(j2πf) of weighting ``name`` (ISO 2631-1 Annex A).

    Parameters
    ----------
    name : str
        ``"Wk"``, ``"Wd"``, ``"Wf"``, ``"Wc"``, ``"We"``, ``"Wj"`` or ``"Wb"``.
    f_hz : array_like
        Frequencies in Hz.

    Returns
    -------
    numpy.ndarray of complex
    """
    w = 2 * math.pi * np.asarray(f_hz, dtype=float)
    w2 = w * w
    h = np.ones(w.shape, dtype=complex)
    for b, a, _ in analog_sections(name):
        # Polynomials of degree <= 2 at s = jw: c0·s² + c1·s + c2 = (c2 - c0·w²) + j·c1·w, in real
        # arithmetic (4x faster than polyval on complex arrays of a million FFT bins).
        h *= _poly_jw(b, w, w2) / _poly_jw(a, w, w2)
    return h


def _poly_jw(c: np.ndarray, w: np.ndarray, w2: np.ndarray) -> np.ndarray:
    c = np.pad(np.asarray(c, dtype=float), (3 - len(c), 0))
    out = np.empty(w.shape, dtype=complex)
    out.real = c[2] - c[0] * w2
    out.imag = c[1] * w
    return out


def analog_magnitude(name: str, f_hz) -> np.ndarray:
    """|H(j2πf)|, the weighting factor (ISO 2631-1 Tables 3/4 as a factor, not ×1000)."""
    return np.abs(analog_response(name, f_hz))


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
    covers_nominal_band : whether the valid band contains the nominal band.
    warning : ``None`` or one sentence a user should read (rate cannot represent the band).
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
    covers = bool(np.isfinite(valid[0]) and valid[0] <= nominal[0] * 1.0001
                  and valid[1] >= nominal[1] * 0.9999)
    warning = None
    if not covers:
        hi = min(valid[1], fs / 2) if np.isfinite(valid[1]) else float("nan")
        warning = (
            f"at fs = {fs:g} Hz the {method} {name} filter is within {tolerance_db:g} dB of "
            f"ISO 2631-1 only over {valid[0]:.2f}-{hi:.1f} Hz, not the whole "
            f"{nominal[0]:g}-{nominal[1]:g} Hz band"
            + (f" (Nyquist is {fs / 2:g} Hz: content above it is not in the data)"
               if fs / 2 < nominal[1] else "")
        )
    return DigitalWeighting(name, float(fs), method, sos, tolerance_db, valid, nominal,
                            max_err, covers, warning, _phase_error_deg(name, sos, fs))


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


def _odd_extension(x: np.ndarray, length: int) -> np.ndarray:
    """``length`` samples continuing ``x`` past its end by odd reflection, then held constant."""
    m = min(length, x.shape[0] - 1)
    refl = 2 * x[-1:] - x[-2:-2 - m:-1] if m > 0 else x[-1:][:0]
    last = refl[-1:] if m > 0 else x[-1:]
    return np.concatenate([refl, np.repeat(last, length - m, axis=0)])


@functools.lru_cache(maxsize=16)
def _fft_response(name: str, fs: float, nfft: int) -> np.ndarray:
    """H at the rfft bins of an nfft-point transform (memoised: every axis of a record shares it)."""
    h = analog_response(name, np.fft.rfftfreq(nfft, 1.0 / fs))
    if nfft % 2 == 0:
        h[-1] = abs(h[-1])  # the Nyquist bin of a real signal must stay real
    h.flags.writeable = False
    return h


def _fft_weight(x: np.ndarray, fs: float, name: str) -> np.ndarray:
    """Frequency-domain weighting along axis 0 with edge-value padding (linear, not circular)."""
    n = x.shape[0]
    d = _definition(name)
    # Pad long enough for the slowest stage's impulse response to decay (>= 40 time constants of
    # the f1 high-pass and at least 8 s), with edge values so that no step is made at the ends.
    pad = int(math.ceil(fs * max(8.0, 40.0 / (2 * math.pi * min(d.f1, d.f6 or d.f1) / _SQRT2))))
    nfft = 1 << int(math.ceil(math.log2(n + pad)))
    after = (nfft - n) // 2
    before = nfft - n - after
    # Odd reflection about the end points continues value and slope, so the record's edges do not
    # ring the filter (a plain cut would add a start transient to the peak and crest factor); the
    # circular wrap then falls in the middle of the padding, where it decays before reaching data.
    h = _fft_response(name, fs, nfft)
    shape = (-1,) + (1,) * (x.ndim - 1)

    def _filtered(ext: np.ndarray) -> np.ndarray:
        return np.fft.irfft(np.fft.rfft(ext, axis=0) * h.reshape(shape), n=nfft, axis=0)[:n]

    odd = _filtered(np.concatenate([x, _odd_extension(x, after),
                                    _odd_extension(x[::-1], before)[::-1]]))
    # Odd reflection suits smooth records (a sine continues exactly), but on broadband road
    # vibration it reflects about one noisy end sample: the padding then sits 2·(x_end − mean)
    # off the record's level and that step rings the 0.4 Hz high-pass into the first and last
    # second (measured on the demo laps: MTVV of x +29 %, peak +38 % against the same samples
    # weighted inside the whole recording). Padding with the edge's local mean has no such
    # offset. Each column blends the two by how much their first and last second differ from
    # the rest of the record (power ratio edge/interior, |log|): an edge artefact is what makes
    # the edges differ from the interior. The blend is continuous in the data (no switch that a
    # last-bit change could flip).
    e = max(1, int(round(fs)))
    if n < 4 * e:
        return odd
    mean = _filtered(np.concatenate([x, _mean_extension(x, after, fs),
                                     _mean_extension(x[::-1], before, fs)[::-1]]))
    m_odd, m_mean = _edge_mismatch(odd, e), _edge_mismatch(mean, e)
    w_mean = m_odd / np.maximum(m_odd + m_mean, np.finfo(float).tiny)
    return odd + (mean - odd) * w_mean


def _edge_mismatch(y: np.ndarray, e: int) -> np.ndarray:
    """Per column, |log| of the power ratio of the first and last ``e`` samples to the interior."""
    tiny = np.finfo(float).tiny
    interior = np.mean(y[e:-e] ** 2, axis=0) + tiny
    return (np.abs(np.log((np.mean(y[:e] ** 2, axis=0) + tiny) / interior))
            + np.abs(np.log((np.mean(y[-e:] ** 2, axis=0) + tiny) / interior)))


def _mean_extension(x: np.ndarray, length: int, fs: float) -> np.ndarray:
    """``length`` samples of the mean of ``x``'s last second (its local level, without noise)."""
    level = x[-max(1, min(x.shape[0], int(round(fs)))):].mean(axis=0, keepdims=True)
    return np.repeat(level, length, axis=0)


def weight(x, fs: float, name: str, *, method: str = "fft", axis: int = 0) -> np.ndarray:
    """Frequency-weight a whole record.

    Parameters
    ----------
    x : array_like
        Acceleration in m/s², 1-D or N-D (time along ``axis``).
    fs : float
        Sample rate in Hz.
    name : str
        Weighting name.
    method : {"fft", "fitted", "matched", "bilinear"}
        ``"fft"``: the analog H applied exactly at every frequency bin (offline; exact to
        Nyquist). ``"fitted"``/``"matched"``/``"bilinear"``: the causal IIR of
        :func:`design_digital`, the same numbers as :class:`WeightingFilter` fed the record in any
        chunking.

    Returns
    -------
    numpy.ndarray, same shape as ``x``.
    """
    arr = np.moveaxis(np.asarray(x, dtype=float), axis, 0)
    if arr.shape[0] == 0:
        raise AnalysisInputError("empty signal: nothing to weight")
    if method == "fft":
        if not np.isfinite(fs) or fs <= 0:
            raise AnalysisInputError(f"sample rate {fs!r} is not a positive number")
        _definition(name)
        y = _fft_weight(arr, float(fs), name)
    else:
        filt = WeightingFilter(name, fs, channels=int(np.prod(arr.shape[1:], dtype=int)),
                               method=method)
        y = filt.process(arr)
    return np.moveaxis(y, 0, axis)


def band_coverage(name: str, fs: float, method: str = "fft") -> tuple[tuple[float, float], str | None]:
    """The band a realisation is valid in at ``fs`` and the warning to show, if any.

    For ``method="fft"`` the weighting is exact up to Nyquist, so the only limit is the data:
    a warning when fs/2 is below the weighting's upper band edge. For the IIR methods this is
    :func:`design_digital`'s measured ``valid_band_hz`` and ``warning``.
    """
    d = _definition(name)
    if method != "fft":
        dw = design_digital(name, fs, method=method)
        return dw.valid_band_hz, dw.warning
    if fs / 2 >= d.band_hz[1]:
        return (0.0, fs / 2), None
    return (0.0, fs / 2), (
        f"at fs = {fs:g} Hz the data cannot represent the {name} band {d.band_hz[0]:g}-"
        f"{d.band_hz[1]:g} Hz: everything above Nyquist ({fs / 2:g} Hz) is missing, so the "
        f"weighted values can be too low"
    )


def digital_error_table(names=("Wk", "Wd", "Wf", "Wc", "We", "Wj", "Wb"),
                        rates=(100.0, 250.0, 500.0, 1000.0),
                        methods=("fitted", "matched", "bilinear"), tolerance_db: float = 0.1):
    """Measured accuracy of the digital filters: a list of :class:`DigitalWeighting` rows.

    One row per (weighting, rate, method); each row holds ``max_error_db`` over the nominal band
    (below Nyquist) and ``valid_band_hz`` at ``tolerance_db``.
    """
    return [design_digital(n, fs, method=m, tolerance_db=tolerance_db)
            for n in names for fs in rates for m in methods]
