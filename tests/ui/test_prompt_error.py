"""A refused plan entry says why to the end, inside the 70-column prompt at 80x24: the error
label wraps, so the example the line ends with is on screen."""

from __future__ import annotations

from tuktuk_tui.ui.app import TuktukApp
from tuktuk_tui.ui.dialogs.prompt import PromptDialog
from tuktuk_tui.ui.screens.live import LiveScreen

from tests.support import wait_for
from tests.support.screen import screen_lines


async def test_plan_entry_error_is_read_to_its_end(options, replay_feed):
    app = TuktukApp(options)
    feed = replay_feed()
    async with app.run_test(size=(80, 24)) as pilot:
        app.push_screen(LiveScreen("replay://seed-1", feed=feed))
        await pilot.pause()
        await pilot.press("p")
        await pilot.press("E")
        await wait_for(pilot, lambda: isinstance(app.screen, PromptDialog), 5, "the plan prompt")
        await pilot.press("ctrl+u", *"20 abc x2", "enter")
        await pilot.pause()
        error = str(app.screen.query_one("#prompt-error").content)
        assert error.startswith("cannot read 'abc'") and error.endswith("'20 30 40 x2 700m'")
        text = "\n".join(screen_lines(app))
        assert "cannot read 'abc'" in text
        assert "'20 30 40 x2 700m'" in text, text
