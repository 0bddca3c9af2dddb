"""Comfort figures: the total value per lap against the Annex C bands, and the segment grid.

The Annex C bands (ISO 2631-1:1997 Annex C, public transport) overlap by design -- "fairly
uncomfortable" is 0.5 to 1 m/s², "uncomfortable" 0.8 to 1.6 m/s² -- so they are drawn as a
ladder of ranges beside the bars, each band its own column, the overlaps visible, with the
names in a legend (never on top of a bar's value). The edges are ``analysis.iso2631``'s
``COMFORT_BANDS``, the one table of them.
"""

from __future__ import annotations

import math

from analysis.iso2631 import COMFORT_BANDS
from tuktuk_tui.bundle.figures import (COLUMN_IN, DOUBLE_COLUMN_IN, SPEED_COLOURS, finite,
                                       new_figure, plain_label)
from tuktuk_tui.bundle.tables import value_of

__all__ = ["comfort_figure", "segments_figure", "band_label", "route_order", "BAND_COLOURS"]

#: Light to dark, green to red: the order of the bands, readable in greyscale too.
BAND_COLOURS = ("#cfe8cf", "#e3eeb0", "#f8e08e", "#f6b878", "#ee8a6a", "#d9534f")

_NO_DATA_HATCH = "////"


def band_label(name: str, lo: float | None, hi: float | None) -> str:
    """'fairly uncomfortable 0.5–1' from an Annex C band (edges in m/s²)."""
    if lo is None:
        return f"{name} < {hi:g}"
    if hi is None:
        return f"{name} > {lo:g}"
    return f"{name} {lo:g}–{hi:g}"


def _lap_value(row) -> float:
    """a_v when valid, else the vertical a_w (the figure's label says which)."""
    if row.a_v.valid:
        return value_of(row.a_v)
    z = row.axis("z")
    return value_of(z.a_w) if z else math.nan


def comfort_figure(report):
    """Bars of a_v per lap coloured by speed, beside the overlapping Annex C bands."""
    laps = report.comfort.laps()
    if not laps:
        return None
    from matplotlib.patches import Patch, Rectangle

    values = [_lap_value(r) for r in laps]
    top = max(finite(values) + [0.4]) * 1.3
    fig = new_figure(COLUMN_IN, 4.3, left=0.16, right=0.98, top=0.95, bottom=0.36)
    grid = fig.add_gridspec(1, 2, width_ratios=(max(len(laps), 3), 2.2), wspace=0.06)
    ax, ladder = fig.add_subplot(grid[0]), fig.add_subplot(grid[1])
    speeds = sorted({r.speed_kmh for r in laps})
    colour = {s: SPEED_COLOURS[i % len(SPEED_COLOURS)] for i, s in enumerate(speeds)}
    x = range(len(laps))
    ax.bar(x, [v if math.isfinite(v) else 0 for v in values], 0.7,
           color=[colour[r.speed_kmh] for r in laps], zorder=2)
    for xi, v in zip(x, values):
        if math.isfinite(v):  # upright above the bar: never wider than the bar, never on a band
            ax.text(xi, v + 0.015 * top, f"{v:.3f}", ha="center", va="bottom", rotation=90,
                    fontsize=6.5, zorder=3)
    ax.set_xticks(list(x), [f"L{r.lap_id}\nr{r.run}" for r in laps], fontsize=6.5)
    ax.set_xlim(-0.6, len(laps) - 0.4)
    ax.set_ylim(0, top)
    ax.set_xlabel("lap, run")
    valid = all(r.a_v.valid for r in laps)
    ax.set_ylabel("total value a_v (m/s²)" if valid else "a_wz (m/s²; a_v not valid)")
    ax.grid(True, axis="y", lw=0.3, zorder=0)
    for i, (name, lo, hi) in enumerate(COMFORT_BANDS):
        lo_y, hi_y = lo or 0.0, top if hi is None else min(hi, top)
        if lo_y < top:
            ladder.add_patch(Rectangle((i + 0.1, lo_y), 0.8, hi_y - lo_y, color=BAND_COLOURS[i],
                                       ec="0.35", lw=0.4))
    ladder.set_xlim(0, len(COMFORT_BANDS))
    ladder.set_ylim(0, top)
    ladder.set_xticks([])
    ladder.tick_params(axis="y", labelleft=False)
    ladder.set_xlabel("Annex C")
    speed_handles = [Patch(color=colour[s], label=f"{s:g} km/h") for s in speeds]
    band_handles = [Patch(fc=BAND_COLOURS[i], ec="0.35", lw=0.4, label=band_label(*b))
                    for i, b in enumerate(COMFORT_BANDS)]
    fig.legend(handles=speed_handles, loc="lower left", bbox_to_anchor=(0.01, 0.0),
               title="bars: speed", frameon=False, title_fontsize=6.5)
    fig.legend(handles=band_handles, loc="lower right", bbox_to_anchor=(0.99, 0.0),
               title="ISO 2631-1 Annex C (m/s²)", frameon=False, title_fontsize=6.5)
    ax.set_title("Seat comfort per lap (ISO 2631-1)")
    return fig


