"""The reports view's comfort tab at 80×24: its table has the focus from the start, so every
lap of a long matrix is reached with the arrow keys, without ``tab`` first."""

from __future__ import annotations

from tuktuk_tui.ui.app import TuktukApp
from tuktuk_tui.ui.screens.reports import ReportsScreen
from tests.support import wait_for
from tests.support.screen import screen_lines

SPEEDS = (20.0, 20.0, 30.0, 30.0, 40.0, 40.0)  # the paper plan: 25 rows, 17 fit


def _six_laps(replay_feed):
    feed = replay_feed()
    feed.start()
    for i, speed in enumerate(SPEEDS):
        feed.start_lap(speed, 1 + SPEEDS[:i].count(speed), 300.0)
        for name in ("straight 1", "left curve 1", "straight 2"):
            feed.mark_segment(name)
            feed.acquisition.advance(2.5)
        feed.end_lap()
    folder = feed.session.path
    feed.stop()
    return folder


def _lap_row_shown(app, lap: int, speed: float) -> bool:
    return any(line.split()[:2] == [str(lap), f"{speed:g}"] for line in screen_lines(app)
               if line.split())


async def test_every_lap_of_the_comfort_tab_is_reached_by_arrow_keys(options, replay_feed):
    folder = _six_laps(replay_feed)
    app = TuktukApp(options)
    async with app.run_test(size=(80, 24)) as pilot:
        app.push_screen(ReportsScreen(folder))
        await pilot.pause()
        reports = app.screen
        await wait_for(pilot, lambda: reports.report is not None, 90, "the report worker")
        await pilot.pause()
        table = reports.query_one("#comfort-table")
        assert table.has_focus
        assert table.row_count == 1 + 6 * 4  # the recording, each lap and its 3 segments
        assert not _lap_row_shown(app, 6, 40.0)  # the last lap is below the fold at first
        await pilot.press(*["down"] * (table.row_count - 1))
        await pilot.pause()
        assert _lap_row_shown(app, 6, 40.0)
        await pilot.press("t", "c")  # back from another tab: the table has the focus again
        assert table.has_focus
