"""The live spectrum at 80×24 is readable: a log axis in (m/s²)²/Hz with ticks at powers of
ten on their rows (also when frozen), a legend in the curves' colours, and a seat body peak a
thousand times below the wheel peak still drawn above the floor."""

from __future__ import annotations

import math
import re

import numpy as np

from tuktuk_tui.ui.app import TuktukApp
from tuktuk_tui.ui.screens.live import LiveScreen
from tuktuk_tui.ui.widgets.spectrum_plot import PSD_UNIT, SpectrumPlot, log_axis
from tests.support import wait_for
from tests.support.screen import screen_lines

_TICK = re.compile(r"^\s*(10|1|0\.1|0\.01|100|1e-?\d+)┤")
_VALUES = {"100": 2, "10": 1, "1": 0, "0.1": -1, "0.01": -2}


def _exponent(label: str) -> int:
    return _VALUES[label] if label in _VALUES else int(label[2:])


def _ticks(rows: list[str]) -> list[tuple[int, int]]:
    """(row, exponent) of every y tick of the plot's rows."""
    out = []
    for i, row in enumerate(rows):
        match = _TICK.match(row)
        if match:
            out.append((i, _exponent(match.group(1))))
    return out


def _check_axis(rows: list[str]) -> list[tuple[int, int]]:
    """Every canvas row between the box edges has a tick, the exponents fall evenly."""
    top = next(i for i, r in enumerate(rows) if "┌" in r)
    bottom = next(i for i, r in enumerate(rows) if "└" in r)
    ticks = _ticks(rows)
    assert [i for i, _ in ticks] == list(range(top + 1, bottom)), rows
    steps = {a[1] - b[1] for a, b in zip(ticks, ticks[1:])}
    assert len(steps) == 1 and steps.pop() >= 1, ticks
    assert ticks[0][1] - ticks[-1][1] >= 4  # at least four decades
    return ticks


def test_log_axis_puts_a_tick_on_every_row():
    for rows in range(2, 12):
        low, top, ticks = log_axis(3.7, rows)
        assert top == 1 and len(ticks) == rows and ticks[0] == low and ticks[-1] == top
        assert top - low >= 4
    assert log_axis(0.0, 4)[1] == 0  # a silent sensor: still an axis


async def test_live_spectrum_has_unit_legend_and_true_ticks_also_when_frozen(options,
                                                                             replay_feed):
    app = TuktukApp(options)
    feed = replay_feed()
    async with app.run_test(size=(80, 24)) as pilot:
        app.push_screen(LiveScreen("replay://seed-1", feed=feed))
        await pilot.pause()
        live = app.screen
        plot = live.query_one(SpectrumPlot)
        await wait_for(pilot, lambda: plot.caption.startswith("spectrum"), 10, "a spectrum")
        await pilot.pause()
        region = plot.content_region
        rows = [r[region.x:region.right] for r in screen_lines(app)[region.y:region.bottom]]
        ticks = _check_axis(rows)
        view = feed.spectrum()
        peak = max(view.seat.max(), view.diff.max())
        assert ticks[0][1] == math.ceil(math.log10(peak))
        footer = rows[-1]
        for word in ("Hz", "■ seat", "■ diff", PSD_UNIT, view.note.replace(" averaged", " avg")):
            assert word in footer or view.note in footer, (word, footer)
        # the legend's squares in the colours of the curves (plotext's cyan and orange)
        text = plot.render()
        styles = {text.plain[s.start:s.end]: str(s.style) for s in text.spans}
        assert styles.get("■ seat") == "color(6)" and styles.get("■ diff") == "color(3)"

        await pilot.press("f")  # frozen: a border row on top, the plot one row lower
        await wait_for(pilot, lambda: plot.content_region.height == region.height - 1, 5,
                       "the border")
        await pilot.pause()
        frozen = plot.content_region
        rows = [r[frozen.x:frozen.right] for r in screen_lines(app)[frozen.y:frozen.bottom]]
        again = _check_axis(rows)
        assert again[0][1] == ticks[0][1]  # the same top decade, ticks on the new rows


async def test_seat_peak_far_below_the_wheel_peak_is_drawn(options):
    f = np.arange(1, 81) * 0.25
    seat = 4e-3 / (1 + ((f - 1.1) / 0.3) ** 2) + 1e-6
    diff = 4.0 / (1 + ((f - 10.0) / 0.8) ** 2) + 1e-4
    app = TuktukApp(options)
    async with app.run_test(size=(80, 24)) as pilot:
        plot = SpectrumPlot()
        plot.styles.width, plot.styles.height = 50, 9
        await app.screen.mount(plot)
        await pilot.pause()
        plot.show(f, seat, diff, 1.1, 10.0)
        await pilot.pause()
        rows = plot.render().plain.splitlines()
        ticks = _check_axis(rows)
        low = ticks[-1][1]
        assert math.log10(seat.max()) - low >= 1  # a decade or more above the floor
        # the body peak's column holds dots above the bottom row of the canvas
        x0 = rows[-3].index("┬")  # the 0 Hz tick
        x20 = rows[-3].rindex("┬")
        column = x0 + round(1.1 / 20.0 * (x20 - x0))
        canvas = [r for r in rows if "┤" in r][:-1]
        assert any("\u2800" < r[c] <= "\u28ff" for r in canvas for c in (column - 1, column,
                                                                         column + 1))
