"""The pair screen: scan for the HC-05 through BlueZ, pair it with its PIN, connect over bt://.

Opened with ``p`` on the connect screen (Linux). The scan fills the table as devices answer,
HC-05/HC-06 and tuktuk-named modules first and marked; ``enter`` pairs the highlighted one
with the PIN in the field (1234 from the factory), trusts it, and closes the screen with its
``bt://MAC`` URL, which the connect screen opens like any port. Everything runs as async
workers on Textual's own loop (dbus-fast is an asyncio client), so the screen never blocks.
A failure (no BlueZ, adapter off, wrong PIN, module gone) is one line on the status label.
macOS and Windows pair in the system settings: the screen says so and the connect screen's
port list shows the paired port first.
"""

from __future__ import annotations

import sys

from rich.markup import escape
from textual import work
from textual.app import ComposeResult
from textual.binding import Binding
from textual.containers import Horizontal, Vertical
from textual.screen import Screen
from textual.widgets import DataTable, Header, Input, Label

from tuktuk_tui.errors import InputError
from tuktuk_tui.ui.widgets.key_footer import KeyFooter

__all__ = ["PairScreen"]

_OTHER_OS = ("{os}: pair the HC-05 in the system's Bluetooth settings (PIN 1234), then pick its "
             "port on the connect screen (listed first). escape goes back")


class PairScreen(Screen["str | None"]):
    """Scan, pair, trust; dismissed with the module's ``bt://MAC`` (or ``None``)."""

    TITLE = "Pair the HC-05"
    DEFAULT_CSS = """
    #pair-body { padding: 0 1; }
    #devices { height: 1fr; min-height: 4; }
    #pair-pin-row { height: 3; }
    #pair-pin-row .field-label { padding-top: 1; width: auto; }
    #pin { width: 16; }
    #pair-status { width: 100%; color: $warning; text-style: bold; }
    """
    BINDINGS = [
        Binding("enter", "pair", "Pair", priority=True),
        Binding("r", "rescan", "Rescan"),
        Binding("slash", "edit_pin", "PIN"),
        Binding("escape", "back", "Back"),
    ]

    #: Seconds of one scan (the HC-05 answers an inquiry within a few seconds).
    scan_s = 10.0

    def __init__(self, *, name: str | None = None, id: str | None = None,
                 classes: str | None = None) -> None:
        super().__init__(name=name, id=id, classes=classes)
        self.devices: list = []
        self._bluez = None
        self.paired_url: str | None = None

    def compose(self) -> ComposeResult:
        """Device table, PIN field, status."""
        yield Header(icon="")
        with Vertical(id="pair-body"):
            yield Label("Bluetooth devices (HC-05 first):", classes="section-title")
            yield DataTable(id="devices", cursor_type="row", zebra_stripes=True)
            with Horizontal(id="pair-pin-row"):
                yield Label("PIN ", classes="field-label")
                yield Input("1234", id="pin", max_length=16)
            yield Label("", id="pair-status")
        yield KeyFooter(compact=True)

    def on_mount(self) -> None:
        """Columns, then the first scan."""
        table = self.query_one("#devices", DataTable)
        table.add_columns("kind", "address", "name", "state")
        table.focus()
        if not sys.platform.startswith("linux"):
            self.status(_OTHER_OS.format(os="macOS" if sys.platform == "darwin" else "Windows"))
            return
        self.action_rescan()

    async def on_unmount(self) -> None:
        """Leave the bus."""
        if self._bluez is not None:
            bluez, self._bluez = self._bluez, None
            await bluez.close()

    def status(self, text: str) -> None:
        """One status line (device names are data: escaped for markup)."""
        self.query_one("#pair-status", Label).update(escape(text))

    async def _connect(self):
        from tuktuk_tui.device.bluetooth import BlueZ

        if self._bluez is None:
            self._bluez = await BlueZ.connect()
            await self._bluez.adapter()
        return self._bluez

    # -- scan -----------------------------------------------------------------------------------
    def action_rescan(self) -> None:
        """Scan again."""
        self.status("scanning… (power the module: its LED blinks fast)")
        self._scan()

    @work(exclusive=True, group="bluetooth", exit_on_error=False)
    async def _scan(self) -> None:
        try:
            bluez = await self._connect()
            devices = await bluez.scan(self.scan_s, on_devices=self._show)
        except InputError as exc:
            self.status(str(exc))
            return
        self._show(devices)
        found = sum(d.hc05 for d in devices)
        self.status(f"{len(devices)} device(s), {found} HC-05. enter pairs the highlighted one"
                    if devices else "nothing found: power the module, bring it closer, press r")

    def _show(self, devices) -> None:
        if [d.address for d in devices] == [d.address for d in self.devices] and all(
                a.paired == b.paired for a, b in zip(devices, self.devices)):
            return
        self.devices = list(devices)
        table = self.query_one("#devices", DataTable)
        row = table.cursor_row
        table.clear()
        for d in self.devices:
            state = "trusted" if d.trusted else "paired" if d.paired else ""
            table.add_row("HC-05" if d.hc05 else "", d.address, escape(d.name[:28]), state)
        if self.devices:
            table.move_cursor(row=min(max(row, 0), len(self.devices) - 1))

    # -- pair -----------------------------------------------------------------------------------
    def action_edit_pin(self) -> None:
        """Type the PIN."""
        self.set_focus(self.query_one("#pin", Input))

    def on_input_submitted(self, event: Input.Submitted) -> None:
        """Enter in the PIN field pairs."""
        event.stop()
        self.action_pair()

    def on_data_table_row_selected(self, event: DataTable.RowSelected) -> None:
        """Enter on a row pairs (DataTable consumes enter itself)."""
        event.stop()
        self.action_pair()

    def action_pair(self) -> None:
        """Pair the highlighted device with the PIN in the field."""
        pin = self.query_one("#pin", Input).value.strip()
        if not (pin.isdigit() and 4 <= len(pin) <= 16):
            self.status("the PIN is 4-16 digits (factory 1234): press / to edit it")
            return
        table = self.query_one("#devices", DataTable)
        if not self.devices or not 0 <= table.cursor_row < len(self.devices):
            self.status("no device highlighted: wait for the scan, or press r")
            return
        device = self.devices[table.cursor_row]
        self.status(f"pairing with {device.name or device.address}…")
        self._pair(device, pin)

    @work(exclusive=True, group="bluetooth", exit_on_error=False)
    async def _pair(self, device, pin: str) -> None:
        try:
            bluez = await self._connect()
            await bluez.pair(device, pin)
        except InputError as exc:
            self.status(str(exc))
            return
        self.paired_url = device.url
        self.status(f"paired and trusted {device.name or ''} {device.address}: connecting to "
                    f"{device.url}")
        self.dismiss(device.url)

    def action_back(self) -> None:
        """Back to the connect screen without a module."""
        self.dismiss(None)
