"""Repeated shocks on the seat: the ISO 2631-5:2018 method for multiple shocks.

ISO 2631-1 (6.2.1, 6.3) asks for additional methods when the crest factor exceeds 9 or MTVV/a_w
exceeds 1.5; for a ride of potholes and speed bumps, ISO 2631-5 is that method. Its 2018 edition
assesses the vertical axis only (clause 4 a: x and y contribute little to spinal compression):

1. the seat-to-spine transfer function H (clause 5.2, Formula 1): one complex zero and six complex
   poles, unity at 0 Hz, maps the conditioned seat acceleration a_z(t) to the vertical spinal
   response A_z(t) (Formula 2);
2. the positive response peaks A_z,i, the maximum between consecutive zero crossings (clause 5.3),
   give the acceleration dose D_z = 1.07 (Σ A_z,i⁶)^(1/6) (Formula 3), in m/s²;
3. the daily dose D_zd = D_z (t_d/t_m)^(1/6) for t_d of daily exposure (Formula 4), or
   [Σ_j D_z,j⁶ t_d,j/t_m,j]^(1/6) over several conditions (Formula 5);
4. Annex C (informative): the daily compressive stress S_d = m_z D_zd (C.1, m_z = 0.029 MPa per
   m/s² for the 82 kg male of the model, 0.025 female), the static stress S_stat = m_z · 9.81, the
   ultimate strength S_u = 6.75 − S_age·age (C.4, S_age 0.052 male, 0.039 female MPa/year), the
   stress variable R = [Σ_years (S_d N^(1/6) / (S_u − S_stat))⁶]^(1/6) (C.3) for N days a year and
   the probability of a lumbar injury P = 1 − exp(−(R/α)^β) (C.5, Table C.1), banded by Table C.2.

Where the standard leaves a choice, this module chooses and says so (see :data:`ASSUMPTIONS`):

* conditioning: the record's mean is removed (gravity and the sensor's zero-g offset); H passes DC
  with unity gain, so a DC term left in would shift every peak;
* Formula 2 is applied by FFT on the record padded with zeros (no wrap-around of the end's
  response into the start); the impulse response of H decays within about 0.5 s;
* the age of year i of the exposure is b + i with i = 0 … n−1 (the first year at the starting age);
* one record stands for the whole daily exposure (Formula 4), unless several conditions are
  combined with :func:`combine_daily_doses` (Formula 5).

The single shocks themselves (when, where, how large, from the road or not) are
:mod:`analysis.shock_events`.

Examples
--------
>>> import numpy as np
>>> fs = 250.0
>>> t = np.arange(int(20 * fs)) / fs
>>> z = 9.81 + 0.2 * np.sin(2 * np.pi * 3 * t)
>>> z[2500:2513] += 30 * np.sin(np.pi * np.arange(13) / 13)     # one 52 ms bump of 3 g
>>> r = multiple_shocks(z, fs, exposure_h=4.0)    # such a bump every 20 s, 4 h a day, 20 years
>>> round(r.acceleration_dose, 1), round(r.daily_dose, 1), r.risk_band
(30.9, 92.6, 'very high')
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from analysis.errors import AnalysisInputError

__all__ = [
    "ASSUMPTIONS",
    "GRAVITY",
    "Subject",
    "seat_signal",
    "ShockDose",
    "seat_to_spine",
    "spinal_response",
    "response_peaks",
    "acceleration_dose",
    "daily_dose",
    "combine_daily_doses",
    "compressive_stress",
    "injury_risk",
    "injury_probability",
    "risk_band",
    "multiple_shocks",
    "multiple_shocks_by_slice",
    "combined_dose",
]

#: Formula 1: the complex zero (ω in rad/s, ζ) and the six complex poles of H.
_ZERO = (34.0, 0.35)
_POLES = ((31.0, 0.21), (230.0, 0.88), (260.0, 0.80), (320.0, 0.40), (380.0, 0.75),
          (420.0, 0.65))
#: Formula 3: the spine's amplitude factor and the fatigue exponent (Palmgren-Miner, 6).
_DOSE_FACTOR = 1.07
_EXPONENT = 6.0
#: Annex C uses g = 9.81 m/s² for the static stress.
GRAVITY = 9.81
#: Annex C constants per sex: m_z (MPa per m/s², C.2), S_age (MPa/year, C.4), Weibull α, β (Table
#: C.1) and the R of 10 %, 50 %, 90 % risk (Table C.2).
_ANNEX_C = {
    "male": {"mz": 0.029, "s_age": 0.052, "weibull": (1.613, 2.799), "bands": (0.72, 1.42, 2.17)},
    "female": {"mz": 0.025, "s_age": 0.039, "weibull": (0.959, 3.709),
               "bands": (0.52, 0.87, 1.20)},
}
_S_U0 = 6.75  # MPa, ultimate strength at age 0 (C.4)
#: H's highest pole is 420 rad/s (67 Hz): a record sampled below twice that misses part of the
#: response it shapes, so its peaks may read low.
_MIN_FS = 2 * 420.0 / (2 * math.pi)
_PAD_S = 2.0  # zeros after the record for the FFT: many times H's decay time 1/(ζ1 ω1) ≈ 0.15 s

#: The choices this implementation makes where ISO 2631-5:2018 leaves one (shown with each result).
ASSUMPTIONS = (
    "ISO 2631-5:2018 multiple shocks, vertical (z) axis of the seat only (clause 4 a)",
    "conditioning: record mean removed (gravity, sensor offset); H(0) = 1 passes DC",
    "Formula 2 by FFT on the record padded with 2 s of zeros (no wrap-around)",
    "peaks: positive maxima between zero crossings of A_z (clause 5.3)",
    "Annex C model subject: 82 kg male by default (m_z = 0.029 MPa per m/s²)",
    "year i of exposure at age b + i, i = 0..n-1",
)


@dataclass(frozen=True)
class Subject:
    """The exposed person and exposure history of Annex C.

    sex : "male" or "female" (m_z, S_age, Weibull and Table C.2 constants).
    start_age : b, the age at which the exposure started, years.
    years : n, the number of years of exposure.
    days_per_year : N, the days of exposure in a year.
    """

    sex: str = "male"
    start_age: float = 20.0
    years: int = 20
    days_per_year: float = 240.0

    def __post_init__(self) -> None:
        if self.sex not in _ANNEX_C:
            raise AnalysisInputError(f"sex {self.sex!r}: ISO 2631-5 Annex C has 'male' or "
                                     "'female' constants")
        if int(self.years) != self.years or self.years < 1:
            raise AnalysisInputError(f"years {self.years!r}: give a whole number of years >= 1")
        if not (self.days_per_year > 0 and self.start_age >= 0):
            raise AnalysisInputError("days_per_year must be positive and start_age >= 0")


@dataclass(frozen=True)
class ShockDose:
    """ISO 2631-5:2018 multiple-shock result of one record (a lap, a segment, a recording).

    acceleration_dose : D_z, m/s² (Formula 3) over ``measured_s``.
    daily_dose : D_zd, m/s² for ``exposure_h`` hours a day (Formula 4).
    compressive_stress : S_d, MPa (C.1); ``risk`` R (C.3); ``probability`` P (C.5), 0-1;
    risk_band : "low" (< 10 %), "moderate" (10-50 %), "high" (50-90 %) or "very high" (Table C.2).
    peaks : number of positive response peaks; ``largest_peak`` the largest A_z,i, m/s².
    notes : what may make these numbers wrong (a sample rate too low for H's poles).
    """

    acceleration_dose: float
    measured_s: float
    exposure_h: float
    daily_dose: float
    compressive_stress: float
    risk: float
    probability: float
    risk_band: str
    peaks: int
    largest_peak: float
    subject: Subject
    notes: tuple[str, ...] = ()
    assumptions: tuple[str, ...] = ASSUMPTIONS
    clause: str = "ISO 2631-5:2018 5.2 (Formulae 1, 2), 5.3 (3, 4), Annex C (C.1-C.5)"


def _constants(sex: str) -> dict:
    if sex not in _ANNEX_C:
        raise AnalysisInputError(f"sex {sex!r}: ISO 2631-5 Annex C has 'male' or 'female' "
                                 "constants")
    return _ANNEX_C[sex]


def seat_to_spine(f_hz) -> np.ndarray:
    """H(jω) of the seat-to-spine transfer function (ISO 2631-5:2018 5.2, Formula 1).

    H = (1 + 2ζ₁p/ω₁ + (p/ω₁)²) / Π_k (1 + 2ζ_k p/ω_k + (p/ω_k)²), p = jω.

    Examples
    --------
    >>> [round(float(abs(h)), 3) for h in seat_to_spine([0.0, 5.0])]
    [1.0, 1.543]
    """
    p = 2j * np.pi * np.asarray(f_hz, dtype=float)
    w0, z0 = _ZERO
    h = 1.0 + 2.0 * z0 * p / w0 + (p / w0) ** 2
    for wk, zk in _POLES:
        h = h / (1.0 + 2.0 * zk * p / wk + (p / wk) ** 2)
    return h


def seat_signal(az, fs: float) -> np.ndarray:
    """``az`` as a float array once it is a finite 1-D record of 2 samples or more at a positive
    rate; otherwise :class:`AnalysisInputError` says what is wrong."""
    a = np.asarray(az, dtype=float)
    if a.ndim != 1 or a.size < 2:
        raise AnalysisInputError(f"expected a 1-D seat z signal of 2 samples or more, got shape "
                                 f"{a.shape}")
    if not np.all(np.isfinite(a)):
        raise AnalysisInputError(f"seat z has {int(np.sum(~np.isfinite(a)))} NaN/inf samples; "
                                 "clean or trim the record")
    if not (np.isfinite(fs) and fs > 0):
        raise AnalysisInputError(f"sample rate {fs!r} is not a positive number")
    return a


def spinal_response(az, fs: float) -> np.ndarray:
    """The vertical spinal response A_z(t), m/s² (Formula 2), from the seat's z acceleration.

    The mean is removed first (the standard assumes a conditioned signal; gravity would pass H's
    unity DC gain), and the FFT runs on the record padded with zeros, so the end's response does
    not wrap into the start.
    """
    a = seat_signal(az, fs)
    a = a - a.mean()
    n = a.size + int(math.ceil(_PAD_S * fs))
    spectrum = np.fft.rfft(a, n)
    f = np.fft.rfftfreq(n, 1.0 / fs)
    return np.fft.irfft(spectrum * seat_to_spine(f), n)[: a.size]


def response_peaks(response) -> tuple[np.ndarray, np.ndarray]:
    """Indices and values of the positive peaks of A_z: the maximum of each run above zero
    (clause 5.3, "between two consecutive zero crossings")."""
    r = np.asarray(response, dtype=float)
    positive = np.r_[False, r > 0.0, False]
    edges = np.flatnonzero(np.diff(positive.astype(np.int8)))
    starts, stops = edges[::2], edges[1::2]
    if starts.size == 0:
        return np.zeros(0, dtype=int), np.zeros(0)
    values = np.maximum.reduceat(r, starts)
    # The index of each run's maximum, for the shock times (argmax per run).
    index = np.array([s + int(np.argmax(r[s:e])) for s, e in zip(starts, stops)], dtype=int)
    return index, values


def acceleration_dose(peaks) -> float:
    """D_z = 1.07 (Σ A_z,i⁶)^(1/6), m/s² (Formula 3); 0 without peaks."""
    p = np.asarray(peaks, dtype=float).ravel()
    if p.size == 0:
        return 0.0
    # Scaled by the largest peak first: the sixth powers of 100 m/s² peaks are 1e12 each.
    top = float(np.max(np.abs(p)))
    if top == 0:
        return 0.0
    return float(_DOSE_FACTOR * top * np.sum((p / top) ** _EXPONENT) ** (1.0 / _EXPONENT))


def daily_dose(dose: float, measured_s: float, exposure_s: float) -> float:
    """D_zd = D_z (t_d/t_m)^(1/6), m/s² (Formula 4): ``dose`` measured over ``measured_s``,
    scaled to ``exposure_s`` of exposure a day."""
    if not (measured_s > 0 and exposure_s > 0):
        raise AnalysisInputError("measured and daily exposure times must be positive")
    return float(dose * (exposure_s / measured_s) ** (1.0 / _EXPONENT))


def combine_daily_doses(doses, measured_s, exposure_s) -> float:
    """D_zd = [Σ_j D_z,j⁶ t_d,j/t_m,j]^(1/6), m/s² (Formula 5): several conditions in a day
    (for example laps at 20, 30 and 40 km/h, each for its share of the driving day)."""
    d, tm, td = (np.asarray(v, dtype=float).ravel() for v in (doses, measured_s, exposure_s))
    if not (d.size == tm.size == td.size) or d.size == 0:
        raise AnalysisInputError("give one dose, measured time and exposure time per condition")
    if np.any(tm <= 0) or np.any(td <= 0):
        raise AnalysisInputError("measured and daily exposure times must be positive")
    return float(np.sum(d**_EXPONENT * td / tm) ** (1.0 / _EXPONENT))


def compressive_stress(daily: float, sex: str = "male") -> float:
    """S_d = m_z D_zd, MPa (Annex C, C.1)."""
    return float(_constants(sex)["mz"] * daily)


def injury_risk(stress: float, subject: Subject = Subject()) -> float:
    """R = [Σ_i (S_d N^(1/6) / (S_u,i − S_stat))⁶]^(1/6) (Annex C, C.3 and C.4).

    S_u,i = 6.75 − S_age (b + i) for i = 0 … n−1 and S_stat = m_z · 9.81.
    """
    c = _ANNEX_C[subject.sex]
    ages = subject.start_age + np.arange(int(subject.years), dtype=float)
    margin = _S_U0 - c["s_age"] * ages - c["mz"] * GRAVITY
    if np.any(margin <= 0):
        raise AnalysisInputError(f"exposure up to age {ages[-1]:g}: the Annex C strength model "
                                 "runs out (S_u <= S_stat); give fewer years or a younger start")
    terms = stress * subject.days_per_year ** (1.0 / _EXPONENT) / margin
    return float(np.sum(terms**_EXPONENT) ** (1.0 / _EXPONENT))


def injury_probability(risk: float, sex: str = "male") -> float:
    """P = 1 − exp(−(R/α)^β), 0-1 (Annex C, C.5, Weibull coefficients of Table C.1)."""
    alpha, beta = _constants(sex)["weibull"]
    return float(1.0 - math.exp(-((max(risk, 0.0) / alpha) ** beta)))


def risk_band(risk: float, sex: str = "male") -> str:
    """The Table C.2 band of R: "low" (< 10 %), "moderate", "high", "very high" (>= 90 %)."""
    r10, r50, r90 = _constants(sex)["bands"]
    if risk < r10:
        return "low"
    if risk < r50:
        return "moderate"
    return "high" if risk < r90 else "very high"


def multiple_shocks(seat_z, fs: float, *, exposure_h: float = 8.0,
                    subject: Subject = Subject()) -> ShockDose:
    """The ISO 2631-5:2018 multiple-shock chain on a seat's vertical acceleration.

    Parameters
    ----------
    seat_z : array_like
        Seat z acceleration, m/s² (gravity may be in it: the mean is removed).
    fs : float
        Sample rate, Hz (uniform).
    exposure_h : float
        Daily exposure t_d in hours of this ride (Formula 4).
    subject : Subject
        Annex C exposed person and exposure history.
    """
    a = seat_signal(seat_z, fs)
    _, peaks = response_peaks(spinal_response(a, fs))
    return _dose(peaks, a.size / fs, exposure_h, subject, _rate_notes(fs))


def _rate_notes(fs: float) -> tuple[str, ...]:
    if fs >= _MIN_FS:
        return ()
    return (f"sampled at {fs:g} Hz, below {_MIN_FS:.0f} Hz (twice the transfer function's "
            "highest pole, 67 Hz): the spinal response and the doses may read low",)


def _dose(peaks: np.ndarray, measured_s: float, exposure_h: float, subject: Subject,
          notes: tuple[str, ...] = ()) -> ShockDose:
    """Formulae 3 and 4 and Annex C from the response peaks of ``measured_s`` seconds."""
    return _chain(acceleration_dose(peaks), int(peaks.size),
                  float(peaks.max()) if peaks.size else 0.0, measured_s, exposure_h, subject,
                  notes)


def _chain(dz: float, n_peaks: int, largest: float, measured_s: float, exposure_h: float,
           subject: Subject, notes: tuple[str, ...] = ()) -> ShockDose:
    """Formula 4 and Annex C from a dose D_z measured over ``measured_s`` seconds."""
    if not exposure_h > 0:
        raise AnalysisInputError(f"exposure {exposure_h!r} h: give a positive daily exposure")
    dzd = daily_dose(dz, measured_s, exposure_h * 3600.0)
    sd = _ANNEX_C[subject.sex]["mz"] * dzd
    r = injury_risk(sd, subject)
    return ShockDose(
        acceleration_dose=float(dz), measured_s=float(measured_s), exposure_h=float(exposure_h),
        daily_dose=dzd, compressive_stress=sd, risk=r,
        probability=injury_probability(r, subject.sex), risk_band=risk_band(r, subject.sex),
        peaks=int(n_peaks), largest_peak=float(largest), subject=subject, notes=tuple(notes))


def multiple_shocks_by_slice(seat_z, fs: float, slices, *, exposure_h: float = 8.0,
                             subject: Subject = Subject()) -> tuple[ShockDose, ...]:
    """The multiple-shock chain of several slices of one record (segments of a lap, say).

    The spinal response runs once over the whole record (a slice's first peaks then carry the
    response to what came before it, as the spine does), and each positive peak counts in the
    slice its maximum falls in. ``slices`` are (start, stop) sample indices; each slice's daily
    values extrapolate it to ``exposure_h`` hours a day, as if the whole day were like it.
    """
    a = seat_signal(seat_z, fs)
    index, peaks = response_peaks(spinal_response(a, fs))
    out = []
    for i0, i1 in slices:
        if not (0 <= i0 < i1 <= a.size):
            raise AnalysisInputError(f"slice {i0}:{i1} is not inside the record of {a.size} "
                                     "samples")
        out.append(_dose(peaks[(index >= i0) & (index < i1)], (i1 - i0) / fs, exposure_h,
                         subject, _rate_notes(fs)))
    return tuple(out)


def combined_dose(doses, *, exposure_h: float | None = None) -> ShockDose:
    """One result for several records measured apart (the laps of a recording): their peaks
    together over their total time, D_z = (Σ_j D_z,j⁶)^(1/6) (Formula 3), then Formula 4 and
    Annex C; the exposure and subject of the first unless ``exposure_h`` is given."""
    doses = tuple(doses)
    if not doses:
        raise AnalysisInputError("no records to combine")
    dz = float(np.sum(np.array([d.acceleration_dose for d in doses]) ** _EXPONENT)
               ** (1.0 / _EXPONENT))
    return _chain(dz, sum(d.peaks for d in doses), max(d.largest_peak for d in doses),
                  sum(d.measured_s for d in doses),
                  doses[0].exposure_h if exposure_h is None else exposure_h, doses[0].subject,
                  tuple(dict.fromkeys(n for d in doses for n in d.notes)))
