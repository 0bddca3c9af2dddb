"""The pair flow in the app, driven with Textual's Pilot: connect screen ``p``, scan, a wrong PIN,
the right one, then the live screen streaming over ``bt://`` (BlueZ mocked on a private bus,
the module's serial side a real ``tuktuk simulate`` pty)."""

from __future__ import annotations

import os
import subprocess
import sys

import pytest

from tuktuk_tui.ui.app import AppOptions, TuktukApp
from tuktuk_tui.ui.screens.connect import ConnectScreen
from tuktuk_tui.ui.screens.pair import PairScreen

from tests.support import wait_for

HC05 = "98:D3:31:F5:12:34"


def _status(screen) -> str:
    return str(screen.query_one("#pair-status").render())


@pytest.fixture
def options(tmp_path):
    return AppOptions(recordings_dir=tmp_path / "recordings", disk_free=lambda _p: 12_345_678_901,
                      list_ports=lambda: [])


@pytest.fixture
def module_stream(tmp_path):
    """``tuktuk simulate`` on a pty: the HC-05's serial side."""
    link = tmp_path / "ttyHC05"
    proc = subprocess.Popen(
        [sys.executable, "-m", "tuktuk_tui", "simulate", "--link", str(link), "--duration", "60"],
        stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
        env=dict(os.environ, PYTHONUNBUFFERED="1"))
    assert proc.stdout.readline().strip() == str(link)
    yield str(link)
    proc.kill()
    proc.wait(5)


async def test_scan_lists_the_module_first_and_marked(bluez, options, monkeypatch):
    from rich.markup import escape

    monkeypatch.setattr(PairScreen, "scan_s", 1.0)
    bluez.add_other("11:22:33:44:55:66", "Pixel [b]7[/b]")  # a name is data, not markup
    bluez.add_hc05()
    app = TuktukApp(options)
    async with app.run_test(size=(80, 24)) as pilot:
        assert isinstance(app.screen, ConnectScreen)
        await pilot.press("p")
        screen = app.screen
        assert isinstance(screen, PairScreen)
        await wait_for(pilot, lambda: "2 device(s), 1 HC-05" in _status(screen), 15, "the scan")
        assert [d.address for d in screen.devices] == [HC05, "11:22:33:44:55:66"]
        table = screen.query_one("#devices")
        assert table.get_row_at(0)[:2] == ["HC-05", HC05]
        assert table.get_row_at(1)[2] == escape("Pixel [b]7[/b]")
        await pilot.press("escape")
        await pilot.pause()
        assert isinstance(app.screen, ConnectScreen)
        assert not bluez.device()["Paired"]


async def test_wrong_pin_then_right_pin_then_live(bluez, module_stream, options, monkeypatch):
    from tuktuk_tui.ui.screens.live import LiveScreen

    monkeypatch.setattr(PairScreen, "scan_s", 1.0)
    bluez.add_hc05(pin="4321")
    bluez.SetSerialPeer(HC05, module_stream)
    app = TuktukApp(options)
    async with app.run_test(size=(80, 24)) as pilot:
        await pilot.press("p")
        screen = app.screen
        await wait_for(pilot, lambda: "enter pairs" in _status(screen), 15, "the scan")
        await pilot.press("enter")  # the factory PIN 1234 in the field: wrong for this one
        await wait_for(pilot, lambda: "wrong PIN 1234" in _status(screen), 15, "the refusal")
        assert app.screen is screen and not bluez.device()["Paired"]
        screen.query_one("#pin").value = "4321"
        await pilot.press("enter")
        await wait_for(pilot, lambda: isinstance(app.screen, LiveScreen), 15, "the live screen")
        live = app.screen
        assert live.port == f"bt://{HC05}"
        await wait_for(pilot, lambda: live.feed.ring is not None and live.feed.ring.total > 250, 30,
                    "a second of samples over bt://")
        assert bluez.device()["Paired"] and bluez.device()["Trusted"]
        await pilot.press("d")
        await pilot.pause()
        assert isinstance(app.screen, ConnectScreen)
        assert app.screen.query_one("#path").value == f"bt://{HC05}"


async def test_adapter_off_is_one_line_and_escape_goes_back(bluez, options, monkeypatch):
    monkeypatch.setattr(PairScreen, "scan_s", 1.0)
    bluez.SetPowered("hci0", False)
    app = TuktukApp(options)
    async with app.run_test(size=(80, 24)) as pilot:
        await pilot.press("p")
        screen = app.screen
        await wait_for(pilot, lambda: "is off" in _status(screen), 15, "the adapter message")
        assert "power on" in _status(screen)
        await pilot.press("escape")
        await pilot.pause()
        assert isinstance(app.screen, ConnectScreen)


async def test_no_bluez_is_one_line(system_bus, options):
    app = TuktukApp(options)
    async with app.run_test(size=(80, 24)) as pilot:
        await pilot.press("p")
        screen = app.screen
        await wait_for(pilot, lambda: "BlueZ is not running" in _status(screen), 15, "the message")
