"""Vehicle parameter sets: the quarter car (paper eqs. 4-12, Table II) and bounce-pitch (Table I).

Two frozen dataclasses hold the parameters in SI units, a few named presets reproduce the
paper's tables, and :func:`parse_parameters` reads the *text* of a TOML or JSON parameter file
(reading the file itself belongs to the application) with the units checked.

Presets
-------
``soft``, ``normal``, ``hard``
    Table II of the paper, as printed (m_s = 350 kg, m_u = 35 kg).
``modified``
    The paper's tuned suspension (section IV.B): k_s = 485 N/m, k_t = 2214 N/m, C_s = 253 N·s/m.
``table1``
    Table I, the bounce-pitch model (M = 350 kg, J0 = 140.073 kg·m², k1, k2, d1 = d2 = 0.64 m).
    As a quarter car it is Table II ``normal``.
``field``, ``field-soft``, ``field-hard``
    *Field-consistent*: stiffnesses chosen so that the undamped natural frequencies equal the
    FFT peaks the paper measured on the road (body 1.058-1.181 Hz, wheel 9.428-10.517 Hz;
    the paper's section 2). Table II predicts 0.17-0.19 Hz and 1.5-1.7 Hz, so its stiffnesses
    cannot drive a realistic virtual tuk-tuk. ``field`` sits in the middle of the measured
    ranges (1.12 Hz, 9.97 Hz), ``field-soft`` and ``field-hard`` at the ends. The damping is
    not measured anywhere credible; it is set to a sprung damping ratio ξs = 0.35 (an assumed,
    typical value; override it in a parameter file).

File format
-----------
TOML or JSON with an optional ``[quarter_car]`` table and/or ``[bounce_pitch]`` table (or the
quarter-car keys at top level). ``base = "normal"`` starts from a preset. A value is a number in
SI units or a string with a unit, e.g. ``k_s = "18.2 kN/m"``, ``C_s = "1.5 kN*s/m"``,
``m_u = "35 kg"``, ``J0 = "140.073 kg*m^2"``, ``d1 = "640 mm"``. Unknown keys, wrong units,
non-finite, zero or negative values are refused with one line saying what to fix.

Examples
--------
>>> p = quarter_car_preset("normal")
>>> round(p.xi_s, 4)
0.6154
>>> q = parse_parameters('k_s = "18.2 kN/m"\\nbase = "normal"', fmt="toml").quarter_car
>>> q.k_s
18200.0
"""

from __future__ import annotations

import json
import math
from dataclasses import dataclass, field, fields, replace
from typing import Any, Mapping

from analysis.errors import AnalysisInputError
from analysis.units import parse_quantity

__all__ = [
    "QuarterCarParameters",
    "BouncePitchParameters",
    "ParameterSet",
    "QUARTER_CAR_PRESETS",
    "PRESET_NAMES",
    "FIELD_FREQUENCIES_HZ",
    "quarter_car_preset",
    "bounce_pitch_preset",
    "field_consistent",
    "stiffness_for_frequencies",
    "parse_parameters",
    "parse_quantity",
]


def _check_positive(owner: str, name: str, value: float, allow_zero: bool = False) -> None:
    if not isinstance(value, (int, float)) or isinstance(value, bool):
        raise AnalysisInputError(f"{owner}: {name} must be a number, got {value!r}")
    if not math.isfinite(value):
        raise AnalysisInputError(f"{owner}: {name} = {value} is not finite; give a real value")
    if value < 0 or (value == 0 and not allow_zero):
        need = "zero or positive" if allow_zero else "positive"
        raise AnalysisInputError(f"{owner}: {name} = {value:g} is impossible; it must be {need}")


