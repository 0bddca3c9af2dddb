"""Live acceleration traces of the seat (sprung) and differential (unsprung) sensors.

Two stacked panels, the seat above the differential, each on its own y scale: the seat moves
about ±1 m/s² around 1 g while the wheel shakes the differential by ±10 m/s² and more, and on
one shared scale the seat was a flat band two half-blocks high. Each panel labels its sensor
and its scale (tick values in m/s²) in the left column; the scale snaps to round values,
grows at once when a peak needs room and shrinks only slowly after it has scrolled away
(:class:`HeldScale`), so the axis does not jump on every redraw.

Drawn by the widget itself, not by plotext: a trace redrawn 5 times a second needs only each
column's min/max envelope in half-block cells, and building it with numpy and one Rich
``Text`` takes a fraction of a millisecond, where a plotext build plus ``Text.from_ansi`` took
4 ms alone and 8–40 ms on a loaded machine, most of the event loop's work (bench/bench_app.py).
"""

from __future__ import annotations

import math

import numpy as np
from rich.text import Text
from textual.reactive import reactive
from textual.widget import Widget

__all__ = ["TracePlot", "HeldScale", "nice_limits", "downsample_minmax", "envelope",
           "AXIS_NAMES"]

AXIS_NAMES = ("x", "y", "z")
_LABEL_W = 6  # "-12.5┤": five characters of y value and the axis
_G0 = 9.80665
MIN_SPAN = 0.5
"""Smallest y range of a panel (m/s²): a seat at rest shows its ±0.1 m/s² sensor noise as
noise (a third of the panel), not magnified into a ride."""
SHRINK_TAU_S = 2.5
"""Time constant (s of device time) with which a scale's held range relaxes to the data
after a peak has left the window."""
SHRINK_RATIO = 0.8
"""A scale shrinks only to a range at most this fraction of the one shown: no one-step
back-and-forth of the limits as the held range passes a round value."""


def _nice_step(x: float) -> float:
    """The smallest of 1, 2, 5 × 10^k that is at least ``x`` (> 0)."""
    power = 10.0 ** math.floor(math.log10(x))
    for m in (1.0, 2.0, 5.0, 10.0):
        if m * power >= x * (1 - 1e-9):
            return m * power
    return 10.0 * power


def nice_limits(lo: float, hi: float, *, min_span: float = MIN_SPAN) -> tuple[float, float]:
    """Round y limits around ``[lo, hi]``: multiples of a 1-2-5 grid of about an eighth of the
    range, so the limits and their midpoint print as short round numbers and the data fills at
    least two thirds of the height (the grid is at most a quarter of the range).

    A range narrower than ``min_span`` is widened about its centre.

    Examples
    --------
    >>> nice_limits(-1.1, 1.1)
    (-1.5, 1.5)
    >>> nice_limits(-7.3, 8.2)
    (-8.0, 10.0)
    >>> nice_limits(0.01, 0.02)
    (-0.3, 0.3)
    """
    if hi - lo < min_span:
        centre = (lo + hi) / 2
        lo, hi = centre - min_span / 2, centre + min_span / 2
    grid = _nice_step((hi - lo) / 8)
    # a small tolerance: a limit that is a grid value up to rounding stays that value
    low = math.floor(lo / grid + 1e-9) * grid
    high = math.ceil(hi / grid - 1e-9) * grid
    return round(low, 9) + 0.0, round(high, 9) + 0.0


