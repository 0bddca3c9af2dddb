"""Faults the virtual tuk-tuk's stream can suffer: windows of dropouts and link losses.

Examples
--------
>>> parse_faults(["2@5/20"], "--dropout")
(Fault(duration_s=2.0, start_s=5.0, period_s=20.0),)
"""

from __future__ import annotations

import re
from dataclasses import dataclass
from typing import Sequence

import numpy as np

from tuktuk_tui.errors import InputError

__all__ = ["Fault", "parse_faults"]


@dataclass(frozen=True)
class Fault:
    """A window of trouble: ``duration_s`` from ``start_s`` (stream time), every ``period_s``."""

    duration_s: float
    start_s: float
    period_s: float | None = None

    def active(self, t: np.ndarray) -> np.ndarray:
        """Mask of stream times inside the window(s)."""
        # Whole microseconds, so that window edges do not depend on float rounding.
        t = np.rint(np.asarray(t, dtype=float) * 1e6).astype(np.int64)
        start, dur = round(self.start_s * 1e6), round(self.duration_s * 1e6)
        since = t - start
        if self.period_s:
            return (since >= 0) & (np.mod(since, round(self.period_s * 1e6)) < dur)
        return (since >= 0) & (since < dur)


_FAULT_RE = re.compile(r"^\s*([\d.]+)\s*(?:@\s*([\d.]+))?\s*(?:/\s*([\d.]+))?\s*$")


def parse_faults(specs: Sequence[str] | None, what: str) -> tuple[Fault, ...]:
    """Parse ``DUR[@START][/PERIOD]`` strings (seconds): ``2@10`` = 2 s from t = 10 s once;
    ``1/30`` = 1 s every 30 s (first at 30 s); ``2@5/20`` = 2 s at 5, 25, 45 s ..."""
    out = []
    for spec in specs or ():
        m = _FAULT_RE.match(str(spec))
        if not m:
            raise InputError(f"{what} {spec!r}: write DUR[@START][/PERIOD] in seconds, "
                             "e.g. 2@10 or 1/30")
        dur, start, period = float(m.group(1)), m.group(2), m.group(3)
        period_s = float(period) if period else None
        start_s = float(start) if start else (period_s if period_s else 5.0)
        if dur <= 0 or (period_s is not None and period_s <= dur):
            raise InputError(f"{what} {spec!r}: the duration must be positive and shorter than "
                             "the period")
        out.append(Fault(dur, start_s, period_s))
    return tuple(out)
