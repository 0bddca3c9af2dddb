"""The serial link: port discovery (HC-05/Bluetooth marked), reads with a timeout, loss detection.

Any pyserial URL works (``serial_for_url``): a device path (``/dev/rfcomm0``,
``/dev/cu.HC-05-DevB``, ``COM5``, a pty ``/dev/pts/N``), ``loop://``, ``socket://host:port``.
Reads always have a timeout (≈0.1 s) so the reader notices a stop request; a link is *lost*
when the port raises an error **or** stays silent for longer than ``silence_s`` (a Bluetooth
drop does not always close the port: an rfcomm device stays open and silent).
:class:`Backoff` spaces
the reconnect attempts.

Examples
--------
>>> link = SerialLink("loop://", silence_s=1.0)
>>> link.open()
>>> link.write(b"abc")
>>> link.read()
b'abc'
>>> link.close()
"""

from __future__ import annotations

import os
import re
import time
from dataclasses import asdict, dataclass

from tuktuk_tui.errors import InputError
from tuktuk_tui.device.protocol import BAUD_RATE

__all__ = [
    "PortInfo",
    "LinkError",
    "LinkLost",
    "SerialLink",
    "Backoff",
    "list_ports",
    "rank_ports",
    "is_bluetooth",
]

_READ_TIMEOUT_S = 0.1
_READ_MAX = 65536


class LinkError(Exception):
    """The port could not be opened (missing, busy, permission)."""


class LinkLost(LinkError):
    """An open port failed or went silent; close it and reconnect."""


@dataclass(frozen=True)
class PortInfo:
    """One serial port as listed by :func:`list_ports`."""

    device: str
    description: str
    hwid: str
    kind: str  # "bluetooth", "usb", "serial"
    bluetooth: bool

    def as_dict(self) -> dict:
        """Plain dict for ``--json``."""
        return asdict(self)


def is_bluetooth(device: str, description: str = "", hwid: str = "") -> bool:
    """Whether a port is likely an HC-05 / Bluetooth SPP link.

    Linux ``/dev/rfcomm*``; macOS ``/dev/cu.HC-05*`` (or any name with HC-05/HC-06 or
    Bluetooth); Windows "Standard Serial over Bluetooth link" with a ``BTHENUM`` hwid.
    """
    name = os.path.basename(device).lower()
    text = f"{description} {hwid}".lower()
    return (
        name.startswith("rfcomm")
        or "hc-05" in name or "hc-06" in name or "hc05" in name
        or "bluetooth" in name
        or hwid.upper().startswith("BTHENUM")
        or "bluetooth" in text
        or "hc-05" in text
    )


def list_ports() -> list[PortInfo]:
    """Serial ports on this machine, Bluetooth/HC-05 first.

    Uses pyserial's ``list_ports.comports`` (which may take ≈2.5 s per Bluetooth port on
    Windows: call it from a worker thread). Stale ``/dev/rfcomm*`` nodes are listed too, since
    pyserial reports them with hwid "n/a".
    """
    from serial.tools import list_ports as _lp

    return rank_ports((p.device, p.description or "", p.hwid or "", getattr(p, "vid", None))
                      for p in _lp.comports(include_links=True))


_BT_MAC = re.compile(r"&([0-9A-F]{12})_", re.I)


def rank_ports(raw) -> list[PortInfo]:
    """Turn ``(device, description, hwid, vid)`` rows into sorted :class:`PortInfo`.

    Bluetooth first, then USB, then the rest. On macOS a ``/dev/tty.X`` twin of a
    ``/dev/cu.X`` is left out (``cu.*`` opens without waiting for carrier detect). On Windows each paired module
    has two "Standard Serial over Bluetooth link" ports; the incoming one (a zero address in
    its hwid) is labelled so and listed after the outgoing one, which is the one to open.
    """
    rows = []
    seen = set()
    for device, description, hwid, vid in raw:
        if device in seen:
            continue
        seen.add(device)
        rows.append((device, "" if description == "n/a" else description, hwid, vid))
    devices = {r[0] for r in rows}
    ports = []
    for device, description, hwid, vid in rows:
        base = os.path.basename(device)
        if base.startswith("tty.") and device.replace("/tty.", "/cu.", 1) in devices:
            continue
        bt = is_bluetooth(device, description, hwid)
        incoming = False
        if hwid.upper().startswith("BTHENUM"):
            mac = _BT_MAC.search(hwid)
            incoming = mac is not None and int(mac.group(1), 16) == 0
            if incoming:
                description = (description + " " if description else "") + \
                    "(incoming: open the outgoing port)"
        if base.endswith(".Bluetooth-Incoming-Port"):
            incoming = True  # macOS's own serial service on every Mac: never the module
        kind = "bluetooth" if bt else ("usb" if vid else "serial")
        ports.append((incoming, PortInfo(device, description, hwid, kind, bt)))
    ports.sort(key=lambda ip: (not ip[1].bluetooth, ip[0], ip[1].kind != "usb", ip[1].device))
    return [p for _, p in ports]


