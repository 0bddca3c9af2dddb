"""The plan screen drives the highlighted row: a lap more than 10 % off its expected time is
"to repeat", the cursor starts on it, and ``l`` on another row drives that one."""

from __future__ import annotations

from textual.widgets import DataTable

from tuktuk_tui.fieldtest.plan import TestPlan
from tuktuk_tui.ui.app import TuktukApp
from tuktuk_tui.ui.screens.live import LiveScreen
from tuktuk_tui.ui.screens.plan import PlanScreen


async def test_plan_screen_repeats_the_highlighted_lap(options, replay_feed):
    options.plan = TestPlan.parse("40 x2 700m")
    app = TuktukApp(options)
    feed = replay_feed()
    async with app.run_test(size=(80, 24)) as pilot:
        app.push_screen(LiveScreen("replay://seed-1", feed=feed))
        await pilot.pause()
        await pilot.press("l")
        feed.acquisition.advance(50)  # 50 s of 63: -21 %, off
        await pilot.press("e")
        await pilot.press("p")
        await pilot.pause()
        plan_screen = app.screen
        assert isinstance(plan_screen, PlanScreen)
        table = plan_screen.query_one(DataTable)
        assert table.cursor_row == 0  # the lap to drive next: the one to repeat
        assert str(table.get_row_at(0)[3]) == "to repeat"
        await pilot.press("down")
        await pilot.press("l")  # the highlighted row: run 2
        assert feed.open_lap()["run"] == 2
        await pilot.pause()
        assert str(table.get_row_at(1)[3]) == "DRIVING"
