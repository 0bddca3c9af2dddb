"""A refused plan entry says why to the end, inside the 70-column prompt at 80x24.

The error label did not wrap: "cannot read 'abc' in the plan; write speeds, then xRUNS and
DISTAN" was all of it on screen (tmux), the example the line ends with was cut off.
"""

from __future__ import annotations

from tuktuk_tui.ui.app import TuktukApp
from tuktuk_tui.ui.dialogs.prompt import PromptDialog
from tuktuk_tui.ui.screens.live import LiveScreen


async def test_plan_entry_error_is_read_to_its_end(options, replay_feed, wait, screen_rows):
    app = TuktukApp(options)
    feed = replay_feed()
    async with app.run_test(size=(80, 24)) as pilot:
        app.push_screen(LiveScreen("replay://seed-1", feed=feed))
        await pilot.pause()
        await pilot.press("p")
        await pilot.press("E")
        await wait(pilot, lambda: isinstance(app.screen, PromptDialog), 5, "the plan prompt")
        await pilot.press("ctrl+u", *"20 abc x2", "enter")
        await pilot.pause()
        error = str(app.screen.query_one("#prompt-error").content)
        assert error.startswith("cannot read 'abc'") and error.endswith("'20 30 40 x2 700m'")
        text = "\n".join(screen_rows(app))
        assert "cannot read 'abc'" in text
        assert "'20 30 40 x2 700m'" in text, text
