"""No key crashes the app: seeded random key sequences on every screen (live over a replay,
plan, route, recordings, reports, help, dialogs), then the app still runs and answers."""

from __future__ import annotations

import json
import random

from tuktuk_tui.ui.app import TuktukApp
from tuktuk_tui.ui.screens.live import LiveScreen
from tests.support.screen import screen_lines

KEYS = list("abcdefghijklmnopqrstuvwxyzEDR0123456789[]/?") + [
    "space", "enter", "escape", "tab", "backspace", "delete", "up", "down", "left", "right",
    "f2", "home", "end", "pageup", "pagedown",
]


async def test_random_keys_never_crash_the_app(options, replay_feed, recorded):
    recorded(seconds=15.0)
    app = TuktukApp(options)
    feed = replay_feed()
    rng = random.Random(2026)
    async with app.run_test(size=(80, 24)) as pilot:
        app.push_screen(LiveScreen("replay", feed=feed))
        await pilot.pause()
        seen: set[str] = set()
        for _ in range(150):
            key = rng.choice(KEYS)
            if key == "d" and isinstance(app.screen, LiveScreen):
                continue  # leaving the live screen would end the replay; covered elsewhere
            await pilot.press(key)
            seen.add(type(app.screen).__name__)
            if rng.random() < 0.05:
                feed.acquisition.advance(1)
        await pilot.pause()
        assert app.is_running
        # the screens the walk reached (not a stub walk that never left the live screen)
        assert "LiveScreen" in seen and len(seen) >= 4, seen
        # still answers: back to the live screen and a lap starts or says why it cannot
        for _ in range(10):
            if isinstance(app.screen, LiveScreen):
                break
            await pilot.press("escape")
        assert isinstance(app.screen, LiveScreen)


async def test_ctrl_q_asks_while_a_lap_runs(options, replay_feed):
    from tuktuk_tui.ui.dialogs.confirm import ConfirmDialog
    from tuktuk_tui.ui.screens.live import LiveScreen

    app = TuktukApp(options)
    feed = replay_feed()
    async with app.run_test(size=(80, 24)) as pilot:
        app.push_screen(LiveScreen("replay://seed-1", feed=feed))
        await pilot.pause()
        await pilot.press("l")
        assert feed.open_lap() is not None
        path = feed.session.path
        await pilot.press("ctrl+q")
        await pilot.pause()
        assert isinstance(app.screen, ConfirmDialog) and app.is_running
        await pilot.press("n")
        await pilot.pause()
        assert isinstance(app.screen, LiveScreen) and feed.open_lap() is not None
        await pilot.press("ctrl+q")
        await pilot.pause()
        await pilot.press("y")
        await pilot.pause()
    assert app.return_code == 0
    manifest = json.loads((path / "manifest.json").read_text())
    assert manifest["laps"][0]["t_end"] is not None and manifest["status"] == "closed"


async def test_help_scrolls_to_its_last_key_at_80x24(options, replay_feed):
    from tuktuk_tui.ui.screens.help import HelpScreen, key_rows
    from tuktuk_tui.ui.screens.live import LiveScreen

    app = TuktukApp(options)
    async with app.run_test(size=(80, 24)) as pilot:
        app.push_screen(LiveScreen("replay://seed-1", feed=replay_feed()))
        await pilot.pause()
        live = app.screen
        await pilot.press("question_mark")
        await pilot.pause()
        assert isinstance(app.screen, HelpScreen)
        last = key_rows(live)[-1][1]
        assert last not in "\n".join(screen_lines(app))  # more keys than one page
        await pilot.press("end")
        await pilot.pause()
        assert last in "\n".join(screen_lines(app))


async def test_a_terminal_below_80x24_gets_one_clear_line(options, replay_feed):
    from tuktuk_tui.ui.screens.live import LiveScreen
    from tuktuk_tui.ui.screens.too_small import TooSmallScreen

    app = TuktukApp(options)
    feed = replay_feed()
    async with app.run_test(size=(80, 24)) as pilot:
        app.push_screen(LiveScreen("replay://seed-1", feed=feed))
        await pilot.pause()
        await pilot.press("l")
        await pilot.resize_terminal(60, 20)
        await pilot.pause()
        assert isinstance(app.screen, TooSmallScreen)
        rows = "\n".join(screen_lines(app))
        assert "terminal too small: 80×24 needed (now 60×20)" in rows
        assert "recording and laps go on; ctrl+q quits" in rows
        assert feed.open_lap() is not None  # the lap goes on underneath
        await pilot.resize_terminal(80, 24)
        await pilot.pause()
        assert isinstance(app.screen, LiveScreen) and feed.open_lap() is not None
