"""The connect screen's ports table at 80 columns: device, kind and description always show
whole as columns (long paths shortened in the middle, long descriptions at the end), never cut
off at the terminal's edge."""

from __future__ import annotations

from types import SimpleNamespace

from textual.widgets import DataTable

from tuktuk_tui.ui.app import TuktukApp
from tuktuk_tui.ui.screens.connect import ConnectScreen, PortRow, port_cells
from tests.support import wait_for
from tests.support.screen import screen_lines

LONG_DEVICE = "/dev/serial/by-id/usb-FTDI_FT232R_USB_UART_A50285BI-if00-port0"
LONG_DESCRIPTION = "FT232R USB UART - Future Technology Devices International serial converter"
PORTS = [
    SimpleNamespace(device=LONG_DEVICE, description=LONG_DESCRIPTION, bluetooth=False),
    SimpleNamespace(device="/dev/rfcomm0", description="HC-05 (tuk-tuk seat)",
                    bluetooth=True),
    SimpleNamespace(device="/dev/ttyACM0", description="Arduino Uno", bluetooth=False),
]


def test_cells_fit_80_columns_and_keep_both_ends_of_a_path():
    rows = [PortRow(LONG_DEVICE, LONG_DESCRIPTION, False, False)]
    widths, cells = port_cells(rows, 80)
    device, kind, description = cells[0]
    assert sum(widths) + 3 * 2 + 2 + 2 <= 80
    assert device.startswith("/dev/serial/by-") and device.endswith("-if00-port0")
    assert "…" in device and len(device) <= widths[0]
    assert kind == "serial"
    assert description.startswith("FT232R USB UART") and description.endswith("…")
    assert len(description) <= widths[2]


def test_short_cells_are_not_shortened():
    widths, cells = port_cells([PortRow("/dev/rfcomm0", "HC-05", True, True)], 80)
    assert cells == [("/dev/rfcomm0", "HC-05", "HC-05")]
    assert widths[0] == len("/dev/rfcomm0")


async def test_ports_table_columns_are_whole_at_80x24(options):
    options.list_ports = lambda: PORTS
    app = TuktukApp(options)
    async with app.run_test(size=(80, 24)) as pilot:
        screen = app.screen
        assert isinstance(screen, ConnectScreen)
        await wait_for(pilot, lambda: len(screen.rows) == 3, 5, "the port list")
        await pilot.pause()
        table = screen.query_one("#ports", DataTable)
        assert table.max_scroll_x == 0  # nothing hidden to the right
        lines = screen_lines(app)
        header = next(line for line in lines if "device" in line and "kind" in line)
        assert "description" in header
        by_kind = {kind: next(line for line in lines if f" {kind} " in line)
                   for kind in ("HC-05", "Bluetooth", "serial")}
        # HC-05 first, its description whole; the long path keeps its start and its end
        assert "/dev/rfcomm0" in by_kind["HC-05"]
        assert "HC-05 (tuk-tuk seat)" in by_kind["HC-05"]
        long_row = next(line for line in lines if "/dev/serial/by-" in line)
        assert "-if00-port0" in long_row and " serial " in long_row
        assert "FT232R USB UART" in long_row and "…" in long_row
        # enter still connects the whole path, not the shortened cell
        assert screen.rows[table.cursor_row].device == "/dev/rfcomm0"
        steps = [r.device for r in screen.rows].index(LONG_DEVICE)
        await pilot.press(*["down"] * steps)
        assert screen.chosen_port() == LONG_DEVICE