class HeldScale:
    """The y limits of one panel: grow at once, shrink slowly, always round.

    :meth:`update` takes the data range of each redraw and the device time of its newest
    sample. The held range takes any data outside it at once and otherwise relaxes towards the
    data with :data:`SHRINK_TAU_S`; the limits shown are :func:`nice_limits` of the held range,
    changed when data falls outside them or when the new limits are at most
    :data:`SHRINK_RATIO` of the old range (a real shrink, not a wobble around a round value).
    Device time, not wall time: a frozen or paused screen does not shrink, and tests are exact.
    """

    def __init__(self) -> None:
        self.limits: tuple[float, float] | None = None
        """(bottom, top) m/s² drawn, ``None`` before the first data."""
        self._held: tuple[float, float] | None = None
        self._t: float | None = None

    def reset(self) -> None:
        """Forget the history (another axis, another signal)."""
        self.limits = self._held = self._t = None

    def update(self, lo: float, hi: float, t: float) -> tuple[float, float]:
        """Take a redraw's data range ``[lo, hi]`` at device time ``t``; return the limits."""
        held = self._held
        if held is None or self._t is None or not t >= self._t:
            # first data, or the device clock went back (a new connection): start afresh
            self.limits = None
            held = (lo, hi)
        else:
            # at most a second per step: a link gap is not a reason to forget a peak at once
            k = 1.0 - math.exp(-min(t - self._t, 1.0) / SHRINK_TAU_S)
            held_lo, held_hi = held
            held = (lo if lo < held_lo else held_lo + (lo - held_lo) * k,
                    hi if hi > held_hi else held_hi + (hi - held_hi) * k)
        self._held, self._t = held, t
        target = nice_limits(*held)
        shown = self.limits
        if (shown is None or lo < shown[0] or hi > shown[1]
                or target[1] - target[0] <= SHRINK_RATIO * (shown[1] - shown[0])):
            self.limits = target
        return self.limits


def _tick_label(value: float) -> str:
    """A y value in at most five characters: ``1.5``, ``-0.25``, ``10``, ``0``."""
    text = f"{round(value, 6):g}"
    if text == "-0":
        text = "0"
    if len(text) > 5:  # only a far-off offset with a fine grid: one digit less, still close
        text = f"{value:.{max(0, 5 - len(f'{value:.0f}') - 1)}f}"
    return text


def _panel_rows(plot_rows: int) -> tuple[int, int, int]:
    """Rows of the seat panel, of the gap between the panels, of the differential panel.

    The seat (what comfort is judged on) gets the odd row; a blank row separates the panels
    once each keeps six rows without it.
    """
    gap = 1 if plot_rows >= 13 else 0
    usable = max(0, plot_rows - gap)
    seat = (usable + 1) // 2
    return seat, gap, usable - seat


