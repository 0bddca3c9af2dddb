"""Live acceleration traces of the seat (sprung) and differential (unsprung) sensors.

Drawn by the widget itself, not by plotext: a trace redrawn 5 times a second needs only each
column's min/max envelope in half-block cells, and building it with numpy and one Rich
``Text`` takes a fraction of a millisecond, where a plotext build plus ``Text.from_ansi`` took
4 ms alone and 8–40 ms on a loaded machine, most of the event loop's work (bench/bench_app.py).
"""

from __future__ import annotations

import numpy as np
from rich.text import Text
from textual.reactive import reactive
from textual.widget import Widget

__all__ = ["TracePlot", "downsample_minmax", "envelope", "AXIS_NAMES"]

AXIS_NAMES = ("x", "y", "z")
_LABEL_W = 6  # "-15.3┤": five characters of y value and the axis
_G0 = 9.80665


def downsample_minmax(t: np.ndarray, y: np.ndarray, columns: int) -> tuple[np.ndarray, np.ndarray]:
    """Reduce a trace to about ``2 × columns`` points keeping each column's min and max.

    A terminal column can show one vertical extent; plotting every sample would hand thousands
    of points to a plotter per redraw (STYLE.md anti-pattern) while a plain stride would hide
    the peaks that matter for comfort.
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


def envelope(t: np.ndarray, y: np.ndarray, columns: int) -> tuple[np.ndarray, np.ndarray]:
    """Min and max of ``y`` in each of ``columns`` equal time bins from ``t[0]`` to ``t[-1]``.

    Empty bins (a gap in the data) are NaN, so a gap stays visible as a gap.

    Examples
    --------
    >>> lo, hi = envelope(np.arange(8.0), np.arange(8.0), 4)
    >>> lo.tolist(), hi.tolist()
    ([0.0, 2.0, 4.0, 6.0], [1.0, 3.0, 5.0, 7.0])
    """
    columns = max(1, int(columns))
    lo = np.full(columns, np.inf)
    hi = np.full(columns, -np.inf)
    if t.size:
        span = float(t[-1] - t[0])
        if span > 0:
            idx = ((t - t[0]) * (columns / span)).astype(np.int64)
        else:
            idx = np.zeros(t.size, np.int64)
        np.clip(idx, 0, columns - 1, out=idx)
        np.minimum.at(lo, idx, y)
        np.maximum.at(hi, idx, y)
    empty = ~np.isfinite(lo)
    lo[empty] = hi[empty] = np.nan
    return lo, hi


class TracePlot(Widget):
    """Seat and differential acceleration (m/s², gravity removed on z) over the last seconds.

    The owning screen calls :meth:`show` from its redraw timer (4–10 Hz); the widget never
    subscribes to samples itself. Each column is one time bin and shows the bin's min–max
    extent in half-block cells; where both traces share a cell the seat (what comfort is
    judged on) is drawn.
    """

    DEFAULT_CSS = """
    TracePlot { height: 100%; }
    """
    """Fills the cell the layout gives it."""

    axis: reactive[int] = reactive(2)
    """Which axis to draw: 0 = x, 1 = y, 2 = z (vertical, the default; x/y one key away)."""

    last_t: float | None = None
    """Device time of the newest sample drawn (what "frozen" keeps still)."""

    _t: np.ndarray | None = None
    _seat: np.ndarray | None = None
    _diff: np.ndarray | None = None

    def show(self, t: np.ndarray, seat: np.ndarray, diff: np.ndarray) -> None:
        """Redraw from a buffer snapshot: ``t`` (n,) s, ``seat``/``diff`` (n, 3) m/s²."""
        self.last_t = float(t[-1]) if t.size else None
        axis = self.axis
        offset = _G0 if axis == 2 else 0.0  # sensors mounted z up: +1 g at rest
        self._t = t - t[-1] if t.size else t
        self._seat = seat[:, axis] - offset if t.size else None
        self._diff = diff[:, axis] - offset if t.size else None
        self.refresh()

    def watch_axis(self, _axis: int) -> None:
        """An axis change is drawn on the next tick."""
        self.refresh()

    def render(self) -> Text:
        """Title with the legend, the plot rows with a y scale, the time axis."""
        width, height = self.content_size.width, self.content_size.height
        colours = self.app.theme_variables
        seat_style = colours.get("primary", "cyan")
        diff_style = colours.get("accent", "yellow")
        text = Text(no_wrap=True, overflow="crop")
        title = Text.assemble(f"{AXIS_NAMES[self.axis]} m/s²  ", ("■ seat", seat_style), "  ",
                              ("■ diff", diff_style))
        text.append_text(Text(" " * max(0, (width - title.cell_len) // 2)))
        text.append_text(title)
        rows = height - 2
        columns = width - _LABEL_W
        if rows < 1 or columns < 4:
            return text
        t = self._t
        if t is None or t.size < 2:
            for _ in range(rows):
                text.append("\n" + " " * (_LABEL_W - 1) + "│")
            text.append("\n" + " " * _LABEL_W + "waiting for samples…")
            return text
        seat_lo, seat_hi = envelope(t, self._seat, columns)
        diff_lo, diff_hi = envelope(t, self._diff, columns)
        lo = float(np.nanmin([np.nanmin(seat_lo), np.nanmin(diff_lo)]))
        hi = float(np.nanmax([np.nanmax(seat_hi), np.nanmax(diff_hi)]))
        if not hi - lo > 1e-6:
            lo, hi = lo - 1.0, hi + 1.0
        levels = 2 * rows  # two half-block levels per row

        def cells(bottom: np.ndarray, top: np.ndarray) -> np.ndarray:
            """(rows, columns) codes: bit 0 lower half, bit 1 upper half filled."""
            scale = levels / (hi - lo)
            k0 = np.floor((bottom - lo) * scale)
            k1 = np.floor((top - lo) * scale)
            k0 = np.clip(np.nan_to_num(k0, nan=levels), 0, levels - 1)
            k1 = np.clip(np.nan_to_num(k1, nan=-1), -1, levels - 1)
            k = np.arange(levels)[:, None]
            filled = (k >= k0[None, :]) & (k <= k1[None, :])
            return filled[0::2].astype(np.int8) | (filled[1::2].astype(np.int8) << 1)

        seat_cells, diff_cells = cells(seat_lo, seat_hi), cells(diff_lo, diff_hi)
        # Each half of a cell belongs to the seat if the seat's extent covers it, else to the
        # differential if its extent does: a half block in the upper owner's colour on the
        # lower owner's colour draws both halves exactly.
        upper = np.where(seat_cells & 2, 1, np.where(diff_cells & 2, 2, 0))
        lower = np.where(seat_cells & 1, 1, np.where(diff_cells & 1, 2, 0))
        colour = {1: seat_style, 2: diff_style}
        looks: dict[int, tuple[str, str]] = {0: (" ", "")}
        for u in (0, 1, 2):
            for d in (0, 1, 2):
                if u and u == d:
                    looks[u * 3 + d] = ("█", colour[u])
                elif u and d:
                    looks[u * 3 + d] = ("▀", f"{colour[u]} on {colour[d]}")
                elif u:
                    looks[u * 3 + d] = ("▀", colour[u])
                elif d:
                    looks[u * 3 + d] = ("▄", colour[d])
        ticks = {rows - 1: hi, (rows - 1) // 2: (hi + lo) / 2, 0: lo} if rows > 2 else {
            rows - 1: hi, 0: lo}
        for r in range(rows - 1, -1, -1):  # top row first
            value = ticks.get(r)
            text.append("\n" + (f"{value:5.1f}┤" if value is not None else "     │"))
            kind = upper[r] * 3 + lower[r]
            # one append per run of one look: a few dozen segments per row, not one per cell
            start = 0
            for stop in [*(np.flatnonzero(np.diff(kind)) + 1).tolist(), columns]:
                glyph, style = looks[int(kind[start])]
                text.append(glyph * (stop - start), style=style)
                start = stop
        left = f"{t[0]:.1f} s"
        middle = f"{t[0] / 2:.1f}"
        axis_line = [" "] * width
        for pos, label in ((_LABEL_W, left), (_LABEL_W + columns // 2 - len(middle) // 2, middle),
                           (width - 1, "0")):
            for i, ch in enumerate(label):
                if 0 <= pos + i < width:
                    axis_line[pos + i] = ch
        text.append("\n" + "".join(axis_line))
        return text
