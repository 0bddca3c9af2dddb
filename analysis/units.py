"""Physical quantities as engineers write them: ``"18.2 kN/m"``, ``"1.5 kN*s/m"``, ``"640 mm"``,
read into SI units with the unit checked against what the value measures.

Examples
--------
>>> parse_quantity("18.2 kN/m", "stiffness", "k_s")
18200.0
"""

from __future__ import annotations

import re
from typing import Any

from analysis.errors import AnalysisInputError

__all__ = ["parse_quantity"]

#: dimension -> {unit spelling (normalised) -> factor to SI}
_UNITS: dict[str, dict[str, float]] = {
    "mass": {"kg": 1.0, "g": 1e-3, "t": 1e3},
    "stiffness": {"n/m": 1.0, "kn/m": 1e3, "n/mm": 1e3, "kn/mm": 1e6},
    "damping": {"ns/m": 1.0, "kns/m": 1e3, "n/(m/s)": 1.0, "kg/s": 1.0},
    "inertia": {"kgm^2": 1.0, "kgm2": 1.0},
    "length": {"m": 1.0, "mm": 1e-3, "cm": 1e-2},
}
#: how an error message spells the normalised units (as a user writes them)
_UNIT_SPELLING = {"n/m": "N/m", "kn/m": "kN/m", "n/mm": "N/mm", "kn/mm": "kN/mm",
                  "ns/m": "N·s/m", "kns/m": "kN·s/m", "n/(m/s)": "N/(m/s)", "kgm^2": "kg·m²",
                  "kgm2": "kg m2"}
_SI_NAMES = {"mass": "kg", "stiffness": "N/m", "damping": "N·s/m", "inertia": "kg·m²",
             "length": "m"}
_NUMBER_UNIT = re.compile(r"^\s*([-+]?(?:\d+\.?\d*|\.\d+)(?:[eE][-+]?\d+)?)\s*(.*?)\s*$")


def _normalise_unit(unit: str) -> str:
    u = unit.lower().replace("·", "").replace("*", "").replace("⋅", "").replace(" ", "")
    return u.replace("²", "^2").replace("kgm**2", "kgm^2")


def parse_quantity(value: Any, dimension: str, key: str = "value") -> float:
    """A number in SI units from a number or a ``"<number> <unit>"`` string.

    Parameters
    ----------
    value : float or str
        ``510``, ``"510 N/m"``, ``"0.51 kN/m"``.
    dimension : {"mass", "stiffness", "damping", "inertia", "length"}
        What the value measures; the unit must be one of that dimension.
    key : str
        The parameter's name, for the error message.

    Returns
    -------
    float
        The value in SI units (kg, N/m, N·s/m, kg·m², m).

    Examples
    --------
    >>> parse_quantity("1.5 kN*s/m", "damping", "C_s")
    1500.0
    """
    units = _UNITS[dimension]
    if isinstance(value, bool):
        raise AnalysisInputError(f"{key}: {value!r} is not a number; give e.g. {key} = 510")
    if isinstance(value, (int, float)):
        return float(value)
    if not isinstance(value, str):
        raise AnalysisInputError(f"{key}: {value!r} is not a number or '<number> <unit>'")
    match = _NUMBER_UNIT.match(value)
    if not match:
        raise AnalysisInputError(
            f"{key} = {value!r}: write a number and a unit, e.g. '510 {_SI_NAMES[dimension]}'")
    number, unit = float(match.group(1)), _normalise_unit(match.group(2))
    if unit == "":
        return number
    if unit not in units:
        allowed = ", ".join(_UNIT_SPELLING.get(u, u) for u in units)
        raise AnalysisInputError(
            f"{key} = {value!r}: unit {match.group(2)!r} is not a {dimension} unit "
            f"(use one of {allowed})")
    return number * units[unit]
