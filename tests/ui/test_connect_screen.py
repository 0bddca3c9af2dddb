"""The connect screen: enter connects what is highlighted, a typed path only from its field, a
missing path stays on the screen with one whole line (and w waits for it), the ports are
scanned again on return."""

from __future__ import annotations

from types import SimpleNamespace

from textual.widgets import DataTable, Input

from tuktuk_tui.ui.app import TuktukApp
from tuktuk_tui.ui.screens.connect import ConnectScreen
from tuktuk_tui.ui.screens.live import LiveScreen
from tests.support import wait_for


async def test_enter_connects_the_highlighted_port_and_a_missing_one_waits(options, tmp_path):
    missing = str(tmp_path / "rfcomm-not-bound")
    scans = []

    def ports():
        scans.append(1)
        return [SimpleNamespace(device=missing, description="HC-05 (not bound yet)",
                                bluetooth=True)]

    options.list_ports = ports
    app = TuktukApp(options)
    async with app.run_test(size=(80, 24)) as pilot:
        screen = app.screen
        assert isinstance(screen, ConnectScreen)
        await wait_for(pilot, lambda: screen.rows, 5, "the port list")
        assert screen.query_one("#ports", DataTable).has_focus
        await pilot.press("slash", *"/tmp/typed")
        await pilot.press("escape")  # back to the table: enter is for the highlighted port
        await pilot.press("enter")
        await pilot.pause()
        status = str(screen.query_one("#connect-status").render())
        assert isinstance(app.screen, ConnectScreen)
        assert status == f"{missing} does not exist: check 'tuktuk ports', or w waits for it"
        assert len(status) <= 80 or missing in status
        assert screen.query_one("#path", Input).value == "/tmp/typed"  # not used
        await pilot.press("w")
        await wait_for(pilot, lambda: isinstance(app.screen, LiveScreen), 5, "the live screen")
        assert app.screen.port == missing
        before = len(scans)
        await pilot.press("d")
        await wait_for(pilot, lambda: isinstance(app.screen, ConnectScreen), 5, "the connect screen")
        await wait_for(pilot, lambda: len(scans) > before, 5, "a rescan on return")
        assert screen.query_one("#ports", DataTable).has_focus
        assert str(screen.query_one("#connect-status").render()).startswith("disconnected from")
