"""A path typed into the connect screen and enter, arriving in one burst (a fast typist, a
paste followed by enter, ``tmux send-keys '/tmp/ttyQA' Enter``), connects to that path.

The screen's enter binding (priority) ran before the path field had taken the keys queued
for it, so the field still read empty: the app connected to the highlighted port instead
(in tmux it opened /dev/ttyS0 rather than /tmp/ttyQA), or, with no port listed, said "no
port chosen". The keys are sent as the terminal driver sends them, without waiting between.
"""

from __future__ import annotations

from textual import events

from tuktuk_tui.ui.app import TuktukApp
from tuktuk_tui.ui.screens.connect import ConnectScreen
from tuktuk_tui.ui.screens.live import LiveScreen


async def test_enter_right_after_typing_connects_the_typed_path(options, pty_tuktuk, wait):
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
        await wait(pilot, lambda: isinstance(app.screen, LiveScreen), 10,
                   f"the live screen (status: {app.screen.query_one('#connect-status').content})"
                   if isinstance(app.screen, ConnectScreen) else "the live screen")
        assert app.screen.port == sim.port