@dataclass(frozen=True)
class QuarterCarParameters:
    """The 2-DOF quarter car of paper eqs. 4-12 and 35 (Table II), SI units.

    Parameters
    ----------
    m_s : float
        Sprung mass (body, seat side), kg.
    m_u : float
        Unsprung mass (wheel, axle, differential), kg.
    k_s : float
        Suspension spring stiffness, N/m.
    k_t : float
        Tyre stiffness, N/m (the paper's k_u in eqs. 4-12).
    C_s : float
        Suspension damping coefficient, N·s/m (zero allowed: undamped).
    name : str
        A label for reports.
    """

    m_s: float
    m_u: float
    k_s: float
    k_t: float
    C_s: float
    name: str = "custom"

    def __post_init__(self) -> None:
        for key in ("m_s", "m_u", "k_s", "k_t"):
            _check_positive("quarter car", key, getattr(self, key))
        _check_positive("quarter car", "C_s", self.C_s, allow_zero=True)
        # Coerce ints to float once so that every consumer sees float64 arithmetic.
        for key in ("m_s", "m_u", "k_s", "k_t", "C_s"):
            object.__setattr__(self, key, float(getattr(self, key)))

    @property
    def xi_s(self) -> float:
        """Sprung damping ratio as the paper defines it (Table II): C_s / (2·√(k_s·m_s))."""
        return self.C_s / (2.0 * math.sqrt(self.k_s * self.m_s))

    @property
    def xi_u(self) -> float:
        """Unsprung damping ratio as the paper defines it (Table II): C_s / (2·√(k_t·m_u))."""
        return self.C_s / (2.0 * math.sqrt(self.k_t * self.m_u))

    def with_values(self, **changes: float | str) -> "QuarterCarParameters":
        """A copy with some fields changed (validated again)."""
        return replace(self, **changes)

    def scaled(self, k_s: float = 1.0, C_s: float = 1.0, k_t: float = 1.0,
               name: str | None = None) -> "QuarterCarParameters":
        """A copy with k_s, C_s and k_t multiplied by the given factors."""
        return replace(self, k_s=self.k_s * k_s, C_s=self.C_s * C_s, k_t=self.k_t * k_t,
                       name=self.name if name is None else name)

    def as_dict(self) -> dict[str, float | str]:
        """Plain dict (for JSON output), units in the key names' SI convention."""
        return {f.name: getattr(self, f.name) for f in fields(self)}


@dataclass(frozen=True)
class BouncePitchParameters:
    """The bounce-pitch 2-DOF model of paper eqs. 13-34 and 49-78 (Table I), SI units.

    Parameters
    ----------
    M : float
        Body mass, kg.
    J0 : float
        Pitch moment of inertia about the centre of mass, kg·m².
    k1, k2 : float
        Front and rear spring stiffness, N/m.
    d1, d2 : float
        Distances of spring 1 (front) and spring 2 (rear) from the centre of mass, m.
    name : str
        A label for reports.
    """

    M: float
    J0: float
    k1: float
    k2: float
    d1: float
    d2: float
    name: str = "custom"

    def __post_init__(self) -> None:
        for key in ("M", "J0", "k1", "k2", "d1", "d2"):
            _check_positive("bounce-pitch", key, getattr(self, key))
            object.__setattr__(self, key, float(getattr(self, key)))

    def as_dict(self) -> dict[str, float | str]:
        """Plain dict (for JSON output)."""
        return {f.name: getattr(self, f.name) for f in fields(self)}


@dataclass(frozen=True)
class ParameterSet:
    """What a parameter file or preset name yields: a quarter car and/or a bounce-pitch set."""

    quarter_car: QuarterCarParameters | None = None
    bounce_pitch: BouncePitchParameters | None = None
    source: str = ""
    notes: tuple[str, ...] = field(default_factory=tuple)


#: Measured FFT peaks of the paper (section IV.B), Hz: (body, wheel) for soft ... hard.
FIELD_FREQUENCIES_HZ: dict[str, tuple[float, float]] = {
    "field-soft": (1.058, 9.428),
    "field": (1.12, 9.97),  # middle of the measured ranges 1.058-1.181 and 9.428-10.517
    "field-hard": (1.181, 10.517),
}
_FIELD_XI_S = 0.35  # assumed sprung damping ratio of the field presets (not measured)
_M_S, _M_U = 350.0, 35.0  # Table II masses, kg


