"""Pilot tests of the connect, plan, route, help screens, the palette and the themes."""

from __future__ import annotations

import json

from textual.command import CommandList, CommandPalette

from tuktuk_tui.ui.app import TuktukApp
from tuktuk_tui.device.link import PortInfo
from tuktuk_tui.ui.screens.connect import ConnectScreen, port_rows
from tuktuk_tui.ui.screens.help import HelpScreen
from tuktuk_tui.ui.screens.live import LiveScreen
from tuktuk_tui.ui.screens.plan import PlanScreen
from tuktuk_tui.ui.screens.route import RouteScreen

from tests.support import wait_for


def test_port_rows_mark_hc05_and_bluetooth_first():
    ports = [
        PortInfo("/dev/ttyUSB0", "CP2102 USB to UART", "USB VID:PID=10C4:EA60", "usb", False),
        PortInfo("/dev/rfcomm0", "n/a", "n/a", "bluetooth", True),
        PortInfo("/dev/cu.HC-05-DevB", "HC-05", "n/a", "bluetooth", True),
    ]
    rows = port_rows(ports)
    assert [r.kind for r in rows] == ["HC-05", "Bluetooth", "serial"]
    assert rows[0].device == "/dev/cu.HC-05-DevB"


async def test_connect_screen_keys(options, pty_tuktuk):
    sim = pty_tuktuk()
    app = TuktukApp(options)
    async with app.run_test(size=(80, 24)) as pilot:
        screen = app.screen
        assert isinstance(screen, ConnectScreen)
        await wait_for(pilot, lambda: "port" in str(screen.query_one("#connect-status").render()),
                       10, "the port scan")
        await pilot.press("b")
        assert screen.baud == 9600
        for _ in range(4):
            await pilot.press("b")
        assert screen.baud == 115200
        screen.query_one("#path").value = ""
        if not screen.rows:
            await pilot.press("enter")  # nothing chosen: a message, no crash
            assert "no port chosen" in str(screen.query_one("#connect-status").render())
        await pilot.press("o")
        assert type(app.screen).__name__ == "RecordingsScreen"
        await pilot.press("escape")
        assert app.screen is screen
        await pilot.press("slash")
        await pilot.press(*sim.port)
        await pilot.press("enter")
        await pilot.pause()
        assert isinstance(app.screen, LiveScreen) and app.screen.port == sim.port
        live = app.screen
        await wait_for(pilot, lambda: live.feed.ring is not None and live.feed.ring.total > 50, 10,
                       "samples from the typed port")
        await pilot.press("d")
        await pilot.pause()
        assert app.screen is screen


async def test_plan_screen_edit_and_drive(options, replay_feed):
    app = TuktukApp(options)
    feed = replay_feed()
    async with app.run_test(size=(80, 24)) as pilot:
        app.push_screen(LiveScreen("replay", feed=feed))
        await pilot.pause()
        await pilot.press("p")
        plan = app.screen
        assert isinstance(plan, PlanScreen)
        table = plan.query_one("#plan")
        assert table.row_count == 6
        assert [table.get_row_at(i)[3] for i in range(2)] == ["next", "pending"]
        await pilot.press("E")
        await pilot.press("ctrl+a", "ctrl+k", *"fast", "enter")  # a bad plan: stays open
        assert type(app.screen).__name__ == "PromptDialog"
        assert "cannot read" in str(app.screen.query_one("#prompt-error").render())
        await pilot.press("ctrl+a", "ctrl+k", *"20 40 x1 350m", "enter")
        await pilot.pause()
        assert app.screen is plan and table.row_count == 2
        assert [lap.expected_s for lap in app.plan.laps] == [63.0, 31.5]
        await pilot.press("l")
        assert table.get_row_at(0)[3] == "DRIVING"
        feed.acquisition.advance(63)
        await pilot.press("e")
        assert table.get_row_at(0)[3] == "done" and table.get_row_at(1)[3] == "next"
        assert "ok" in table.get_row_at(0)[5]
        await pilot.press("escape")
        assert isinstance(app.screen, LiveScreen)


