"""Back on the connect screen after ``d`` from the virtual tuk-tuk, the status line is read to
its end at 80x24: it wraps rather than being cut at the 80th column."""

from __future__ import annotations

from tuktuk_tui.ui.app import TuktukApp
from tuktuk_tui.ui.screens.connect import ConnectScreen
from tuktuk_tui.ui.screens.live import LiveScreen

from tests.support import wait_for
from tests.support.screen import screen_lines


async def test_disconnect_status_is_not_cut_at_80_columns(options):
    options.list_ports = lambda: []
    app = TuktukApp(options)
    async with app.run_test(size=(80, 24)) as pilot:
        await pilot.press("v")
        await wait_for(pilot, lambda: isinstance(app.screen, LiveScreen) and app.screen.feed, 20,
                       "the live screen")
        live = app.screen
        await wait_for(pilot, lambda: live.feed.ring is not None and live.feed.ring.total > 0, 15,
                       "the virtual tuk-tuk's first samples")
        await pilot.press("d")
        await wait_for(pilot, lambda: isinstance(app.screen, ConnectScreen), 10, "connect screen")
        await pilot.pause()
        text = "\n".join(screen_lines(app))
        assert "the virtual tuk-tuk stopped" in text, text
        # the end of the line, which the 80th column cut off
        assert "starts the virtual one" in text, text
