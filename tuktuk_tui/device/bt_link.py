"""The ``bt://MAC[/channel]`` link: the HC-05's RFCOMM stream opened without ``rfcomm bind``.

:class:`tuktuk_tui.device.link.SerialLink` opens a ``bt://`` URL through :func:`open_bt`, and
opens it again the same way after a loss. Two paths, the first one that this machine has:

1. Python's own Bluetooth socket (``socket.AF_BLUETOOTH``, ``BTPROTO_RFCOMM``; CPython built
   with the BlueZ headers): connect to channel ``/channel`` (default 1, the HC-05's SPP).
2. BlueZ's profile API over D-Bus (:meth:`tuktuk_tui.device.bluetooth.BlueZ.open_serial`):
   BlueZ connects RFCOMM and passes the socket over. The D-Bus connection is kept in a small
   thread of its own for as long as the link is open, since BlueZ closes the link when the
   profile's owner leaves.

When neither works the error says how to fall back to a bound ``/dev/rfcomm0``. What either path
returns is a :class:`SocketPort`, which reads and writes like the pyserial port the link
otherwise holds (``read(n)`` with a timeout, ``in_waiting``, ``write``, ``close``).
"""

from __future__ import annotations

import asyncio
import fcntl
import select
import socket
import struct
import sys
import termios
import threading

from tuktuk_tui.device.bluetooth import BluetoothError, BlueZ, parse_bt_url

__all__ = ["SocketPort", "open_bt"]

#: The HC-05 offers its serial port profile on RFCOMM channel 1.
DEFAULT_CHANNEL = 1


class SocketPort:
    """A connected stream socket with pyserial's read/write/in_waiting/close.

    Parameters
    ----------
    sock : socket.socket
        The RFCOMM stream (or any connected stream socket).
    timeout : float
        Longest wait of :meth:`read` for the first byte.
    on_close : callable, optional
        Called once after the socket closed (ends the D-Bus keeper of the profile path).
    """

    def __init__(self, sock: socket.socket, timeout: float, on_close=None) -> None:
        self._sock = sock
        self.timeout = float(timeout)
        self._on_close = on_close

    def read(self, size: int = 1) -> bytes:
        """Up to ``size`` bytes, ``b""`` after the timeout; OSError once the module hung up."""
        ready, _, _ = select.select([self._sock], [], [], self.timeout)
        if not ready:
            return b""
        data = self._sock.recv(size)
        if not data:
            raise ConnectionResetError("the Bluetooth link was closed by the module")
        return data

    @property
    def in_waiting(self) -> int:
        """Bytes already received and not read."""
        raw = fcntl.ioctl(self._sock.fileno(), termios.FIONREAD, b"\0\0\0\0")
        return struct.unpack("i", raw)[0]

    def write(self, data: bytes) -> int:
        """Send all of ``data``."""
        self._sock.sendall(data)
        return len(data)

    def close(self) -> None:
        """Close the socket (and the profile keeper)."""
        sock, self._sock = self._sock, None
        if sock is not None:
            sock.close()
            if self._on_close is not None:
                self._on_close()


class _ProfileKeeper:
    """An asyncio loop in a thread that holds the BlueZ connection of one open link."""

    def __init__(self) -> None:
        self._loop = asyncio.new_event_loop()
        self._thread = threading.Thread(target=self._loop.run_forever, name="bt-profile",
                                        daemon=True)
        self._thread.start()
        self._bluez: BlueZ | None = None

    def open(self, address: str, timeout_s: float) -> socket.socket:
        """Connect the serial profile of ``address`` (a paired device); the socket."""
        async def connect():
            self._bluez = await BlueZ.connect()
            await self._bluez.adapter()
            device = await self._bluez.find(address)
            return await self._bluez.open_serial(device, timeout_s)

        future = asyncio.run_coroutine_threadsafe(connect(), self._loop)
        try:
            return future.result(timeout_s + 5.0)
        except TimeoutError as exc:
            future.cancel()
            self.close()
            raise BluetoothError(f"{address}: BlueZ did not connect the serial profile within "
                                 f"{timeout_s + 5.0:g} s") from exc
        except BaseException:
            self.close()
            raise

    def close(self) -> None:
        """Leave the bus and end the thread."""
        if self._bluez is not None:
            bluez, self._bluez = self._bluez, None
            try:
                asyncio.run_coroutine_threadsafe(bluez.close(), self._loop).result(5.0)
            except TimeoutError:  # the bus is stuck: the thread's end drops the connection
                pass
        self._loop.call_soon_threadsafe(self._loop.stop)
        self._thread.join(5.0)
        self._loop.close()


def open_bt(url: str, timeout_s: float, *, connect_timeout_s: float = 10.0) -> SocketPort:
    """Open ``bt://MAC[/channel]``; raise BluetoothError (what to do) when it cannot be opened."""
    address, channel = parse_bt_url(url)
    if hasattr(socket, "AF_BLUETOOTH") and hasattr(socket, "BTPROTO_RFCOMM"):
        sock = socket.socket(socket.AF_BLUETOOTH, socket.SOCK_STREAM, socket.BTPROTO_RFCOMM)
        sock.settimeout(connect_timeout_s)
        try:
            sock.connect((address, channel or DEFAULT_CHANNEL))
        except OSError as exc:
            sock.close()
            raise BluetoothError(
                f"cannot connect RFCOMM to {address} channel {channel or DEFAULT_CHANNEL}: "
                f"{exc}; pair it first ('tuktuk pair') and power the module") from exc
        sock.settimeout(None)
        return SocketPort(sock, timeout_s)
    if not sys.platform.startswith("linux"):
        raise BluetoothError("bt:// needs Python's Bluetooth socket or Linux's BlueZ: pair the "
                             "HC-05 in the system settings and open the port 'tuktuk ports' "
                             "lists first")
    keeper = _ProfileKeeper()
    try:
        sock = keeper.open(address, connect_timeout_s)
    except BluetoothError as exc:
        raise BluetoothError(f"{exc} (fallback: 'sudo rfcomm bind 0 {address} "
                             f"{channel or DEFAULT_CHANNEL}' and open /dev/rfcomm0)") from exc
    return SocketPort(sock, timeout_s, on_close=keeper.close)
