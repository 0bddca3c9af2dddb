"""The live traces: the seat (sprung, ±1 m/s² around 1 g) and the differential (unsprung,
±10 m/s² and more) each on its own y scale, labelled in m/s² per sensor, a scale that does not
jump on every redraw, and the axis key and freeze still working.

On one shared scale the seat was a band two half-blocks high (an eighth of the plot) under the
wheel's ±8 m/s², and the limits followed the exact extremes of the window. The widget is
rendered through Textual's pilot with known data, and the live screen with the replayed bytes.
"""

from __future__ import annotations

import numpy as np
import pytest
from textual.app import App, ComposeResult

from tuktuk_tui.ui.app import TuktukApp
from tuktuk_tui.ui.screens.live import LiveScreen
from tuktuk_tui.ui.widgets.trace_plot import TracePlot, nice_limits

from tests.support.screen import screen_lines

G0 = 9.80665
FS = 250


class _Host(App):
    """Only a trace plot, at the size the live screen gives it."""

    def __init__(self, width: int, height: int) -> None:
        super().__init__()
        self.plot_size = (width, height)

    def compose(self) -> ComposeResult:
        plot = TracePlot()
        plot.styles.width, plot.styles.height = self.plot_size
        yield plot


def _is_number(text: str) -> bool:
    try:
        float(text)
    except ValueError:
        return False
    return True


def _panels(plain: str) -> dict[str, list[str]]:
    """The plot rows of each sensor's panel (label column included), top row first.

    A panel names its sensor in the label column of its second row; blank rows (the gap
    between the panels) are left out.
    """
    rows = plain.split("\n")[1:-1]  # between the title and the time axis
    names = {row[:5].strip(): i for i, row in enumerate(rows)
             if row[:5].strip() in ("seat", "diff")}
    assert set(names) == {"seat", "diff"}, f"each panel names its sensor:\n{plain}"
    seat = rows[names["seat"] - 1:names["diff"] - 1]
    diff = rows[names["diff"] - 1:]
    return {"seat": [r for r in seat if r.strip()], "diff": [r for r in diff if r.strip()]}


def _ticks(panel: list[str]) -> list[float]:
    """The tick values of a panel, top first."""
    return [float(row[:5]) for row in panel if _is_number(row[:5])]


def _extent(panel: list[str]) -> float:
    """Fraction of the panel's half-block levels the trace reaches in some column."""
    levels = []
    for row in panel:
        cells = row[6:]
        levels.append(any(c in "▀█" for c in cells))  # upper half of the row
        levels.append(any(c in "▄█" for c in cells))  # lower half
    return sum(levels) / len(levels)


def _ride(seconds: float, burst_at: float | None = None) -> tuple[np.ndarray, ...]:
    """Body motion ±1 m/s² at 1 Hz on the seat, wheel hop ±8 m/s² at 10 Hz on the
    differential (z, +1 g); optionally a 0.3 s pothole of ±6 m/s² on the seat."""
    t = np.arange(int(seconds * FS)) / FS
    seat = np.zeros((t.size, 3))
    diff = np.zeros((t.size, 3))
    seat[:, 2] = G0 + 1.0 * np.sin(2 * np.pi * 1.0 * t)
    diff[:, 2] = G0 + 8.0 * np.sin(2 * np.pi * 10.0 * t)
    if burst_at is not None:
        hit = (t >= burst_at) & (t < burst_at + 0.3)
        seat[hit, 2] += 5.0 * np.sin(2 * np.pi * 8.0 * t[hit])
    return t, seat, diff


@pytest.mark.parametrize("size", [(50, 9), (90, 17)], ids=["live-at-80x24", "live-at-120x40"])
async def test_each_sensor_has_its_own_labelled_scale_and_the_seat_fills_its_panel(size):
    app = _Host(*size)
    async with app.run_test(size=(size[0] + 4, size[1] + 4)) as pilot:
        plot = app.query_one(TracePlot)
        await pilot.pause()
        t, seat, diff = _ride(10.0)
        plot.show(t, seat, diff)
        text = plot.render()
        lines = text.plain.split("\n")
        assert len(lines) == size[1]
        assert "m/s²" in lines[0] and "seat" in lines[0] and "diff" in lines[0]
        panels = _panels(text.plain)
        seat_ticks, diff_ticks = _ticks(panels["seat"]), _ticks(panels["diff"])
        # honest: the top and bottom ticks bound the data, and round numbers
        assert 1.0 <= seat_ticks[0] <= 1.5 and -1.5 <= seat_ticks[-1] <= -1.0, seat_ticks
        assert 8.0 <= diff_ticks[0] <= 12.0 and -12.0 <= diff_ticks[-1] <= -8.0, diff_ticks
        # the seat spans its panel (one shared scale: 1/8 of the height)
        assert _extent(panels["seat"]) >= 0.75, text.plain
        assert _extent(panels["diff"]) >= 0.75, text.plain
        # each panel in its sensor's colour
        styles = {str(span.style) for span in text.spans}
        assert any(app.theme_variables["primary"] in s for s in styles)
        assert any(app.theme_variables["accent"] in s for s in styles)
        if size[1] >= 17:  # room for a midpoint tick in each panel: zero, in the middle
            assert 0.0 in seat_ticks[1:-1] and 0.0 in diff_ticks[1:-1]


