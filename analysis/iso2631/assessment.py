"""ISO 2631-1:1997 assessment of seat-surface vibration: the comfort reactions of Annex C, the
health guidance caution zone of Annex B, the daily exposure A(8) against Directive 2002/44/EC,
and the triaxial seat evaluation that combines them with the clause 6 metrics.

Examples
--------
>>> comfort_reaction(0.985).label
'fairly uncomfortable'
>>> comfort_reaction(0.315).bands     # "less than 0.315" is not uncomfortable: 0.315 is not
('a little uncomfortable',)
>>> comfort_reaction(2.0).bands       # "greater than 2" is extremely uncomfortable: 2.0 is not
('very uncomfortable',)
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import NamedTuple

import numpy as np

from analysis.errors import AnalysisInputError
from analysis.iso2631.metrics import (TAU_S, AxisEvaluation, MotionSicknessDose, TotalValue,
                                      _as_signal, evaluate_weighted, motion_sickness_dose,
                                      total_value, weight_continuous)

__all__ = [
    "ComfortBand",
    "COMFORT_BANDS",
    "K_FACTORS",
    "ComfortReaction",
    "comfort_reaction",
    "HealthVerdict",
    "health_verdict",
    "DailyExposure",
    "daily_exposure",
    "TriaxialEvaluation",
    "evaluate_triaxial",
]

class ComfortBand(NamedTuple):
    """One comfort reaction of ISO 2631-1 Annex C, with its range of a_v in m/s².

    Annex C writes the first range as "less than 0.315", the middle ones as "0.315 to 0.63",
    ..., and the last as "greater than 2": an open edge (``None``) makes the other edge strict,
    the middle ranges include both of theirs.
    """

    label: str
    lower: float | None
    upper: float | None

    def contains(self, a_v: float) -> bool:
        """Whether ``a_v`` (m/s²) lies in this band as Annex C writes it."""
        if self.lower is None:
            return a_v < self.upper
        if self.upper is None:
            return a_v > self.lower
        return self.lower <= a_v <= self.upper


#: ISO 2631-1:1997 Annex C (public transport) comfort reactions to a total value a_v, m/s².
#: The ranges overlap by design: a value may lie in two bands.
COMFORT_BANDS: tuple[ComfortBand, ...] = (
    ComfortBand("not uncomfortable", None, 0.315),
    ComfortBand("a little uncomfortable", 0.315, 0.63),
    ComfortBand("fairly uncomfortable", 0.5, 1.0),
    ComfortBand("uncomfortable", 0.8, 1.6),
    ComfortBand("very uncomfortable", 1.25, 2.5),
    ComfortBand("extremely uncomfortable", 2.0, None),
)

#: Multiplying factors k and weightings by purpose and axis (ISO 2631-1 7.2.3 health, 8.2.2 comfort).
K_FACTORS: dict[str, dict[str, tuple[float, str]]] = {
    "comfort_seat": {"x": (1.0, "Wd"), "y": (1.0, "Wd"), "z": (1.0, "Wk")},
    "health_seated": {"x": (1.4, "Wd"), "y": (1.4, "Wd"), "z": (1.0, "Wk")},
}

_HGCZ_VDV = (8.5, 17.0)  # Annex B.3.1, m/s^1.75
_HGCZ_RMS_8H = (0.43, 0.87)  # Annex B Figure B.1 read at 8 h (Eq. B.1 boundaries), m/s²
_EU_A8 = {"action": 0.5, "limit": 1.15}  # Directive 2002/44/EC Art. 3(2), m/s²
_EU_VDV = {"action": 9.1, "limit": 21.0}  # Directive 2002/44/EC Art. 3(2), m/s^1.75
_EIGHT_HOURS_S = 8 * 3600.0


@dataclass(frozen=True)
class ComfortReaction:
    """Annex C comfort reaction of a total value.

    ``label`` is the first band that holds the value (the paper's reading: 0.985 → fairly
    uncomfortable, 0.537 → a little uncomfortable); ``bands`` lists every band the value lies
    in, because the Annex C ranges overlap by design.
    """

    value: float
    label: str
    bands: tuple[str, ...]
    clause: str = "ISO 2631-1:1997 Annex C (public transport)"


def comfort_reaction(a_v: float) -> ComfortReaction:
    """Annex C reaction for a total value a_v in m/s², with the overlapping bands.

    ``label`` is the first band (in Annex C order) that holds the value; ``bands`` all of them.

    Examples
    --------
    >>> comfort_reaction(0.6).bands
    ('a little uncomfortable', 'fairly uncomfortable')
    """
    if not np.isfinite(a_v) or a_v < 0:
        raise AnalysisInputError(f"comfort needs a finite, non-negative a_v, got {a_v!r}")
    bands = tuple(band.label for band in COMFORT_BANDS if band.contains(a_v))
    return ComfortReaction(float(a_v), bands[0], bands)


def _zone(value: float, lo: float, hi: float) -> str:
    if value < lo:
        return "below"
    return "within" if value <= hi else "above"


_ZONE_TEXT = {
    "below": "below the caution zone: health effects not clearly documented",
    "within": "in the caution zone: potential health risk",
    "above": "above the caution zone: health risks likely",
}


@dataclass(frozen=True)
class HealthVerdict:
    """Annex B health guidance caution zone for a daily exposure of ``daily_exposure_h``.

    rms_8h : the highest k-weighted axis r.m.s. scaled to 8 h by Eq. B.1 (a·√(T/8 h)).
    vdv_daily : the highest k-weighted axis VDV scaled to the daily time by Eq. B.2
        (VDV·(T_day/T_meas)^¼).
    rms_zone / vdv_zone : ``"below"``, ``"within"`` or ``"above"`` the zone.
    """

    daily_exposure_h: float
    dominant_axis: str
    rms_8h: float
    rms_zone: str
    vdv_daily: float
    vdv_zone: str
    zone_rms_8h: tuple[float, float]
    zone_vdv: tuple[float, float]
    text: str
    clause: str = "ISO 2631-1:1997 Annex B (B.1, B.2, Figure B.1); k = 1.4, 1.4, 1 (7.2.3)"


def _check_exposure_times(daily_exposure_h: float, measured_s: float) -> None:
    if daily_exposure_h <= 0 or measured_s <= 0:
        raise AnalysisInputError("daily exposure time and measured duration must be positive")


def _dominant_health_axis(per_axis: dict[str, float]) -> tuple[str, float]:
    """The axis with the highest k·value (seated health k = 1.4, 1.4, 1; 7.2.3) and that k·value.

    Annex B and Directive 2002/44/EC take the highest weighted axis, not the vector sum.
    """
    k = K_FACTORS["health_seated"]
    weighted = {ax: k[ax][0] * v for ax, v in per_axis.items()}
    dom = max(weighted, key=weighted.get)
    return dom, weighted[dom]


def health_verdict(a_w: dict[str, float], vdv: dict[str, float], measured_s: float, *,
                   daily_exposure_h: float = 8.0) -> HealthVerdict:
    """Caution-zone verdict from per-axis a_w and VDV (seated, health k factors)."""
    _check_exposure_times(daily_exposure_h, measured_s)
    dom, k_aw = _dominant_health_axis(a_w)
    rms_8h = k_aw * math.sqrt(daily_exposure_h / 8.0)
    _, k_vdv = _dominant_health_axis(vdv)
    vdv_day = k_vdv * (daily_exposure_h * 3600.0 / measured_s) ** 0.25
    rz, vz = _zone(rms_8h, *_HGCZ_RMS_8H), _zone(vdv_day, *_HGCZ_VDV)
    text = (f"r.m.s. {rms_8h:.2f} m/s² (8 h equivalent) {_ZONE_TEXT[rz]}; "
            f"VDV {vdv_day:.1f} m/s^1.75 over {daily_exposure_h:g} h {_ZONE_TEXT[vz]}")
    return HealthVerdict(daily_exposure_h, dom, rms_8h, rz, vdv_day, vz, _HGCZ_RMS_8H,
                         _HGCZ_VDV, text)


@dataclass(frozen=True)
class DailyExposure:
    """Directive 2002/44/EC daily exposure of a driver.

    a8 : A(8) = max(1.4 a_wx, 1.4 a_wy, a_wz)·√(T/8 h) for ``daily_exposure_h`` of driving.
    a8_per_hour : A(8) of one hour of driving.
    hours_to_action / hours_to_limit : driving hours per day at which A(8) reaches 0.5 / 1.15 m/s².
    vdv_daily : highest k·VDV scaled to the daily time ((T_day/T_meas)^¼).
    hours_to_vdv_action / hours_to_vdv_limit : hours per day at which VDV reaches 9.1 / 21.
    """

    daily_exposure_h: float
    dominant_axis: str
    k_aw: float
    a8: float
    a8_per_hour: float
    hours_to_action: float
    hours_to_limit: float
    exceeds_action: bool
    exceeds_limit: bool
    vdv_dominant_axis: str
    vdv_daily: float
    hours_to_vdv_action: float
    hours_to_vdv_limit: float
    action_a8: float = _EU_A8["action"]
    limit_a8: float = _EU_A8["limit"]
    action_vdv: float = _EU_VDV["action"]
    limit_vdv: float = _EU_VDV["limit"]
    clause: str = "Directive 2002/44/EC Art. 3 and Annex B (highest of 1.4a_wx, 1.4a_wy, a_wz)"


def daily_exposure(a_w: dict[str, float], vdv: dict[str, float], measured_s: float, *,
                   daily_exposure_h: float = 8.0) -> DailyExposure:
    """A(8), A(8) per hour of driving and the driving time that reaches the EU values."""
    _check_exposure_times(daily_exposure_h, measured_s)
    dom, ka = _dominant_health_axis(a_w)
    a8 = ka * math.sqrt(daily_exposure_h / 8.0)
    inf = float("inf")
    h_act = 8.0 * (_EU_A8["action"] / ka) ** 2 if ka > 0 else inf
    h_lim = 8.0 * (_EU_A8["limit"] / ka) ** 2 if ka > 0 else inf
    dv, kv = _dominant_health_axis(vdv)
    vdv_day = kv * (daily_exposure_h * 3600.0 / measured_s) ** 0.25
    # VDV grows as T^(1/4): T = T_meas·(VDV_target / VDV_meas)^4.
    hv_act = measured_s * (_EU_VDV["action"] / kv) ** 4 / 3600.0 if kv > 0 else inf
    hv_lim = measured_s * (_EU_VDV["limit"] / kv) ** 4 / 3600.0 if kv > 0 else inf
    return DailyExposure(daily_exposure_h, dom, ka, a8, ka * math.sqrt(1.0 / 8.0), h_act, h_lim,
                         a8 >= _EU_A8["action"], a8 >= _EU_A8["limit"], dv, vdv_day, hv_act,
                         hv_lim)


@dataclass(frozen=True)
class TriaxialEvaluation:
    """Seat-surface evaluation of a triaxial sensor (x, y: Wd; z: Wk)."""

    axes: tuple[AxisEvaluation, ...]
    comfort_total: TotalValue
    health_total: TotalValue
    vdv_total: TotalValue
    comfort: ComfortReaction
    comfort_z: ComfortReaction
    health: HealthVerdict
    exposure: DailyExposure
    msdv: MotionSicknessDose
    warnings: tuple[str, ...]
    settings: dict = field(default_factory=dict)

    def axis(self, name: str) -> AxisEvaluation:
        """The :class:`AxisEvaluation` of axis ``name``."""
        for a in self.axes:
            if a.axis == name:
                return a
        raise KeyError(name)


def _axis_warnings(axes: tuple[AxisEvaluation, ...]) -> tuple[str, ...]:
    """The axes' warnings, one line for the same band warning of Wd and Wk (they share the
    0.5-80 Hz band), then each axis that needs the additional methods of ISO 2631-1 6.3."""
    merged: dict[str, list[str]] = {}
    for e in axes:
        for w in e.warnings:
            names = merged.setdefault(w.replace(f" {e.weighting} ", " {W} "), [])
            if e.weighting not in names:
                names.append(e.weighting)
    warnings = [key.replace("{W}", "/".join(names)) for key, names in merged.items()]
    warnings += [f"{e.axis}: additional methods needed: " + "; ".join(e.reasons)
                 for e in axes if e.additional_methods_needed]
    return tuple(warnings)


def evaluate_triaxial(acc, fs: float, *, filter_method: str = "fft",
                      running_method: str = "linear", daily_exposure_h: float = 8.0,
                      tau_s: float = TAU_S, select: slice | None = None, breaks=(),
                      weighted=None) -> TriaxialEvaluation:
    """Evaluate a seated person's triaxial seat-surface acceleration.

    Parameters
    ----------
    acc : array_like, shape (n, 3)
        x, y (horizontal) and z (vertical) acceleration in m/s²; gravity may be present.
    fs : float
        Sample rate in Hz.
    filter_method, running_method, tau_s
        See :func:`evaluate_axis`.
    daily_exposure_h : float
        Hours of such riding per day, for the health verdict and A(8).
    select : slice, optional
        Evaluate only these rows (a lap), as slices of the whole record weighted once per
        continuous stretch (:func:`weight_continuous`); default: every row.
    breaks : sequence of int
        Row indices where a new continuous stretch starts (gaps); the weighting never crosses one.
    weighted : tuple of 3 WeightedSignal, optional
        x, y, z already weighted by :func:`weight_continuous` (reused across laps).

    Returns
    -------
    TriaxialEvaluation
    """
    a = np.asarray(acc, dtype=float)
    if a.ndim != 2 or a.shape[1] != 3:
        raise AnalysisInputError(f"expected (n, 3) acceleration x, y, z; got shape {a.shape}")
    sl = slice(0, a.shape[0]) if select is None else slice(*select.indices(a.shape[0])[:2])
    for i in range(3):
        _as_signal(a[:, i], fs, min_duration_s=0.0)
        _as_signal(a[sl, i], fs, min_duration_s=tau_s)
    if weighted is None:
        # Once per continuous stretch of the whole record; a lap is a slice of it.
        weighted = tuple(weight_continuous(a[:, i], fs, w, breaks=breaks,
                                           filter_method=filter_method, tau_s=tau_s)
                         for i, w in enumerate(("Wd", "Wd", "Wk")))
    axes = tuple(
        evaluate_weighted(w.weighted[sl], fs, axis=ax, weighting=w.weighting,
                          running=w.running(sl), unweighted=a[sl, i],
                          filter_method=filter_method, running_method=running_method, tau_s=tau_s)
        for i, (ax, w) in enumerate(zip("xyz", weighted))
    )
    rms = {e.axis: e.weighted_rms for e in axes}
    vdv = {e.axis: e.vdv for e in axes}
    kc = [K_FACTORS["comfort_seat"][ax][0] for ax in "xyz"]
    kh = [K_FACTORS["health_seated"][ax][0] for ax in "xyz"]
    comfort_total = total_value([rms[a_] for a_ in "xyz"], kc, purpose="comfort_seat")
    health_total = total_value([rms[a_] for a_ in "xyz"], kh, purpose="health_seated")
    vdv_total = total_value([vdv[a_] for a_ in "xyz"], kc, purpose="comfort_seat_vdv")
    duration = axes[0].duration_s
    return TriaxialEvaluation(
        axes=axes,
        comfort_total=comfort_total,
        health_total=health_total,
        vdv_total=vdv_total,
        comfort=comfort_reaction(comfort_total.value),
        comfort_z=comfort_reaction(rms["z"]),
        health=health_verdict(rms, vdv, duration, daily_exposure_h=daily_exposure_h),
        exposure=daily_exposure(rms, vdv, duration, daily_exposure_h=daily_exposure_h),
        msdv=motion_sickness_dose(a[sl, 2], fs, filter_method=filter_method, weighted=(
            None if select is None and not len(breaks) else
            weight_continuous(a[:, 2], fs, "Wf", breaks=breaks, filter_method=filter_method,
                              tau_s=tau_s).weighted[sl])),
        warnings=_axis_warnings(axes),
        settings={"fs_hz": float(fs), "filter_method": filter_method,
                  "running_method": running_method, "tau_s": tau_s,
                  "daily_exposure_h": daily_exposure_h,
                  "k_comfort": dict(zip("xyz", kc)), "k_health": dict(zip("xyz", kh)),
                  "weightings": {"x": "Wd", "y": "Wd", "z": "Wk"}},
    )
