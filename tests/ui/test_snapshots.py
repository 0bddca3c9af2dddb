"""Snapshots of the main screens at 80×24 (pytest-textual-snapshot).

Deterministic by construction: a seeded replay of wire bytes, a fixed host clock for the
feed (no silence counter moving), a fixed free-disk figure, a fixed port list, no clock in the
header, and focus on tables (no blinking text cursor). Update after a deliberate change with
``pytest tests/ui/test_snapshots.py --snapshot-update`` and look at the SVGs.
"""

from __future__ import annotations

from tuktuk_tui.ui.app import TuktukApp
from tuktuk_tui.device.link import PortInfo
from tuktuk_tui.ui.screens.live import LiveScreen

from tuktuk_tui.ui.widgets.spectrum_plot import SpectrumPlot

from tests.support import wait_for

PORTS = [
    PortInfo("/dev/rfcomm0", "HC-05", "n/a", "bluetooth", True),
    PortInfo("/dev/ttyACM0", "Arduino Uno", "USB VID:PID=2341:0043", "usb", False),
]


def _live_app(options, replay_feed):
    app = TuktukApp(options)
    feed = replay_feed()
    feed.clock = lambda: 1000.0
    feed._arrived_at = 1000.0

    async def run_before(pilot) -> None:
        app.push_screen(LiveScreen("replay://seed-1", feed=feed))
        await pilot.pause()
        app.screen.redraw()
        await pilot.pause()

    return app, feed, run_before


def test_snapshot_connect(snap_compare, options):
    options.list_ports = lambda: PORTS
    app = TuktukApp(options)

    async def run_before(pilot) -> None:
        screen = app.screen
        await wait_for(pilot, lambda: screen.query_one("#ports").row_count >= 2,
                           what="both ports in the table")

    assert snap_compare(app, terminal_size=(80, 24), run_before=run_before)


def test_snapshot_live(snap_compare, options, replay_feed):
    app, _feed, run_before = _live_app(options, replay_feed)
    assert snap_compare(app, terminal_size=(80, 24), run_before=run_before)


def test_snapshot_live_in_a_lap_high_contrast(snap_compare, options, replay_feed):
    options.theme = "sun"
    app, feed, live_before = _live_app(options, replay_feed)
    feed.session_folder = "2026-01-01_tuktuk_snapshot"  # the default name holds today's date

    async def run_before(pilot) -> None:
        await live_before(pilot)
        await pilot.press("l", "space", "space")
        feed.acquisition.advance(2)
        app.screen.redraw()
        # The spectrum average restarts with the lap; its worker runs about once a second, so
        # wait until the plot shows the restart rather than the spectrum from before the lap.
        plot = app.screen.query_one(SpectrumPlot)
        await wait_for(pilot, lambda: plot.caption.startswith("waiting"),
                       what="the spectrum to restart with the lap")
        await pilot.pause()

    assert snap_compare(app, terminal_size=(80, 24), run_before=run_before)


def test_snapshot_plan(snap_compare, options, replay_feed):
    app, _feed, live_before = _live_app(options, replay_feed)

    async def run_before(pilot) -> None:
        await live_before(pilot)
        await pilot.press("p")
        await pilot.pause()

    assert snap_compare(app, terminal_size=(80, 24), run_before=run_before)


# The reports view is not snapshotted: its numbers are the report owner's and move with their
# work; test_app_recordings.py checks that the view renders exactly the report objects.
