"""The route the virtual tuk-tuk drives: the campus loop's stretches, curvature and grade.

Examples
--------
>>> route = campus_route(700.0)
>>> round(sum(f.length_m for f in route), 6)
700.0
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Sequence

import numpy as np

from tuktuk_tui.errors import InputError

__all__ = ["RouteFeature", "campus_route", "ramped"]


@dataclass(frozen=True)
class RouteFeature:
    """One stretch of the loop: where it starts, how long, its curvature and grade."""

    name: str
    start_m: float
    length_m: float
    curvature: float  # 1/m, positive = left
    grade: float  # rise over run, positive = uphill


def campus_route(length_m: float = 700.0, segments: Sequence[str] | None = None
                 ) -> tuple[RouteFeature, ...]:
    """The paper's campus loop laid out along ``length_m`` (section III.C).

    Segment names come from :data:`tuktuk_tui.fieldtest.route.CAMPUS_LOOP` (4 left curves, 1 right
    curve, 3 uphill turns, straights between them). The geometry is assumed, since the paper
    gives none: curves 25 m long (left R = 40 m, right R = 35 m), uphill turns 40 m at 6 %
    grade turning left at R = 50 m, the straights share the rest.
    """
    if segments is None:
        from tuktuk_tui.fieldtest.route import CAMPUS_LOOP

        segments = CAMPUS_LOOP
    shape = {"left curve": (25.0, 1 / 40, 0.0), "right curve": (25.0, -1 / 35, 0.0),
             "uphill turn": (40.0, 1 / 50, 0.06)}
    specs = []
    for name in segments:
        kind = next((k for k in shape if name.startswith(k)), "straight")
        specs.append((name, *shape.get(kind, (None, 0.0, 0.0))))
    fixed = sum(s[1] for s in specs if s[1] is not None)
    n_free = sum(1 for s in specs if s[1] is None)
    free = (length_m - fixed) / max(1, n_free)
    if free <= 5:
        raise InputError(f"a {length_m:g} m route is too short for its {len(specs)} segments")
    out, x = [], 0.0
    for name, length, curvature, grade in specs:
        length = free if length is None else length
        out.append(RouteFeature(name, x, length, curvature, grade))
        x += length
    return tuple(out)


def ramped(route: Sequence[RouteFeature], attr: str, ramp_m: float = 5.0
            ) -> tuple[np.ndarray, np.ndarray]:
    """Piecewise-linear table of a route property with ``ramp_m`` transitions (clothoids)."""
    xs, ys = [], []
    for f in route:
        v = getattr(f, attr)
        half = min(ramp_m / 2, f.length_m / 4)
        xs += [f.start_m + half, f.start_m + f.length_m - half]
        ys += [v, v]
    return np.array(xs), np.array(ys)
