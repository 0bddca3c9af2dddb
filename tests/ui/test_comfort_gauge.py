"""The live comfort gauge labels by the seat's a_v (Wd x, Wd y, Wk z; k = 1), prints the value
next to its label, and draws the Annex C bands as a scale whose overlaps show (80×24)."""

from __future__ import annotations

import numpy as np

from tuktuk_tui.acquire.ring import RingBuffer
from tuktuk_tui.fieldtest.live_feed import LiveFeed
from tuktuk_tui.ui.app import TuktukApp
from tuktuk_tui.ui.screens.live import LiveScreen
from tuktuk_tui.ui.widgets.comfort_gauge import (ComfortGauge, ComfortReading, comfort_line,
                                                 scale_column)
from tests.support.replay import FS, ReplayAcquisition, swaying_bytes
from tests.support.screen import screen_lines

def test_comfort_line_keeps_value_and_label_together():
    assert comfort_line(0.5291, "a little uncomfortable", 80) == \
        "a_v 0.529 m/s² a little uncomfortable"
    for label in ("not uncomfortable", "fairly uncomfortable", "extremely uncomfortable"):
        line = comfort_line(1.234, label, 28)
        assert len(line) <= 28 and line.startswith("a_v 1.2")
        assert label.split()[0] in line


def test_scale_is_logarithmic_and_clamped():
    width = 28
    columns = [scale_column(v, width) for v in (0.315, 0.5, 0.63, 0.8, 1.0, 1.25, 1.6, 2.0)]
    steps = np.diff(columns)
    assert columns == sorted(columns) and steps.min() >= 1  # every edge has its own column
    assert scale_column(0.01, width) == 0 and scale_column(50.0, width) == width - 1


async def test_gauge_labels_by_a_v_with_a_scale_of_the_overlapping_bands(options):
    from analysis.iso2631 import COMFORT_BANDS, comfort_reaction, evaluate_triaxial

    ring = RingBuffer(30.0, 1000.0)
    feed = LiveFeed("replay://sway", ring=ring, acquisition=ReplayAcquisition(ring, source=swaying_bytes),
                    recordings_dir=options.recordings_dir, disk_free=options.disk_free)
    app = TuktukApp(options)
    async with app.run_test(size=(80, 24)) as pilot:
        app.push_screen(LiveScreen("replay://sway", feed=feed))
        await pilot.pause()
        live = app.screen
        await pilot.press("l")
        feed.acquisition.advance(24)
        live.redraw()
        await pilot.pause()
        reading = feed.view().comfort
        assert reading.a_v is not None
        # the same samples offline (FFT weighting): a_v and a_w z disagree on the label
        block = ring.snapshot()
        lap = block.t >= float(feed.open_lap()["t_start"])
        offline = evaluate_triaxial(block.seat[lap], FS)
        assert offline.comfort_z.label == "not uncomfortable"
        assert offline.comfort.label == "a little uncomfortable"
        assert abs(reading.a_v - offline.comfort_total.value) < 0.03 * offline.comfort_total.value
        assert reading.label == comfort_reaction(reading.a_v).label == "a little uncomfortable"

        gauge = live.query_one(ComfortGauge)
        lines = [line[gauge.content_region.x:gauge.content_region.right]
                 for line in screen_lines(app)[gauge.content_region.y:gauge.content_region.bottom]]
        assert lines[0].startswith("a_v 1 s ") and f"lap {reading.a_v:.3f}" in lines[0]
        assert lines[1].strip() == f"a_v {reading.a_v:.3f} a little uncomf."
        # the ladder: bands 1, 3, 5 above 2, 4, 6; an overlap is lit in both rows
        top, bottom, ticks = lines[2], lines[3], lines[4]
        width = len(top)
        for lower, upper in ((0.5, 0.63), (0.8, 1.0), (1.25, 1.6), (2.0, 2.5)):
            column = scale_column((lower * upper) ** 0.5, width)
            assert top[column] in "━┃" and bottom[column] in "━┃", (lower, upper)
        for value, lit, dark in ((0.7, top, bottom), (1.1, bottom, top)):  # one band only
            assert lit[scale_column(value, width)] == "━"
            assert dark[scale_column(value, width)] == " "
        needle = scale_column(reading.a_v, width)
        assert top[needle] == bottom[needle] == "┃"
        for edge in (".315", ".63", "1", "1.6", "2.5"):
            assert edge in ticks.split()
        assert len(COMFORT_BANDS) == 6 and gauge.tooltip and "Wd x, Wd y, Wk z" in gauge.tooltip


async def test_gauge_before_the_first_sample_says_nothing_wrong(options):
    app = TuktukApp(options)
    async with app.run_test(size=(80, 24)) as pilot:
        gauge = ComfortGauge()
        await app.screen.mount(gauge)
        gauge.show(ComfortReading(None, None, ""))
        await pilot.pause()
        assert "a_v  –" in str(gauge.render())