def downsample_minmax(t: np.ndarray, y: np.ndarray, columns: int) -> tuple[np.ndarray, np.ndarray]:
    """Reduce a trace to about ``2 × columns`` points keeping each column's min and max.

    A terminal column can show one vertical extent; plotting every sample would hand thousands
    of points to a plotter per redraw (slow, and no more visible) while a plain stride would hide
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
    subscribes to samples itself. The seat's panel is drawn above the differential's, each
    with its own :class:`HeldScale` and its tick values and name in the left column; each
    column is one time bin and shows the bin's min–max extent in half-block cells.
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

    def __init__(self, *, name: str | None = None, id: str | None = None,
                 classes: str | None = None, disabled: bool = False) -> None:
        super().__init__(name=name, id=id, classes=classes, disabled=disabled)
        self.seat_scale = HeldScale()
        """The seat panel's y limits (sprung mass)."""
        self.diff_scale = HeldScale()
        """The differential panel's y limits (unsprung mass)."""

    def show(self, t: np.ndarray, seat: np.ndarray, diff: np.ndarray) -> None:
        """Redraw from a buffer snapshot: ``t`` (n,) s, ``seat``/``diff`` (n, 3) m/s²."""
        self.last_t = float(t[-1]) if t.size else None
        axis = self.axis
        offset = _G0 if axis == 2 else 0.0  # sensors mounted z up: +1 g at rest
        self._t = t - t[-1] if t.size else t
        self._seat = seat[:, axis] - offset if t.size else None
        self._diff = diff[:, axis] - offset if t.size else None
        if t.size:
            # the scales move once per new snapshot (device time), not per render: a resize
            # or a second render of the same data draws the same axis
            for scale, trace in ((self.seat_scale, self._seat), (self.diff_scale, self._diff)):
                lo, hi = float(np.nanmin(trace)), float(np.nanmax(trace))
                if math.isfinite(lo) and math.isfinite(hi):
                    scale.update(lo, hi, self.last_t)
        self.refresh()

    def watch_axis(self, _axis: int) -> None:
        """Another axis is another signal: its scales start afresh on the next tick."""
        self.seat_scale.reset()
        self.diff_scale.reset()
        self.refresh()

    def render(self) -> Text:
        """Title with the legend, the seat and differential panels, the time axis."""
        width, height = self.content_size.width, self.content_size.height
        colours = self.app.theme_variables
        seat_style = colours.get("primary", "cyan")
        diff_style = colours.get("accent", "yellow")
        text = Text(no_wrap=True, overflow="crop")
        gravity = " (−1 g)" if self.axis == 2 else ""
        title = Text.assemble(f"{AXIS_NAMES[self.axis]} m/s²{gravity}  ",
                              ("■ seat", seat_style), "  ", ("■ diff", diff_style))
        text.append_text(Text(" " * max(0, (width - title.cell_len) // 2)))
        text.append_text(title)
        plot_rows = height - 2
        columns = width - _LABEL_W
        if plot_rows < 2 or columns < 4:
            return text
        seat_rows, gap, diff_rows = _panel_rows(plot_rows)
        t = self._t
        waiting = t is None or t.size < 2 or self.seat_scale.limits is None
        panels = [("seat", seat_rows, seat_style, self._seat, self.seat_scale.limits),
                  ("diff", diff_rows, diff_style, self._diff, self.diff_scale.limits)]
        for number, (name, rows, style, trace, limits) in enumerate(panels):
            if number == 1 and gap:
                text.append("\n" * gap)
            if waiting:
                for r in range(rows):
                    text.append("\n")
                    text.append(f"{name:>5}" if r == min(1, rows - 1) else " " * 5, style=style)
                    text.append("│", style=style)
                continue
            self._append_panel(text, t, trace, limits, rows, columns, name, style)
        if waiting:
            text.append("\n" + " " * _LABEL_W + "waiting for samples…")
            return text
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

    @staticmethod
    def _append_panel(text: Text, t: np.ndarray, trace: np.ndarray, limits: tuple[float, float],
                      rows: int, columns: int, name: str, style: str) -> None:
        """One sensor's rows: tick values and name in the label column, the envelope."""
        lo, hi = limits
        bottom, top = envelope(t, trace, columns)
        levels = 2 * rows  # two half-block levels per row
        scale = levels / (hi - lo)
        k0 = np.clip(np.nan_to_num(np.floor((bottom - lo) * scale), nan=levels), 0, levels - 1)
        k1 = np.clip(np.nan_to_num(np.floor((top - lo) * scale), nan=-1), -1, levels - 1)
        k = np.arange(levels)[:, None]
        filled = (k >= k0[None, :]) & (k <= k1[None, :])
        # (rows, columns) codes, row 0 at the bottom: bit 0 lower half, bit 1 upper half filled
        cells = filled[0::2].astype(np.int8) | (filled[1::2].astype(np.int8) << 1)
        glyphs = (" ", "▄", "▀", "█")
        # Tick values on the rows whose edge they are: the top edge of the top row, the bottom
        # edge of the bottom row, the midpoint at the centre of an odd panel (the lower edge
        # of the upper middle row of an even one), shown from five rows on.
        ticks = {0: hi, rows - 1: lo} if rows >= 2 else {}  # one row: its name, no scale
        if rows >= 5:
            ticks[rows // 2 if rows % 2 else rows // 2 - 1] = (hi + lo) / 2
        name_row = 1 if rows >= 3 else (0 if rows == 1 else None)
        for r in range(rows):  # r counts from the top
            text.append("\n")
            # the axis line in the sensor's colour: where one panel ends and the next begins
            if r in ticks:
                text.append(f"{_tick_label(ticks[r]):>5}")
                text.append("┤", style=style)
            elif r == name_row:
                text.append(f"{name:>5}", style=f"bold {style}")
                text.append("│", style=style)
            else:
                text.append("     ")
                text.append("│", style=style)
            kind = cells[rows - 1 - r]
            # one append per run of one glyph: a few dozen segments per row, not one per cell
            start = 0
            for stop in [*(np.flatnonzero(np.diff(kind)) + 1).tolist(), columns]:
                text.append(glyphs[int(kind[start])] * (stop - start),
                            style=style if kind[start] else "")
                start = stop
