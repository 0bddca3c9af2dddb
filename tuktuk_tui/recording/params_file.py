"""Reading vehicle parameters for ``tuktuk modal`` and ``tuktuk tune``.

The parsing and unit checks live in :mod:`analysis.parameters` (pure); this module only reads
files and turns every problem into one :class:`~tuktuk_tui.errors.InputError` line.
"""

from __future__ import annotations

from pathlib import Path

from tuktuk_tui.errors import InputError

__all__ = ["load_parameters"]


def load_parameters(spec: str | None, default: str = "normal"):
    """A preset name or a TOML/JSON file -> :class:`analysis.parameters.ParameterSet`.

    A preset yields its quarter car and Table I for the bounce-pitch model. A file that gives
    only one of the two models gets the other from the defaults (``default`` and Table I).
    """
    from analysis.errors import AnalysisInputError
    from analysis.parameters import (ParameterSet, PRESET_NAMES, bounce_pitch_preset,
                                     parse_parameters, quarter_car_preset)

    spec = default if spec is None else spec
    if spec.strip().lower() in PRESET_NAMES:
        return ParameterSet(quarter_car=quarter_car_preset(spec), bounce_pitch=bounce_pitch_preset(),
                            source=f"preset {spec.strip().lower()}")
    path = Path(spec)
    if not path.exists():
        raise InputError(f"{spec!r} is neither a preset ({', '.join(PRESET_NAMES)}) nor a file")
    if path.is_dir():
        raise InputError(f"{spec} is a folder; give a .toml or .json parameter file")
    suffix = path.suffix.lower()
    if suffix not in (".toml", ".json"):
        raise InputError(f"{spec}: unknown parameter file type {suffix or '(none)'}; "
                         "use .toml or .json")
    try:
        text = path.read_text(encoding="utf-8")
    except (OSError, UnicodeDecodeError) as exc:
        raise InputError(f"cannot read {spec}: {exc}") from exc
    try:
        parsed = parse_parameters(text, suffix[1:], source=path.name)
    except AnalysisInputError as exc:
        raise InputError(str(exc)) from exc
    notes = list(parsed.notes)
    if parsed.quarter_car is None:
        notes.append(f"{path.name} has no [quarter_car]: preset {default} used for it")
    if parsed.bounce_pitch is None:
        notes.append(f"{path.name} has no [bounce_pitch]: Table I used for it")
    return ParameterSet(
        quarter_car=parsed.quarter_car or quarter_car_preset(default),
        bounce_pitch=parsed.bounce_pitch or bounce_pitch_preset(),
        source=str(path), notes=tuple(notes))
