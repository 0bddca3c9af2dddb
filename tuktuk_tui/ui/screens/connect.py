"""The connect screen: pick a detected port, type a path or URL, start the virtual tuk-tuk, or
open a recording.

Ports come from :func:`tuktuk_tui.device.link.list_ports` in a thread worker (listing Bluetooth ports
takes ≈2.5 s each on Windows), Bluetooth/HC-05 ports marked. The virtual tuk-tuk
is ``tuktuk simulate`` in a subprocess writing to a pseudo-terminal, so the app then connects to
that pty through the very same link, decoder and recorder as to the HC-05.
"""

from __future__ import annotations

import os
from dataclasses import dataclass

from textual import work
from textual.app import ComposeResult
from textual.binding import Binding
from textual.containers import Horizontal, Vertical
from textual.message import Message
from textual.widgets import DataTable, Header, Input, Label

from tuktuk_tui.errors import InputError
from tuktuk_tui.safe_text import literal, printable
from tuktuk_tui.ui.screens.base import WorkerScreen
from tuktuk_tui.ui.widgets.key_footer import KeyFooter

__all__ = ["BAUD_RATES", "ConnectScreen", "PortRow", "port_rows", "port_cells"]

#: HC-05 data-mode rates worth offering (115200 is the design rate; 9600 and
#: 38400 are factory defaults of different batches).
BAUD_RATES = (115200, 9600, 38400, 57600, 230400)


@dataclass(frozen=True)
class PortRow:
    """One detected port as the table shows it."""

    device: str
    description: str
    bluetooth: bool
    hc05: bool

    @property
    def kind(self) -> str:
        """``HC-05`` / ``Bluetooth`` / ``serial``: what the engineer looks for."""
        return "HC-05" if self.hc05 else "Bluetooth" if self.bluetooth else "serial"


def port_rows(ports) -> list[PortRow]:
    """Convert the link module's port records into table rows, HC-05 and Bluetooth first."""
    rows = []
    for port in ports:
        device = str(getattr(port, "device", port))
        description = str(getattr(port, "description", "") or "")
        bluetooth = bool(getattr(port, "bluetooth", getattr(port, "is_bluetooth", False)))
        # macOS names it /dev/cu.HC-05*, Linux describes it "HC-05" after pairing
        hc05 = any(tag in f"{device} {description}".lower() for tag in ("hc-05", "hc05"))
        rows.append(PortRow(device, description, bluetooth or hc05, hc05))
    return sorted(rows, key=lambda r: (not r.hc05, not r.bluetooth, r.device))


_KIND_WIDTH = len("Bluetooth")
#: Columns the table itself takes: one cell padding either side of each of the three columns,
#: the vertical scrollbar (kept free even when the list is short, so nothing shifts when a
#: port appears) and the body's padding.
_TABLE_CHROME = 3 * 2 + 2 + 2


def _shorten_middle(text: str, width: int) -> str:
    """``text`` in ``width`` cells, the middle replaced by ``…``: a device path's start says
    what it is (``/dev/serial/by-id/usb-FTDI``) and its end which one (``-if00-port0``)."""
    if len(text) <= width:
        return text
    if width <= 1:
        return "…"[:width]
    head = width // 2
    tail = width - 1 - head
    return text[:head] + "…" + (text[-tail:] if tail else "")


def _shorten_end(text: str, width: int) -> str:
    """``text`` in ``width`` cells, cut at the end with ``…``."""
    return text if len(text) <= width else text[: max(0, width - 1)] + "…"


