"""Was it the same test? Checks of two setups' test conditions; identified parameters; predictions.

A difference between two setups means something only if the test was the same: the same speeds,
the same route and segments, the same sensor settings, the same road. :func:`check_conditions`
names every difference it finds. The road is compared through the unsprung side: below the
wheel-hop resonance the differential follows the road, so the differential's vertical r.m.s. in
a low band (1.5-4 Hz by default, well under the ≈ 10 Hz wheel hop, where the suspension setting
changes it by a few per cent only) measures the road input. A mean-square ratio beyond a factor
2 is more than half an ISO 8608 class (one class is a factor 4 in the displacement PSD
Gd(n0)): another road, or the same road in another state.

:func:`parameter_differences` compares the identified k_s, C_s, k_t (standard errors from the
fit, :mod:`analysis.identification`) with a normal-approximation interval, and
:func:`predicted_vs_measured` sets the change a tuning report predicted for B beside the change
measured.

Examples
--------
>>> a = FieldConditions("soft", (30.0, 40.0), ("straight", "curve"), 250.0, 4.0,
...                    {30.0: 0.50, 40.0: 0.80})
>>> b = FieldConditions("hard", (30.0,), ("straight", "bend"), 100.0, 4.0, {30.0: 2.6})
>>> [c.kind for c in check_conditions(a, b)]
['speeds', 'segments', 'rate', 'road']
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Mapping

from analysis.compare import Difference

__all__ = ["FieldConditions", "ConditionCheck", "ParameterEstimate", "ParameterDifference",
           "Prediction", "check_conditions", "parameter_differences", "predicted_vs_measured",
           "ROAD_BAND_HZ", "ROAD_RATIO_LIMIT"]

#: Band of the differential's vertical acceleration that measures the road input, Hz.
ROAD_BAND_HZ = (1.5, 4.0)
#: Mean-square ratio beyond which the road input differs (half an ISO 8608 class).
ROAD_RATIO_LIMIT = 2.0


@dataclass(frozen=True)
class FieldConditions:
    """What one setup's test was: speeds, segments, sensor settings, road input per speed.

    road_ms : speed → mean square of the differential's vertical acceleration in
        :data:`ROAD_BAND_HZ` (m²/s⁴), averaged over that speed's laps.
    """

    label: str
    speeds_kmh: tuple[float, ...]
    segment_names: tuple[str, ...]
    rate_hz: float | None
    range_g: float | None
    road_ms: Mapping[float, float]


@dataclass(frozen=True)
class ConditionCheck:
    """One difference in the test itself: ``kind`` (speeds, segments, rate, range, road)."""

    kind: str
    text: str


def check_conditions(a: FieldConditions, b: FieldConditions) -> tuple[ConditionCheck, ...]:
    """Every way B's test differs from A's (empty when they match)."""
    out = []
    sa, sb = set(a.speeds_kmh), set(b.speeds_kmh)
    if sa != sb:
        out.append(ConditionCheck("speeds", _only("speeds", a.label, sa - sb, b.label, sb - sa,
                                                  " km/h")))
    ga, gb = set(a.segment_names), set(b.segment_names)
    if ga != gb:
        out.append(ConditionCheck("segments", _only("segments", a.label, ga - gb, b.label,
                                                    gb - ga, "")))
    for kind, va, vb, unit in (("rate", a.rate_hz, b.rate_hz, "Hz"),
                               ("range", a.range_g, b.range_g, "g")):
        if va != vb:
            out.append(ConditionCheck(kind, f"sensor {kind}: A ({a.label}) {_num(va)} {unit}, "
                                            f"B ({b.label}) {_num(vb)} {unit}"))
    for s in sorted(sa & sb):
        ma, mb = a.road_ms.get(s), b.road_ms.get(s)
        if not ma or not mb or not (math.isfinite(ma) and math.isfinite(mb)):
            continue
        ratio = mb / ma
        if not 1 / ROAD_RATIO_LIMIT <= ratio <= ROAD_RATIO_LIMIT:
            out.append(ConditionCheck(
                "road", f"road input at {s:g} km/h differs: differential z mean square "
                        f"{ROAD_BAND_HZ[0]:g}-{ROAD_BAND_HZ[1]:g} Hz B/A = "
                        f"{ratio:.2f} (beyond ×{ROAD_RATIO_LIMIT:g}, half an ISO 8608 class): "
                        "another road or road state; the comfort difference is not the "
                        "suspension's alone"))
    return tuple(out)


def _only(what, la, only_a, lb, only_b, unit) -> str:
    def fmt(xs):
        """The values as a sorted, comma-separated list."""
        return ", ".join(f"{x:g}{unit}" if isinstance(x, float) else repr(x)
                         for x in sorted(xs)) or "none"

    return (f"other {what} driven: only in A ({la}): {fmt(only_a)}; only in B ({lb}): "
            f"{fmt(only_b)}")


def _num(v) -> str:
    return "unknown" if v is None else f"{v:g}"


@dataclass(frozen=True)
class ParameterEstimate:
    """An identified parameter and its standard uncertainty (None when not identified)."""

    value: float | None
    std: float | None


@dataclass(frozen=True)
class ParameterDifference:
    """B − A of an identified suspension parameter with a normal-approximation interval."""

    name: str
    unit: str
    a: float | None
    a_std: float | None
    b: float | None
    b_std: float | None
    difference: float | None
    low: float | None
    high: float | None
    verdict: str
    method: str = ("difference ± z·√(σ_A² + σ_B²), σ the fits' standard uncertainties "
                   "(statistical ⊕ resolution change)")


def parameter_differences(a: Mapping[str, ParameterEstimate], b: Mapping[str, ParameterEstimate],
                          *, confidence: float = 0.95) -> tuple[ParameterDifference, ...]:
    """k_s, C_s, k_t of B − A; verdict higher / lower / not distinguishable / not identified."""
    from scipy import stats

    z = float(stats.norm.ppf(0.5 + confidence / 2))
    units = {"k_s": "N/m", "C_s": "N·s/m", "k_t": "N/m"}
    out = []
    for name, unit in units.items():
        pa, pb = a.get(name), b.get(name)
        if pa is None or pb is None or pa.value is None or pb.value is None:
            out.append(ParameterDifference(name, unit, getattr(pa, "value", None),
                                           getattr(pa, "std", None), getattr(pb, "value", None),
                                           getattr(pb, "std", None), None, None, None,
                                           "not identified"))
            continue
        d = pb.value - pa.value
        h = z * math.hypot(pa.std or 0.0, pb.std or 0.0)
        verdict = "higher" if d - h > 0 else "lower" if d + h < 0 else "not distinguishable"
        out.append(ParameterDifference(name, unit, pa.value, pa.std, pb.value, pb.std, d,
                                       d - h, d + h, verdict))
    return tuple(out)


@dataclass(frozen=True)
class Prediction:
    """A change the tuning report predicted for B beside the change measured."""

    quantity: str
    predicted: float
    measured: float | None
    low: float | None
    high: float | None
    within: bool | None
    text: str


def predicted_vs_measured(design: str, original: Mapping[str, float],
                          predicted: Mapping[str, float], measured_a_w: Difference | None,
                          measured_params: tuple[ParameterDifference, ...] = ()
                          ) -> tuple[Prediction, ...]:
    """Set a tuning report's predicted change beside the measured one.

    Parameters
    ----------
    design : str
        The tuning report's candidate B follows (``"ζ = 0.3"`` or a what-if).
    original, predicted : mapping
        The report's ``weighted_rms`` (a_w z, m/s²) and parameters (``k_s``, ``C_s``,
        ``k_t``) for the original suspension and for the design.
    measured_a_w : Difference, optional
        The measured overall a_w z difference B − A.
    measured_params : tuple of ParameterDifference
        The identified parameters' differences.
    """
    out = []
    if measured_a_w is not None and original.get("weighted_rms"):
        rel = predicted["weighted_rms"] / original["weighted_rms"] - 1
        a = measured_a_w.a
        meas = measured_a_w.relative
        lo, hi = measured_a_w.low / a, measured_a_w.high / a
        within = lo <= rel <= hi
        out.append(Prediction(
            "a_w z", rel, meas, lo, hi, within,
            f"a_w z: {design} predicted {100 * rel:+.1f} %, measured {100 * meas:+.1f} % "
            f"[{100 * lo:+.1f}, {100 * hi:+.1f}] %: "
            + ("the prediction lies inside the measured interval" if within else
               "the prediction lies outside the measured interval")))
    for p in measured_params:
        if p.name not in predicted or p.name not in original or p.difference is None:
            continue
        rel = predicted[p.name] / original[p.name] - 1
        meas = p.difference / p.a
        lo, hi = p.low / p.a, p.high / p.a
        within = lo <= rel <= hi
        out.append(Prediction(
            p.name, rel, meas, lo, hi, within,
            f"{p.name}: {design} predicted {100 * rel:+.1f} %, identified {100 * meas:+.1f} % "
            f"[{100 * lo:+.1f}, {100 * hi:+.1f}] %"))
    return tuple(out)