def stiffness_for_frequencies(f_body_hz: float, f_wheel_hz: float, m_s: float,
                              m_u: float) -> tuple[float, float]:
    """Spring and tyre stiffness whose undamped natural frequencies are the two given.

    From det(K - λM) = 0 (paper eq. 36) the roots satisfy λ1·λ2 = k_s·k_t/(m_s·m_u) and
    λ1 + λ2 = k_s/m_s + (k_s + k_t)/m_u; eliminating k_t gives a quadratic in k_s whose smaller
    root is the physical one (the body mode is then mostly the sprung mass).

    Parameters
    ----------
    f_body_hz, f_wheel_hz : float
        Target undamped natural frequencies, Hz (f_body < f_wheel).
    m_s, m_u : float
        Sprung and unsprung mass, kg.

    Returns
    -------
    (k_s, k_t) : tuple of float
        N/m.

    Examples
    --------
    >>> ks, kt = stiffness_for_frequencies(1.058, 9.428, 350, 35)
    >>> round(ks / 1e3, 1), round(kt / 1e3, 1)
    (18.2, 104.3)
    """
    if not (0 < f_body_hz < f_wheel_hz) or not all(map(math.isfinite, (f_body_hz, f_wheel_hz))):
        raise AnalysisInputError(
            f"natural frequencies {f_body_hz:g}, {f_wheel_hz:g} Hz: need 0 < body < wheel")
    lam1, lam2 = (2 * math.pi * f_body_hz) ** 2, (2 * math.pi * f_wheel_hz) ** 2
    s, p = lam1 + lam2, lam1 * lam2
    a = 1.0 / m_s + 1.0 / m_u
    disc = s * s - 4.0 * a * p * m_s
    if disc < 0:
        # (λ1 + λ2)² ≥ 4(1 + m_s/m_u)·λ1·λ2: two springs in series cannot bring the modes
        # closer than this ratio for a given mass ratio.
        c = 4.0 * (1.0 + m_s / m_u)
        rho = ((c - 2.0) + math.sqrt((c - 2.0) ** 2 - 4.0)) / 2.0
        raise AnalysisInputError(
            f"no real springs give {f_body_hz:g} and {f_wheel_hz:g} Hz with m_s {m_s:g} kg, "
            f"m_u {m_u:g} kg: the wheel frequency must be at least {math.sqrt(rho):.3g}× the "
            "body frequency")
    k_s = (s - math.sqrt(disc)) / (2.0 * a)
    k_t = p * m_s * m_u / k_s
    return k_s, k_t


def field_consistent(f_body_hz: float, f_wheel_hz: float, xi_s: float = _FIELD_XI_S,
                     m_s: float = _M_S, m_u: float = _M_U,
                     name: str = "field") -> QuarterCarParameters:
    """A quarter car whose undamped natural frequencies are the measured ones.

    Parameters
    ----------
    f_body_hz, f_wheel_hz : float
        Measured FFT peaks of the body (seat) and wheel (differential), Hz.
    xi_s : float
        Sprung damping ratio C_s / (2·√(k_s·m_s)) to set the damper with.
    m_s, m_u : float
        Masses, kg (Table II by default).
    name : str
        Label.

    Returns
    -------
    QuarterCarParameters
    """
    k_s, k_t = stiffness_for_frequencies(f_body_hz, f_wheel_hz, m_s, m_u)
    return QuarterCarParameters(m_s=m_s, m_u=m_u, k_s=k_s, k_t=k_t,
                                C_s=2.0 * xi_s * math.sqrt(k_s * m_s), name=name)


def _table_ii(name: str, k_s: float, k_t: float, C_s: float) -> QuarterCarParameters:
    return QuarterCarParameters(m_s=_M_S, m_u=_M_U, k_s=k_s, k_t=k_t, C_s=C_s, name=name)