async def test_scale_grows_at_once_and_shrinks_slowly():
    app = _Host(50, 9)
    async with app.run_test(size=(54, 13)) as pilot:
        plot = app.query_one(TracePlot)
        await pilot.pause()
        t, seat, diff = _ride(70.0, burst_at=20.0)
        tops: dict[float, float] = {}
        for end in np.round(np.arange(10.0, 70.01, 0.2), 1):  # a 10 s window at 5 Hz
            i1 = int(round(end * FS))
            window = slice(i1 - 10 * FS, i1)
            plot.show(t[window], seat[window], diff[window])
            seat_ticks = _ticks(_panels(plot.render().plain)["seat"])
            # never clipped: the drawn range holds every sample of the window
            assert seat_ticks[0] >= seat[window, 2].max() - G0 - 1e-9
            assert seat_ticks[-1] <= seat[window, 2].min() - G0 + 1e-9
            tops[end] = seat_ticks[0]
        assert tops[20.0] <= 1.5 and tops[20.4] >= 6.0  # the pothole: room at once
        assert tops[30.6] >= 3.0  # it left the window 0.3 s ago: the scale has not collapsed
        assert tops[70.0] <= 1.5  # back to the body motion's scale
        changes = sum(a != b for a, b in zip(list(tops.values()), list(tops.values())[1:]))
        assert changes <= 8, tops  # a few steps down, not a new scale each redraw


async def test_scale_holds_still_over_a_virtual_ride():
    from tuktuk_tui.sim.virtual import VirtualTukTuk

    seat, diff = VirtualTukTuk(speed_kmh=30, seed=1).accelerations(70 * FS)
    t = np.arange(seat.shape[0]) / FS
    app = _Host(50, 9)
    async with app.run_test(size=(54, 13)) as pilot:
        plot = app.query_one(TracePlot)
        await pilot.pause()
        shown = []
        for end in np.arange(10.0, 70.0, 0.2):
            i1 = int(round(end * FS))
            window = slice(i1 - 10 * FS, i1)
            plot.show(t[window], seat[window], diff[window])
            panels = _panels(plot.render().plain)
            shown.append((_ticks(panels["seat"]), _ticks(panels["diff"])))
            assert _extent(panels["seat"]) >= 0.5  # readable on every redraw
        changes = sum(a != b for a, b in zip(shown, shown[1:]))
        # the exact extremes of the window changed the labels on 23 of these 299 redraws
        assert changes <= 5, changes


def test_nice_limits_are_round_and_hold_the_data():
    for lo, hi in [(-1.1, 1.1), (-7.3, 8.2), (0.01, 0.02), (-2.37, 1.91), (-15.3, 13.8),
                   (-10.3, -9.6), (3.0, 3.0)]:
        bottom, top = nice_limits(lo, hi)
        assert bottom <= lo and top >= hi
        assert top - bottom >= 0.5  # sensor noise at rest is not magnified into a ride
        assert (hi - lo) / (top - bottom) >= 2 / 3 or top - bottom <= 0.6 + 1e-9
        for value in (bottom, top, (bottom + top) / 2):
            assert len(f"{round(value, 6):g}") <= 5, value


async def test_live_screen_at_80x24_axis_key_and_freeze(options, replay_feed):
    app = TuktukApp(options)
    feed = replay_feed()
    async with app.run_test(size=(80, 24)) as pilot:
        app.push_screen(LiveScreen("replay://seed-1", feed=feed))
        await pilot.pause()
        live = app.screen
        live.redraw()
        await pilot.pause()
        plot = live.query_one(TracePlot)
        text = plot.render().plain
        assert "z m/s²" in text.split("\n")[0]
        panels = _panels(text)
        # replay: seat ±0.08 g body motion, differential ±0.15 g wheel hop (conftest.road_bytes)
        assert _extent(panels["seat"]) >= 0.5, text
        assert _ticks(panels["seat"])[0] < _ticks(panels["diff"])[0]
        screen = "\n".join(screen_lines(app))
        assert " seat│" in screen and " diff│" in screen  # on the screen, not cut by the layout

        await pilot.press("a")  # z → x: another signal, a scale of its own at once
        await pilot.pause()
        text = plot.render().plain
        assert "x m/s²" in text.split("\n")[0]
        x_seat = feed.view(0, spectrum=False).seat[:, 0]
        bottom, top = nice_limits(float(x_seat.min()), float(x_seat.max()))
        assert _ticks(_panels(text)["seat"])[0] == pytest.approx(top)
        await pilot.press("a", "a")  # x → y → z
        await pilot.pause()
        assert "z m/s²" in plot.render().plain.split("\n")[0]

        await pilot.press("f")
        await pilot.pause()
        frozen = plot.render().plain
        feed.acquisition.advance(3)
        live.redraw()
        await pilot.pause()
        assert plot.render().plain == frozen  # frozen: traces and scales stay still
        await pilot.press("f")
        live.redraw()
        await pilot.pause()
        assert plot.render().plain != frozen