async def test_route_screen_reorder_edit_and_mark(options, replay_feed):
    app = TuktukApp(options)
    feed = replay_feed()
    async with app.run_test(size=(80, 24)) as pilot:
        app.push_screen(LiveScreen("replay", feed=feed))
        await pilot.pause()
        await pilot.press("g")
        route = app.screen
        assert isinstance(route, RouteScreen)
        await pilot.press("right_square_bracket")  # move "straight 1" one later
        assert app.route.segments[:2] == ("left curve 1", "straight 1")
        await pilot.press("left_square_bracket")
        assert app.route.segments[:2] == ("straight 1", "left curve 1")
        await pilot.press("space")  # no lap yet: refused with the reason
        assert "inside a lap" in str(route.query_one("#route-message").render())
        await pilot.press("E")
        await pilot.press("ctrl+a", "ctrl+k", *"a, b, a", "enter")
        assert "appears twice" in str(app.screen.query_one("#prompt-error").render())
        await pilot.press("ctrl+a", "ctrl+k", *"gate, hill, bump", "enter")
        await pilot.pause()
        assert app.route.segments == ("gate", "hill", "bump")
        await pilot.press("escape")
        await pilot.press("l")
        await pilot.press("g")
        await pilot.press("space", "3")
        lap = json.loads((feed.session.path / "manifest.json").read_text())["laps"][0]
        assert [m["name"] for m in lap["segments"]] == ["gate", "bump"]
        assert app.screen.query_one("#route").get_row_at(2)[2].strip() != ""


async def test_help_palette_and_high_contrast(options, replay_feed):
    app = TuktukApp(options)
    feed = replay_feed()
    async with app.run_test(size=(80, 24)) as pilot:
        app.push_screen(LiveScreen("replay", feed=feed))
        await pilot.pause()
        live = app.screen
        await pilot.press("question_mark")
        assert isinstance(app.screen, HelpScreen)
        keys = app.screen.query_one("#help-keys")
        rows = [keys.get_row_at(i) for i in range(keys.row_count)]
        assert ["l", "Lap start"] in [list(r) for r in rows]
        assert any(r[1] == "Segment 8" for r in rows) and any(r[1] == "Contrast" for r in rows)
        await pilot.press("escape")
        assert app.screen is live

        titles = [c.title for c in app.get_system_commands(live)]
        for action in ("Lap start", "Lap end", "Next seg", "Undo mark", "Freeze", "Help"):
            assert any(t.startswith(action) for t in titles), action
        # the palette runs a key's action: start a lap from it
        await pilot.press("ctrl+p")
        await pilot.press(*"lap start")

        def lap_start_offered() -> bool:
            palette = app.screen
            if not isinstance(palette, CommandPalette):
                return False
            found = palette.query_one(CommandList)
            return found.highlighted is not None and str(
                found.get_option_at_index(found.highlighted).prompt).startswith("Lap start")

        await wait_for(pilot, lap_start_offered, what="the palette to offer Lap start")
        await pilot.press("enter")
        await wait_for(pilot, lambda: feed.open_lap() is not None, what="a lap from the palette")

        assert app.theme == "tuktuk-dark"
        await pilot.press("f2")
        assert app.theme == "tuktuk-sun" and app.has_class("-sun")
        await pilot.press("f2")
        assert app.theme == "tuktuk-dark"


async def test_every_screen_fits_80x24_with_all_keys_visible(options, replay_feed):
    from tuktuk_tui.ui.widgets.key_footer import KeyFooter

    app = TuktukApp(options)
    feed = replay_feed()
    async with app.run_test(size=(80, 24)) as pilot:
        app.push_screen(LiveScreen("replay", feed=feed))
        await pilot.pause()
        for key in ("", "p", "escape", "g", "escape", "o"):
            if key:
                await pilot.press(key)
            await pilot.pause()
            footer = app.screen.query_one(KeyFooter)
            shown = [k for k in footer.children if k.display]
            assert shown and all(k.region.width > 0 and k.region.bottom <= 24 for k in shown)
            assert all(k.region.right <= 80 for k in shown)