class Backoff:
    """Reconnect delays: ``initial``, doubling up to ``maximum``; :meth:`reset` on success.

    The ceiling is short on purpose: the firmware streams on while the link is away, and
    every second the host waits after the port is back loses another 250 frames, while a
    failed open of a missing device costs next to nothing (an rfcomm connect attempt blocks
    in the open itself, so a short ceiling does not hammer the radio).
    """

    def __init__(self, initial: float = 0.2, maximum: float = 1.0):
        self.initial = float(initial)
        self.maximum = float(maximum)
        self._next = self.initial
        self.attempts = 0

    def next(self) -> float:
        """The delay before the next attempt."""
        delay = self._next
        self._next = min(self.maximum, self._next * 2.0)
        self.attempts += 1
        return delay

    def reset(self) -> None:
        """The link is up again."""
        self._next = self.initial
        self.attempts = 0


class SerialLink:
    """A serial port or pyserial URL, read with a timeout, with silence detection.

    Parameters
    ----------
    url : str
        Device path or pyserial URL.
    baudrate : int
        115200 for the tuktuk firmware (the HC-05 set to 115200 in AT mode).
    silence_s : float
        Raise :class:`LinkLost` when no byte arrived for this long (default 1 s = 250
        frame periods at 250 Hz; the firmware also sends a config frame every 2 s).
    timeout_s : float
        Read timeout; bounds how long :meth:`read` blocks.
    """

    def __init__(self, url: str, baudrate: int = BAUD_RATE, *, silence_s: float = 1.0,
                 timeout_s: float = _READ_TIMEOUT_S):
        url = str(url).strip()
        if not url:
            raise InputError("no port given; pick one from 'tuktuk ports' or type a path/URL")
        self.url = url
        self.baudrate = int(baudrate)
        self.silence_s = float(silence_s)
        self.timeout_s = float(timeout_s)
        self._serial = None
        self._last_rx = 0.0
        self.bytes_read = 0

    @property
    def is_open(self) -> bool:
        """Whether the port is open."""
        return self._serial is not None

    def open(self) -> None:
        """Open the port; raise :class:`LinkError` with the reason when it cannot be opened."""
        import serial

        self.close()
        if self.url.lower().startswith("bt://"):
            # the HC-05 without rfcomm bind: RFCOMM socket or BlueZ's profile (device/bt_link.py)
            from tuktuk_tui.device.bt_link import open_bt

            try:
                self._serial = open_bt(self.url, self.timeout_s)
            except (InputError, OSError) as exc:
                raise LinkError(str(exc)) from exc
            self._last_rx = time.monotonic()
            return
        try:
            self._serial = serial.serial_for_url(
                self.url, baudrate=self.baudrate, timeout=self.timeout_s, write_timeout=1.0,
            )
        except (serial.SerialException, OSError, ValueError) as exc:
            raise LinkError(f"cannot open {self.url}: {exc}") from exc
        self._last_rx = time.monotonic()

    def read(self) -> bytes:
        """Bytes that arrived, or ``b""`` after the timeout.

        Blocks at most about ``timeout_s`` for the first byte, then takes everything already
        waiting (no busy loop). Raises :class:`LinkLost` on a port error or a silence longer
        than ``silence_s``.
        """
        import serial

        ser = self._serial
        if ser is None:
            raise LinkLost(f"{self.url} is not open")
        try:
            data = ser.read(1)
            if data:
                waiting = ser.in_waiting
                if waiting:
                    data += ser.read(min(waiting, _READ_MAX))
        except (serial.SerialException, OSError) as exc:
            raise LinkLost(f"{self.url}: {exc}") from exc
        now = time.monotonic()
        if data:
            self._last_rx = now
            self.bytes_read += len(data)
            return data
        if now - self._last_rx > self.silence_s:
            raise LinkLost(f"{self.url}: silent for {now - self._last_rx:.1f} s")
        return b""

    def write(self, data: bytes) -> None:
        """Write bytes (tests with ``loop://``; the firmware needs no commands)."""
        import serial

        if self._serial is None:
            raise LinkLost(f"{self.url} is not open")
        try:
            self._serial.write(data)
        except (serial.SerialException, OSError) as exc:
            raise LinkLost(f"{self.url}: {exc}") from exc

    def close(self) -> None:
        """Close the port (safe to call twice)."""
        ser, self._serial = self._serial, None
        if ser is not None:
            try:
                ser.close()
            except OSError:  # a vanished device may fail to close; it is gone either way
                pass
