"""Clipped samples inside a lap or segment, from the recording's one preparation.

:func:`analysis.preparation.prepare` finds clipping once for the whole recording (flat tops at
an axis's extreme, samples at a common full scale, or at the sensor's given range) and keeps
where each sensor's clipped samples lie (:class:`analysis.preparation.ClippedSamples`). A lap's
a_w, MTVV, VDV, crest factor and peaks are lower bounds when the lap holds any of them: the
signal went further than the sensor could record. :func:`clipping_in` counts them per sensor
for one stretch of time, so that every lap table can mark its clipped laps.

Examples
--------
>>> import numpy as np
>>> from analysis.preparation import ClippedSamples
>>> seat = ClippedSamples("seat", np.array([10.0, 10.004, 10.008]), np.full(3, 0.004))
>>> [(c.sensor, c.n_samples, round(100 * c.share, 2)) for c in clipping_in({"seat": seat},
...                                                                        8.0, 12.0, 4.0)]
[('seat', 3, 0.3)]
>>> clipping_in({"seat": seat}, 0.0, 8.0, 8.0)
()
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Mapping

__all__ = ["StretchClipping", "clipping_in", "clipping_text", "clipping_consequence"]


@dataclass(frozen=True)
class StretchClipping:
    """One sensor's clipped samples inside a lap or segment.

    n_samples : samples with a clipped value on any axis; time_s : the time they stand for;
    share : ``time_s`` over the stretch's evaluated time (0-1). The stretch's a_w, MTVV, VDV,
    crest factor and peaks of this sensor are lower bounds.
    """

    sensor: str
    n_samples: int
    time_s: float
    share: float


def clipping_in(clipped: Mapping, t_start: float, t_end: float,
                duration_s: float) -> tuple[StretchClipping, ...]:
    """Per sensor, the clipped samples with ``t_start <= t < t_end`` (sensors with none left out).

    Parameters
    ----------
    clipped : mapping
        Sensor name → :class:`analysis.preparation.ClippedSamples`
        (:attr:`analysis.preparation.PreparedRecord.clipped`).
    t_start, t_end : float
        The stretch, in the time base of the recorded rows (a lap's manifest times).
    duration_s : float
        The stretch's evaluated time, the denominator of ``share``.
    """
    out = []
    for name, c in clipped.items():
        n, time_s = c.within(t_start, t_end)
        if n:
            share = min(1.0, time_s / duration_s) if duration_s > 0 else 1.0
            out.append(StretchClipping(str(name), n, time_s, share))
    return tuple(out)


def clipping_text(clipping) -> str:
    """"seat 48 samples (3.9 % of the time)" for each sensor, joined; "" when none.

    Examples
    --------
    >>> clipping_text((StretchClipping("seat", 48, 0.192, 0.0394),))
    'seat 48 samples (3.9 % of the time)'
    """
    return "; ".join(f"{c.sensor} {c.n_samples} sample{'s' if c.n_samples != 1 else ''} "
                     f"({_percent(c.share)} of the time)" for c in clipping)


def clipping_consequence(clipping) -> str:
    """Which figures the clipped sensors make lower bounds, in words ("" when none).

    The seat (or a single sensor, the evaluation position) gives the comfort figures; the
    differential gives the wheel mode and, with the seat, the transmissibility.

    Examples
    --------
    >>> clipping_consequence((StretchClipping("diff", 3, 0.012, 0.001),))
    "the differential's wheel-mode peak and the transmissibility are distorted"
    """
    names = {c.sensor for c in clipping}
    out = []
    if names - {"diff"}:
        out.append(f"the {' and '.join(sorted(names - {'diff'}))} figures (a_w, MTVV, VDV, a_v, "
                   "crest factor, peak) are lower bounds")
    if "diff" in names:
        out.append("the differential's wheel-mode peak and the transmissibility are distorted")
    return "; ".join(out)


def _percent(share: float) -> str:
    """A share as a percentage, two decimals under 0.1 % (one sample of a lap is not 0.0 %)."""
    return f"{100 * share:.1f} %" if share >= 0.001 else f"{100 * share:.2f} %"
