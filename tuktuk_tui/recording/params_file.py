"""Reading vehicle parameters and field recordings for ``tuktuk modal`` and ``tuktuk tune``.

The parsing and unit checks live in :mod:`analysis.parameters` (pure); this module only reads
files and turns every problem into one :class:`~tuktuk_tui.errors.InputError` line.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np

from tuktuk_tui.errors import InputError

__all__ = ["load_parameters", "FieldRecord", "load_field_record"]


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


@dataclass(frozen=True)
class FieldRecord:
    """Vertical dynamic acceleration of seat and differential from a recording."""

    fs: float
    seat_z: np.ndarray
    diff_z: np.ndarray
    speed_kmh: float | None
    description: str
    notes: tuple[str, ...]
    #: Row times (s) of the uniform grid; it jumps over the gaps cut out (the stretches' ends).
    t: np.ndarray | None = None


def load_field_record(path: str, lap: int | None = None) -> FieldRecord:
    """Open a session folder (or one lap of it), uniform-sample it and remove gravity.

    Uses :class:`tuktuk_tui.recording.session.Session` and :func:`analysis.preprocess.prepare`.
    """
    import warnings

    from analysis.errors import AnalysisInputError
    from analysis.preprocess import prepare
    from tuktuk_tui.recording.session import Session

    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        session = Session.open(path)
        block = session.samples(lap=lap)
    if block.t.size < 10:
        raise InputError(f"{path}: {'lap ' + str(lap) if lap is not None else 'recording'} "
                         "holds fewer than 10 samples")
    # Protocol flags bit0 seat_ok, bit1 diff_ok: a sensor never ok was not there (its columns
    # hold no measurement), and both are needed here.
    for bit, sensor in ((0x01, "seat"), (0x02, "differential")):
        if block.flags.size and not np.any(block.flags & bit):
            raise InputError(f"{path}: the {sensor} sensor was not recorded (its ok flag is never "
                             "set); the model needs both the seat and the differential")
    speed = None
    if lap is not None:
        for entry in session.laps:
            if entry.get("id") == lap:
                speed = entry.get("speed_kmh")
    try:
        rec = prepare({"seat": block.seat, "diff": block.diff}, t=block.t)
    except AnalysisInputError as exc:
        raise InputError(f"{path}: {exc}") from exc
    desc = f"{Path(path).name}" + (f" lap {lap}" if lap is not None else "")
    return FieldRecord(fs=rec.fs, seat_z=rec.channels["seat"][:, 2],
                       diff_z=rec.channels["diff"][:, 2], speed_kmh=speed, description=desc,
                       notes=tuple(rec.notes) + tuple(rec.warnings) + tuple(session.problems),
                       t=rec.t)