def _build_quarter_car_presets() -> dict[str, QuarterCarParameters]:
    presets = {
        # Table II of the paper.
        "soft": _table_ii("soft", 450.0, 2710.0, 485.0),
        "normal": _table_ii("normal", 510.0, 3075.0, 520.0),
        "hard": _table_ii("hard", 560.0, 3370.0, 614.0),
        # Section IV.B: the tuned suspension (damping ratio 0.3 target).
        "modified": _table_ii("modified", 485.0, 2214.0, 253.0),
        # Table I's masses are Table II's; as a quarter car it is the "normal" condition.
        "table1": _table_ii("table1", 510.0, 3075.0, 520.0),
    }
    for name, (f_body, f_wheel) in FIELD_FREQUENCIES_HZ.items():
        presets[name] = field_consistent(f_body, f_wheel, name=name)
    return presets


#: Named quarter-car presets (Table II, modified, table1, field-consistent).
QUARTER_CAR_PRESETS: Mapping[str, QuarterCarParameters] = _build_quarter_car_presets()
#: Every preset name that :func:`quarter_car_preset` accepts.
PRESET_NAMES: tuple[str, ...] = tuple(QUARTER_CAR_PRESETS)

_TABLE1 = BouncePitchParameters(M=350.0, J0=140.073, k1=479.92, k2=509.6, d1=0.64, d2=0.64,
                                name="table1")


def quarter_car_preset(name: str) -> QuarterCarParameters:
    """The quarter-car preset called ``name`` (see the module docstring for the list).

    Examples
    --------
    >>> quarter_car_preset("modified").C_s
    253.0
    """
    key = name.strip().lower()
    if key not in QUARTER_CAR_PRESETS:
        raise AnalysisInputError(
            f"unknown preset {name!r}; choose one of {', '.join(PRESET_NAMES)} or give a file")
    return QUARTER_CAR_PRESETS[key]


def bounce_pitch_preset(name: str = "table1") -> BouncePitchParameters:
    """The bounce-pitch parameters: only Table I (``table1``) is published.

    Every quarter-car preset name maps to Table I as well, since the paper gives one
    bounce-pitch set for the vehicle.
    """
    key = name.strip().lower()
    if key != "table1" and key not in QUARTER_CAR_PRESETS:
        raise AnalysisInputError(f"unknown bounce-pitch preset {name!r}; use 'table1'")
    return _TABLE1


# ---------------------------------------------------------------------------------------------
# Units
# ---------------------------------------------------------------------------------------------

_QC_DIMENSIONS = {"m_s": "mass", "m_u": "mass", "k_s": "stiffness", "k_t": "stiffness",
                  "C_s": "damping"}
_BP_DIMENSIONS = {"M": "mass", "J0": "inertia", "k1": "stiffness", "k2": "stiffness",
                  "d1": "length", "d2": "length"}
def _quantities(table: Mapping[str, Any], dims: Mapping[str, str], where: str,
                extra: set[str]) -> dict[str, Any]:
    unknown = sorted(set(table) - set(dims) - extra)
    if unknown:
        raise AnalysisInputError(
            f"{where}: unknown key(s) {', '.join(unknown)}; allowed: {', '.join(dims)}")
    out: dict[str, Any] = {}
    for key, value in table.items():
        if key in dims:
            out[key] = parse_quantity(value, dims[key], key)
    return out


def _parse_quarter_car(table: Mapping[str, Any], source: str) -> QuarterCarParameters:
    where = f"{source} [quarter_car]"
    if not isinstance(table, Mapping):
        raise AnalysisInputError(f"{where}: must be a table of values")
    values = _quantities(table, _QC_DIMENSIONS, where, {"base", "name"})
    base_name = table.get("base")
    if base_name is not None:
        if not isinstance(base_name, str):
            raise AnalysisInputError(f"{where}: base must be a preset name")
        base = quarter_car_preset(base_name)
        values = {**{k: getattr(base, k) for k in _QC_DIMENSIONS}, **values}
    missing = [k for k in _QC_DIMENSIONS if k not in values]
    if missing:
        raise AnalysisInputError(
            f"{where}: missing {', '.join(missing)}; give them or start from base = \"normal\"")
    name = table.get("name", source or "file")
    return QuarterCarParameters(**values, name=str(name))