def port_cells(rows: list[PortRow], width: int) -> tuple[tuple[int, int, int],
                                                           list[tuple[str, str, str]]]:
    """Column widths (device, kind, description) and the cells of ``rows`` for a terminal
    ``width`` columns wide, so that all three columns show whole.

    The kind is never shortened; the device path gets the room it needs up to half of
    what is left (shortened in the middle beyond), the description the rest (shortened at its
    end). Cells are printable text already (:func:`tuktuk_tui.safe_text.printable`).

    Examples
    --------
    >>> row = PortRow("/dev/serial/by-id/usb-FTDI_FT232R_USB_UART_A50285BI-if00-port0",
    ...               "FT232R USB UART - FTDI serial converter, a long description", False, False)
    >>> widths, cells = port_cells([row], 80)
    >>> sum(widths) <= 80 - 10, cells[0][0]
    (True, '/dev/serial/by-…5BI-if00-port0')
    """
    devices = [printable(r.device) for r in rows]
    descriptions = [printable(r.description) for r in rows]
    room = max(20, width - _TABLE_CHROME - _KIND_WIDTH)
    need_device = max([len("device"), *map(len, devices)])
    need_description = max([len("description"), *map(len, descriptions)])
    device_w = min(need_device, max(room - need_description, room // 2))
    description_w = min(need_description, room - device_w)
    cells = [(_shorten_middle(d, device_w), r.kind, _shorten_end(t, description_w))
             for d, r, t in zip(devices, rows, descriptions)]
    return (device_w, _KIND_WIDTH, description_w), cells


class ConnectScreen(WorkerScreen):
    """Where the app starts (``tuktuk``)."""

    TITLE = "Connect"
    BINDINGS = [
        # priority: the ports table (focused) takes enter itself, and the footer would then
        # not show the screen's main key; the typed path connects the same way
        Binding("enter", "connect", "Connect", priority=True),
        Binding("v", "virtual", "Virtual"),
        Binding("p", "pair", "Pair"),
        Binding("o", "recordings", "Recordings"),
        Binding("r", "refresh", "Rescan"),
        Binding("slash", "edit_path", "Path/URL"),
        Binding("b", "cycle_baud", "Baud"),
        Binding("w", "wait_for_port", "Wait for port", show=False),
        Binding("c", "resume", "Continue", show=False),
        Binding("escape", "focus_ports", "Ports", show=False),
    ]
    """One key per action; ``/`` moves into the path field, ``escape`` back to the list."""

    class PortsListed(Message):
        """The port scan finished."""

        def __init__(self, rows: list[PortRow], say: bool = True) -> None:
            super().__init__()
            self.rows = rows
            self.say = say
            """Whether to say how many were found (not over a "disconnected" line)."""

    class SimulatorStarted(Message):
        """``tuktuk simulate`` is running and writes to ``port``."""

        def __init__(self, port: str) -> None:
            super().__init__()
            self.port = port

    def __init__(self, *, name: str | None = None, id: str | None = None,
                 classes: str | None = None) -> None:
        super().__init__(name=name, id=id, classes=classes)
        self.baud = 115200
        self.rows: list[PortRow] = []
        self._live: tuple[str, bool] | None = None  # (port, virtual) of the live screen above
        self._missing: str | None = None  # the path refused as missing, for w
        self._resumable = None  # the interrupted recording c continues (recording/resume.py)

    def compose(self) -> ComposeResult:
        """Ports table, path field, baud and the hints."""
        yield Header(icon="")
        with Vertical(id="connect-body"):
            yield Label("Detected ports (HC-05 / Bluetooth first):", classes="section-title")
            yield DataTable(id="ports", cursor_type="row", zebra_stripes=True)
            with Horizontal(id="connect-manual"):
                yield Label("Path or URL ", classes="field-label")
                yield Input(placeholder="/dev/rfcomm0, COM5, socket://host:port, loop://",
                            id="path")
                yield Label(f" baud {self.baud}", id="baud")
            yield Label(
                "enter connects the highlighted port (or the typed path). "
                "v starts the virtual tuk-tuk; o opens a recording.",
                id="connect-hint",
            )
            yield Label("", id="connect-status")
            yield Label("", id="connect-resume")
        yield KeyFooter(compact=True)

    def on_mount(self) -> None:
        """Columns, then scan."""
        table = self.query_one("#ports", DataTable)
        table.focus()
        self._fill_ports()
        self.action_refresh()
        opts = self.app.options
        if opts.port:
            self.query_one("#path", Input).value = opts.port
        if opts.baud:
            self.baud = opts.baud
            self.query_one("#baud", Label).update(f" baud {self.baud}")
        self.offer_resume()
        if opts.resume:
            self.action_resume(connect=False)
        if opts.open_recording is None and (opts.virtual or opts.port):
            # --virtual / --port: connect once, after this screen has been drawn
            self.set_timer(0.05, self.action_virtual if opts.virtual else self.action_connect)

    # -- continuing an interrupted recording ----------------------------------------------------
    def offer_resume(self) -> None:
        """Show ``c`` with the newest interrupted recording, or nothing when there is none."""
        from tuktuk_tui.recording.resume import resumable

        self._resumable = resumable(self.app.options.recordings_dir)
        offer = self.query_one("#connect-resume", Label)
        offer.display = self._resumable is not None
        if self._resumable is not None:
            info = self._resumable
            # the folder, plan and route go on: the prompt fits 80 columns with the name
            offer.update(literal(f"c continues {info.path.name} ({info.laps} laps, "
                                 "interrupted)"))

    def action_resume(self, connect: bool = True) -> None:
        """Continue the interrupted recording on the port enter would open (or v's)."""
        if self._resumable is None:
            self.status("no interrupted recording to continue: enter starts a new one")
            return
        try:
            line = literal(self.app.field_test.prepare_resume(self._resumable.path))
        except InputError as exc:
            self.status(str(exc))
            return
        self.status(str(line))
        self.query_one("#connect-resume", Label).update(line)  # stays over the port scan's
        if connect and (self.rows or self.query_one("#path", Input).value.strip()):
            self._connect()

    # -- ports ---------------------------------------------------------------------------------
    def action_refresh(self) -> None:
        """Scan the serial ports again."""
        self.status("scanning ports…")
        self._scan_ports()

    @work(thread=True, exclusive=True, exit_on_error=False, group="ports")
    def _scan_ports(self, say: bool = True) -> None:
        from tuktuk_tui.device.link import list_ports

        lister = self.app.options.list_ports or list_ports
        self.post_message(self.PortsListed(port_rows(lister()), say))

    def on_connect_screen_ports_listed(self, message: PortsListed) -> None:
        """Fill the table."""
        self.rows = message.rows
        self._fill_ports()
        if message.say:
            self.status(f"{len(message.rows)} port(s) found" if message.rows else
                        "no serial port found: pair the HC-05, type a path, or press v")

    def _fill_ports(self) -> None:
        """The table's columns sized to the terminal and its rows shortened to them: a
        DataTable sizes columns to their longest cell and scrolls sideways, which cut the
        kind and description off at 80 columns for a long device path."""
        table = self.query_one("#ports", DataTable)
        widths, cells = port_cells(self.rows, self.app.size.width)
        cursor = table.cursor_row
        table.clear(columns=True)
        for name, width in zip(("device", "kind", "description"), widths):
            table.add_column(name, width=width)
        for device, kind, description in cells:
            table.add_row(literal(device), kind, literal(description))
        if self.rows:
            table.move_cursor(row=min(max(cursor, 0), len(self.rows) - 1))

    def on_resize(self) -> None:
        """Refit the ports table to the new width."""
        self._fill_ports()

    def status(self, text: str) -> None:
        """One status line under the form."""
        self.query_one("#connect-status", Label).update(literal(text))

    # -- actions -------------------------------------------------------------------------------
    def action_focus_ports(self) -> None:
        """Back to the ports list from the path field."""
        self.set_focus(self.query_one("#ports", DataTable))

    def action_edit_path(self) -> None:
        """Type a path or URL.

        Focus is set at once (``Widget.focus`` defers it), so keys typed right after ``/``
        (a pasted path, tmux send-keys) land in the field, not on the screen's bindings.
        """
        self.set_focus(self.query_one("#path", Input))

    def action_cycle_baud(self) -> None:
        """Next baud rate."""
        i = BAUD_RATES.index(self.baud) if self.baud in BAUD_RATES else -1
        self.baud = BAUD_RATES[(i + 1) % len(BAUD_RATES)]
        self.query_one("#baud", Label).update(f" baud {self.baud}")

    def chosen_port(self, typed: bool | None = None) -> str:
        """The port to open: from the path field when it has focus (or ``typed``), else the
        highlighted row; InputError when there is none."""
        path = self.query_one("#path", Input)
        if typed is None:
            typed = path.has_focus or not self.rows
        if typed:
            value = path.value.strip()
            if value:
                return value
            if path.has_focus:
                raise InputError("type a path or URL first (escape: back to the ports)")
        table = self.query_one("#ports", DataTable)
        if self.rows and 0 <= table.cursor_row < len(self.rows):
            return self.rows[table.cursor_row].device
        raise InputError("no port chosen: highlight a port, type a path after '/', or press v")

    def on_input_submitted(self, event: Input.Submitted) -> None:
        """Enter in the path field connects."""
        event.stop()
        self.action_connect()

    def on_data_table_row_selected(self, event: DataTable.RowSelected) -> None:
        """Enter on a row connects (DataTable consumes enter itself)."""
        event.stop()
        self.action_connect()

    def action_connect(self) -> None:
        """Open the live screen on the chosen port."""
        path = self.query_one("#path", Input)
        if path.has_focus:
            # enter is a priority binding: it runs before the field has taken the keys
            # queued for it just before (a paste then enter, a fast burst), which read as an
            # empty field and connected the highlighted port; read it after them
            path.call_later(self._connect)
            return
        self._connect()

    def _connect(self, wait: bool = False) -> None:
        try:
            port = self.chosen_port(typed=True if wait else None)
        except InputError as exc:
            self.status(str(exc))
            return
        if not wait and "://" not in port and not os.path.exists(port):
            # a live screen on a path that does not exist would retry for ever
            self.status(f"{port} does not exist: check 'tuktuk ports', or w waits for it")
            self._missing = port
            return
        self.open_live(port, virtual=False)

    def action_wait_for_port(self) -> None:
        """Open the live screen on the missing port anyway: it connects when the port
        appears (an HC-05 bound later, a simulator started after)."""
        port, self._missing = self._missing, None
        if port is None:
            self.status("w waits for a port that does not exist yet: type its path first")
            return
        self.query_one("#path", Input).value = port
        self._connect(wait=True)

    def open_live(self, port: str, *, virtual: bool) -> None:
        """Push the live screen for ``port``."""
        from tuktuk_tui.ui.screens.live import LiveScreen

        self.status(f"connecting to {port} at {self.baud} baud…")
        self._live = (port, virtual)
        self.app.push_screen(LiveScreen(port, baud=self.baud, virtual=virtual))

    def on_screen_resume(self) -> None:
        """Back from the live screen (d): say so, and stop the virtual tuk-tuk it drove (each
        ``v`` starts its own ``tuktuk simulate``; none outlives its live screen)."""
        if self._live is None:
            return
        (port, virtual), self._live = self._live, None
        note = ""
        simulator = getattr(self.app, "simulator", None)
        if virtual and simulator is not None:
            simulator.stop()
            self.app.simulator = None
            note = "; the virtual tuk-tuk stopped"
        self.set_focus(self.query_one("#ports", DataTable))
        self.offer_resume()  # the recording just closed is not offered; a crashed one is
        self._scan_ports(say=False)  # ports come and go while the live screen ran
        self.status(f"disconnected from {port}{note}. enter connects, v starts the virtual one")

    def action_virtual(self) -> None:
        """Start ``tuktuk simulate`` on a pty and connect to it."""
        self.status("starting the virtual tuk-tuk…")
        self._start_simulator()

    @work(thread=True, exclusive=True, exit_on_error=False, group="simulator")
    def _start_simulator(self) -> None:
        from tuktuk_tui.ui.screens.simulator import Simulator

        simulator = Simulator.start(extra_args=self.app.options.simulate_args)
        self.app.simulator = simulator
        self.post_message(self.SimulatorStarted(simulator.port))

    def on_connect_screen_simulator_started(self, message: SimulatorStarted) -> None:
        """The pty exists: connect like to any port."""
        self.open_live(message.port, virtual=True)

    def worker_failed(self, worker, error: BaseException) -> None:
        """Shown on the status line too (the app already notified)."""
        self.status(f"{worker.group}: {error}")

    def action_pair(self) -> None:
        """Scan and pair an HC-05 (screens/pair.py); connect to it over bt:// once paired."""
        from tuktuk_tui.ui.screens.pair import PairScreen

        def paired(url: str | None) -> None:
            if url:
                self.query_one("#path", Input).value = url
                self.open_live(url, virtual=False)

        self.app.push_screen(PairScreen(), paired)

    def action_recordings(self) -> None:
        """Browse recordings."""
        from tuktuk_tui.ui.screens.recordings import RecordingsScreen

        self.app.push_screen(RecordingsScreen())
