"""Live acceleration traces of the seat (sprung) and differential (unsprung) sensors."""

from __future__ import annotations

import numpy as np
from textual.reactive import reactive
from textual_plotext import PlotextPlot

__all__ = ["TracePlot", "downsample_minmax", "AXIS_NAMES"]

AXIS_NAMES = ("x", "y", "z")


def downsample_minmax(t: np.ndarray, y: np.ndarray, columns: int) -> tuple[np.ndarray, np.ndarray]:
    """Reduce a trace to about ``2 × columns`` points keeping each column's min and max.

    A terminal column can show one vertical extent; plotting every sample would hand thousands
    of points to plotext per redraw (STYLE.md anti-pattern) while a plain stride would hide the
    peaks that matter for comfort.
    """
    n = t.size
    columns = max(1, int(columns))
    if n <= 2 * columns:
        return t, y
    usable = (n // columns) * columns
    tb = t[n - usable:].reshape(columns, -1)
    yb = y[n - usable:].reshape(columns, -1)
    lo, hi = yb.min(axis=1), yb.max(axis=1)
    ts = np.repeat(tb[:, 0], 2)
    ys = np.empty(2 * columns)
    ys[0::2], ys[1::2] = lo, hi
    return ts, ys


class TracePlot(PlotextPlot):
    """Seat and differential acceleration (m/s², gravity removed on z) over the last seconds.

    The owning screen calls :meth:`show` from its redraw timer (4–10 Hz); the widget never
    subscribes to samples itself.
    """

    axis: reactive[int] = reactive(2)
    """Which axis to draw: 0 = x, 1 = y, 2 = z (vertical, the default; x/y one key away)."""

    last_t: float | None = None
    """Device time of the newest sample drawn (what "frozen" keeps still)."""

    def show(self, t: np.ndarray, seat: np.ndarray, diff: np.ndarray) -> None:
        """Redraw from a buffer snapshot: ``t`` (n,) s, ``seat``/``diff`` (n, 3) m/s²."""
        plt = self.plt
        plt.clear_data()
        axis = self.axis
        self.last_t = float(t[-1]) if t.size else None
        name = AXIS_NAMES[axis]
        plt.title(f"seat / differential {name} (m/s²)")
        if t.size >= 2:
            columns = max(10, self.size.width - 8)
            t_rel = t - t[-1]
            offset = 9.80665 if axis == 2 else 0.0  # sensors mounted z up: +1 g at rest
            ts, ys = downsample_minmax(t_rel, seat[:, axis] - offset, columns)
            td, yd = downsample_minmax(t_rel, diff[:, axis] - offset, columns)
            # "hd" (2×2 per cell) builds in half the time of braille (2×4): the trace is
            # redrawn on every tick, and its cost is most of the event loop's (bench_app.py)
            plt.plot(td.tolist(), yd.tolist(), color="orange", label="diff", marker="hd")
            plt.plot(ts.tolist(), ys.tolist(), color="cyan", label="seat", marker="hd")
            plt.xlim(float(t_rel[0]), 0.0)
        plt.xlabel("s")
        self.refresh()

    def watch_axis(self, _axis: int) -> None:
        """An axis change is drawn on the next tick."""
        self.refresh()