def route_order(laps_segments) -> list[str]:
    """Segment names in the order the route meets them, merged over the laps.

    ``laps_segments`` is one sequence of names per lap, each in mark order. A name missing in
    the first lap goes after the name before it in the lap that has it, not to the end.

    Examples
    --------
    >>> route_order([["straight 1", "right curve 1", "straight 2"],
    ...              ["straight 1", "left curve 2", "right curve 1", "straight 2", "straight 3"]])
    ['straight 1', 'left curve 2', 'right curve 1', 'straight 2', 'straight 3']
    """
    order: list[str] = []
    for names in laps_segments:
        previous = None
        for name in names:
            if name not in order:
                order.insert(0 if previous is None else order.index(previous) + 1, name)
            previous = name
    return order


def _segment_grid(report):
    """(laps, names in route order, grid of values with NaN for no data, use_av)."""
    import numpy as np

    segs = [r for r in report.comfort.rows if r.scope == "segment"]
    laps = report.comfort.laps()
    per_lap = [[r.segment for r in sorted((s for s in segs if s.lap_id == lap.lap_id),
                                          key=lambda s: s.trace.t_start)] for lap in laps]
    names = route_order(per_lap)
    use_av = all(r.a_v.valid for r in segs)
    grid = np.full((len(laps), len(names)), np.nan)
    row_of = {lap.lap_id: i for i, lap in enumerate(laps)}
    for r in segs:
        if r.lap_id in row_of:
            z = r.axis("z")
            v = value_of(r.a_v) if use_av else (value_of(z.a_w) if z else math.nan)
            grid[row_of[r.lap_id], names.index(r.segment)] = v
    return laps, names, grid, use_av


def segments_figure(report):
    """a_v (or a_wz) of every segment of every lap: which stretch of road is worst.

    Columns in route order; a segment a lap has no value for is hatched and says "no data"
    (white would read as the lowest value).
    """
    if not [r for r in report.comfort.rows if r.scope == "segment"] or not report.comfort.laps():
        return None
    import numpy as np
    from matplotlib.patches import Patch, Rectangle

    laps, names, grid, use_av = _segment_grid(report)
    longest = max(len(n) for n in names)
    width = min(DOUBLE_COLUMN_IN, max(COLUMN_IN, 1.5 + 0.42 * len(names)))
    name_in = 0.05 * min(longest, 28) * 0.71 + 0.45  # rotated 45°: the labels' height
    height = 0.9 + 0.26 * len(laps) + name_in
    fig = new_figure(width, height, left=1.15 / width, right=1 - 0.95 / width,
                     bottom=name_in / height, top=1 - 0.3 / height)
    ax = fig.add_subplot()
    masked = np.ma.masked_invalid(grid)
    im = ax.imshow(masked, aspect="auto", cmap="YlOrRd", interpolation="nearest")
    lo, hi = (float(np.nanmin(grid)), float(np.nanmax(grid))) if np.isfinite(grid).any() else (0, 1)
    cell_in = (width - 1.95) / max(len(names), 1)  # inches: does "no data" fit on one line
    for (i, j), v in np.ndenumerate(grid):
        if math.isfinite(v):
            dark = hi > lo and (v - lo) / (hi - lo) > 0.6
            ax.text(j, i, f"{v:.2f}", ha="center", va="center", fontsize=6.5,
                    color="white" if dark else "black")
        else:
            ax.add_patch(Rectangle((j - 0.5, i - 0.5), 1, 1, fc="white", ec="0.55", lw=0.3,
                                   hatch=_NO_DATA_HATCH))
            ax.text(j, i, "no data" if cell_in >= 0.42 else "no\ndata", ha="center",
                    va="center", fontsize=6, color="0.2", linespacing=1.0,
                    bbox={"fc": "white", "ec": "none", "pad": 0.4})
    shown = [plain_label(n) for n in names]
    ax.set_xticks(range(len(names)), [n if len(n) <= 28 else n[:27] + "…" for n in shown],
                  rotation=45, ha="right", rotation_mode="anchor", fontsize=6.5)
    ax.set_yticks(range(len(laps)), [f"L{r.lap_id} {r.speed_kmh:g} km/h r{r.run}" for r in laps],
                  fontsize=6.5)
    ax.set_xlabel("segment, in route order")
    ax.set_ylabel("lap, speed, run")
    label = "a_v (m/s²)" if use_av else "a_wz (m/s²)"
    fig.colorbar(im, ax=ax, pad=0.02, fraction=0.05, label=label)
    if not np.isfinite(grid).all():
        ax.legend(handles=[Patch(fc="white", ec="0.55", hatch=_NO_DATA_HATCH, label="no data")],
                  loc="lower left", bbox_to_anchor=(1.0, 1.0), frameon=False, borderaxespad=0.1)
    ax.set_title(f"Comfort per segment and lap, {label.split()[0]}", loc="left")
    return fig
