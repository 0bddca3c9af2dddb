"""A path typed into the connect screen and enter, arriving in one burst (a fast typist, a
paste followed by enter, ``tmux send-keys '/tmp/ttyX' Enter``), connects to that path.

The screen's enter binding has priority: it must not run before the path field has taken the
keys queued for it, or the app would connect to the highlighted port (or say "no port
chosen") instead. The keys are sent as the terminal driver sends them, without waiting between.
"""

from __future__ import annotations

from textual import events

from tuktuk_tui.ui.app import TuktukApp
from tuktuk_tui.ui.screens.connect import ConnectScreen
from tuktuk_tui.ui.screens.live import LiveScreen

from tests.support import wait_for


async def test_enter_right_after_typing_connects_the_typed_path(options, pty_tuktuk):
    sim = pty_tuktuk()
    options.list_ports = lambda: []
    app = TuktukApp(options)
    async with app.run_test(size=(80, 24)) as pilot:
        assert isinstance(app.screen, ConnectScreen)
        await pilot.press("slash")
        driver = app._driver
        for ch in sim.port:
            key = events.Key("slash" if ch == "/" else ch, ch)
            key.set_sender(app)
            driver.send_message(key)
        enter = events.Key("enter", "\r")
        enter.set_sender(app)
        driver.send_message(enter)
        await wait_for(pilot, lambda: isinstance(app.screen, LiveScreen), 10,
                       f"the live screen (status: {app.screen.query_one('#connect-status').content})"
                       if isinstance(app.screen, ConnectScreen) else "the live screen")
        assert app.screen.port == sim.port
        # Let the live screen finish mounting before the app exits: Textual's Header sets its
        # title in a callback queued at mount, which fails if the screen is torn down first.
        await pilot.pause()
