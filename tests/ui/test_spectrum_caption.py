"""The live spectrum's peak readout is on screen at 80 columns, whatever its length.

plotext centres a plot's title on the canvas (right of the y tick labels) and silently drops
one that would cross the right edge. At 80x24 the spectrum is 50 columns wide: a resolved
sprung peak beside a broad unsprung one ("spectrum z  sprung 1.15 Hz  unsprung 6.9–10.7 Hz")
must still be drawn, and so must a 43-character caption beside the 8-character ticks of a small
PSD (a vehicle at rest).
"""

from __future__ import annotations

import numpy as np
import pytest

from tuktuk_tui.ui.app import TuktukApp
from tuktuk_tui.ui.screens.live import LiveScreen
from tuktuk_tui.ui.widgets.spectrum_plot import SpectrumPlot

F = np.arange(0, 125.25, 0.25)


def _psd(scale: float) -> tuple[np.ndarray, np.ndarray]:
    seat = scale * 3 * np.exp(-((F - 1.2) / 0.5) ** 2)
    diff = scale * 2 * np.exp(-((F - 9.6) / 2) ** 2)
    return seat, diff


@pytest.mark.parametrize("scale, sprung_range, unsprung_range", [
    (1.0, None, (6.9, 10.7)),          # resolved body peak, broad wheel hop: 48 characters
    (1e-4, (0.9, 1.4), (6.0, 11.6)),  # a seat at rest: y ticks like 0.000327 push the title right
])
async def test_peak_readout_is_drawn_at_80x24(options, replay_feed, scale, sprung_range, unsprung_range):
    app = TuktukApp(options)
    feed = replay_feed()
    async with app.run_test(size=(80, 24)) as pilot:
        app.push_screen(LiveScreen("replay://seed-1", feed=feed))
        await pilot.pause()
        live = app.screen
        live.frozen = True  # only this test's spectrum on the plot
        plot = live.query_one(SpectrumPlot)
        assert plot.size.width == 50
        seat, diff = _psd(scale)
        size = (plot.size.width, plot.size.height)
        args = (F, seat, diff, 1.15, 8.8)
        sprung = "sprung 1.15" if sprung_range is None else (
            f"sprung {sprung_range[0]:.2f}–{sprung_range[1]:.2f}")
        kwargs = dict(sprung_range_hz=sprung_range, unsprung_range_hz=unsprung_range)
        # the worker's path: a picture made in advance
        picture = plot.prepare(*args, **kwargs, size=size, theme=plot.plotext_theme())
        plot.show(*args, **kwargs, picture=picture)
        await pilot.pause()
        top = plot.render().plain.partition("\n")[0]
        assert f"unsprung {unsprung_range[0]:.1f}–{unsprung_range[1]:.1f}" in top and sprung in top, repr(top)
        assert plot.caption and plot.caption in top
        # the event loop's path: no picture (or one of another size)
        plot.show(*args, **kwargs)
        await pilot.pause()
        top = plot.render().plain.partition("\n")[0]
        assert f"unsprung {unsprung_range[0]:.1f}–{unsprung_range[1]:.1f}" in top and sprung in top, repr(top)
        assert plot.caption in top
