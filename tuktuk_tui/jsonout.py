"""The one JSON serialiser: every ``--json`` output and ``report.json`` go through it.

Frozen dataclasses become objects (field order kept), tuples and arrays lists, complex
numbers ``{"re": …, "im": …}``, numpy scalars plain numbers, dates ISO 8601 text, and NaN or infinity ``null``
(JSON has no NaN, and a number that could not be computed must not pass for one).

Examples
--------
>>> import math
>>> from dataclasses import dataclass
>>> @dataclass(frozen=True)
... class Peak:
...     frequency_hz: float
...     gain: complex
>>> dumps(Peak(math.nan, 1 + 2j))
'{"frequency_hz": null, "gain": {"re": 1.0, "im": 2.0}}'
"""

from __future__ import annotations

import dataclasses
import datetime
import enum
import json
import math
from typing import Any

import numpy as np

__all__ = ["to_jsonable", "dumps"]


def to_jsonable(obj: Any, *, max_array: int | None = None) -> Any:
    """``obj`` as nested dicts, lists, strings, numbers, booleans and None.

    Parameters
    ----------
    obj : any
        Dataclasses, dicts, sequences, numpy arrays and scalars, complex numbers, enums.
    max_array : int, optional
        Leave out dataclass fields holding a numpy array longer than this (a summary on the
        terminal; ``tuktuk export`` writes the samples).
    """
    if dataclasses.is_dataclass(obj) and not isinstance(obj, type):
        out = {}
        for f in dataclasses.fields(obj):
            value = getattr(obj, f.name)
            if max_array is not None and isinstance(value, np.ndarray) and value.size > max_array:
                continue
            out[f.name] = to_jsonable(value, max_array=max_array)
        return out
    if isinstance(obj, dict):
        return {str(k): to_jsonable(v, max_array=max_array) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [to_jsonable(v, max_array=max_array) for v in obj]
    if isinstance(obj, np.ndarray):
        return to_jsonable(obj.tolist(), max_array=max_array)
    if isinstance(obj, enum.Enum):
        return to_jsonable(obj.value, max_array=max_array)
    return _scalar(obj)


def _scalar(obj: Any) -> Any:
    if obj is None or isinstance(obj, str):
        return obj
    if isinstance(obj, (bool, np.bool_)):
        return bool(obj)
    if isinstance(obj, (int, np.integer)):
        return int(obj)
    if isinstance(obj, (complex, np.complexfloating)):
        return {"re": _finite(obj.real), "im": _finite(obj.imag)}
    if isinstance(obj, (datetime.date, datetime.time)):
        # ISO 8601 (``T`` between date and time), as the catalog's timestamps are stored.
        return obj.isoformat()
    try:
        return _finite(float(obj))
    except (TypeError, ValueError):
        return str(obj)


def _finite(value: float) -> float | None:
    value = float(value)
    return value if math.isfinite(value) else None


def dumps(obj: Any, *, max_array: int | None = None, **kwargs: Any) -> str:
    """:func:`to_jsonable` then :func:`json.dumps` (``allow_nan=False``; ``kwargs`` passed on)."""
    kwargs.setdefault("ensure_ascii", False)
    return json.dumps(to_jsonable(obj, max_array=max_array), allow_nan=False, **kwargs)