def _parse_bounce_pitch(table: Mapping[str, Any], source: str) -> BouncePitchParameters:
    where = f"{source} [bounce_pitch]"
    if not isinstance(table, Mapping):
        raise AnalysisInputError(f"{where}: must be a table of values")
    values = _quantities(table, _BP_DIMENSIONS, where, {"base", "name"})
    if table.get("base") is not None:
        base = bounce_pitch_preset(str(table["base"]))
        values = {**{k: getattr(base, k) for k in _BP_DIMENSIONS}, **values}
    missing = [k for k in _BP_DIMENSIONS if k not in values]
    if missing:
        raise AnalysisInputError(
            f"{where}: missing {', '.join(missing)}; give them or start from base = \"table1\"")
    return BouncePitchParameters(**values, name=str(table.get("name", source or "file")))


def _loads(text: str, fmt: str, source: str) -> dict[str, Any]:
    if fmt == "json":
        try:
            data = json.loads(text)
        except json.JSONDecodeError as exc:
            raise AnalysisInputError(f"{source}: not valid JSON ({exc.msg} at line {exc.lineno})")
    elif fmt == "toml":
        try:
            import tomllib  # Python >= 3.11
        except ModuleNotFoundError:  # pragma: no cover - Python 3.10
            try:
                import tomli as tomllib  # type: ignore[no-redef]
            except ModuleNotFoundError:
                raise AnalysisInputError(
                    f"{source}: TOML needs Python 3.11 or the 'tomli' package; use JSON instead")
        try:
            data = tomllib.loads(text)
        except tomllib.TOMLDecodeError as exc:
            raise AnalysisInputError(f"{source}: not valid TOML ({exc})")
    else:
        raise AnalysisInputError(f"{source}: unknown format {fmt!r}; use .toml or .json")
    if not isinstance(data, dict):
        raise AnalysisInputError(f"{source}: the top level must be a table/object of values")
    return data


def parse_parameters(text: str, fmt: str = "toml", source: str = "") -> ParameterSet:
    """Parse the text of a parameter file (TOML or JSON), checking every unit and value.

    Parameters
    ----------
    text : str
        The file's content.
    fmt : {"toml", "json"}
        Its format.
    source : str
        The file name, used in messages and as the default ``name``.

    Returns
    -------
    ParameterSet
        ``quarter_car`` and/or ``bounce_pitch`` (at least one).

    Raises
    ------
    AnalysisInputError
        One line naming the key that is wrong and what to write instead.
    """
    source = source or "parameter file"
    data = _loads(text, fmt.lower(), source)
    qc_table = data.get("quarter_car")
    bp_table = data.get("bounce_pitch")
    top = {k: v for k, v in data.items() if k not in ("quarter_car", "bounce_pitch")}
    if qc_table is None and bp_table is None:
        qc_table = top
    elif top:
        allowed = {"name", "notes", "description"}
        stray = sorted(set(top) - allowed)
        if stray:
            raise AnalysisInputError(
                f"{source}: unknown top-level key(s) {', '.join(stray)}; put them in "
                "[quarter_car] or [bounce_pitch]")
    if qc_table is not None and not qc_table and bp_table is None:
        raise AnalysisInputError(f"{source}: no parameters found; see 'tuktuk modal --help'")
    quarter = _parse_quarter_car(qc_table, source) if qc_table is not None else None
    bounce = _parse_bounce_pitch(bp_table, source) if bp_table is not None else None
    return ParameterSet(quarter_car=quarter, bounce_pitch=bounce, source=source)
