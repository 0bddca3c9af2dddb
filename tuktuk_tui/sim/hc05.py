"""A simulated HC-05 in AT mode on a pseudo-terminal, for ``tuktuk hc05 setup`` without a module.

Two firmware dialects are modelled, the two that HC-05 boards commonly ship with:

``2.0-20100601`` (the original CSR BC417 firmware)
    A command is executed only when its ``\\r\\n`` arrives; a bare ``\\n`` is not a line end.
    ``AT+PSWD=1234`` sets the PIN; a quoted ``AT+PSWD="1234"`` is taken literally, quotes
    included (a PIN nobody can type). The PIN reads back as ``+PSWD:1234``. Answers end in
    ``\\r\\n``.
``3.0-20170601`` (the later clone firmware)
    Either ``\\r\\n`` or ``\\n`` ends a command. The PIN must be quoted,
    ``AT+PSWD="1234"``; the unquoted form answers ``ERROR:(0)``. The PIN reads back as
    ``+PIN:"1234"``. Answers end in a bare ``\\n`` only.

Both answer ``ERROR:(0)`` to an unknown command and keep the values they accept; a module in
data mode (``mode="data"``) answers nothing at all, like a real one powered up without KEY.
The behaviour is our reading of the HC-05 AT command notes; it is what the tests check the
setup against, not a proof that every real board answers this way.

Examples
--------
>>> module = SimulatedHC05("3.0-20170601")
>>> module.answer("AT+VERSION?")
'+VERSION:3.0-20170601\\nOK\\n'
>>> module.answer("AT+PSWD=1234")
'ERROR:(0)\\n'
"""

from __future__ import annotations

import os
import select
import threading
import tty

__all__ = ["DIALECTS", "SimulatedHC05", "AtResponder"]

#: The firmware versions modelled, as ``AT+VERSION?`` reports them.
DIALECTS = ("2.0-20100601", "3.0-20170601")

#: Baud rates AT+UART accepts (HC-05 AT command set).
_BAUDS = (4800, 9600, 19200, 38400, 57600, 115200, 230400, 460800, 921600, 1382400)


class SimulatedHC05:
    """The state and the answers of one HC-05 in AT mode (no I/O; see :class:`AtResponder`).

    Parameters
    ----------
    version : str
        One of :data:`DIALECTS`.
    name, pin, uart : str
        Factory values: ``HC-05``, ``1234``, ``9600,0,0``.
    """

    def __init__(self, version: str = DIALECTS[0], *, name: str = "HC-05", pin: str = "1234",
                 uart: str = "9600,0,0", reports: str | None = None) -> None:
        if version not in DIALECTS:
            raise ValueError(f"unknown HC-05 firmware {version!r}; one of {DIALECTS}")
        self.version = version
        #: What ``AT+VERSION?`` answers (default ``version``; another string models a
        #: firmware the setup does not know that behaves like ``version``).
        self.reports = reports or version
        self.name = name
        self.pin = pin
        self.uart = uart
        #: Every command received, in order (what the tests inspect).
        self.commands: list[str] = []

    @property
    def new_firmware(self) -> bool:
        """Whether this is the 3.0 dialect (quoted PIN, ``\\n`` line ends)."""
        return self.version.startswith("3.")

    @property
    def eol(self) -> str:
        """The line end of the answers."""
        return "\n" if self.new_firmware else "\r\n"

    def _lines(self, *lines: str) -> str:
        return "".join(line + self.eol for line in lines)

    def answer(self, command: str) -> str:
        """The module's answer to one command line (without its line end)."""
        self.commands.append(command)
        cmd = command.strip()
        upper = cmd.upper()
        error = self._lines("ERROR:(0)")
        if upper == "AT":
            return self._lines("OK")
        if upper == "AT+VERSION?":
            return self._lines(f"+VERSION:{self.reports}", "OK")
        if upper == "AT+NAME?":
            return self._lines(f"+NAME:{self.name}", "OK")
        if upper == "AT+PSWD?":
            shown = f'+PIN:"{self.pin}"' if self.new_firmware else f"+PSWD:{self.pin}"
            return self._lines(shown, "OK")
        if upper == "AT+UART?":
            return self._lines(f"+UART:{self.uart}", "OK")
        if upper.startswith("AT+NAME="):
            value = cmd[len("AT+NAME="):]
            if not value:
                return self._lines("ERROR:(4)")
            if len(value) > 32:
                return self._lines("ERROR:(3)")
            self.name = value
            return self._lines("OK")
        if upper.startswith("AT+PSWD="):
            return self._set_pin(cmd[len("AT+PSWD="):])
        if upper.startswith("AT+UART="):
            parts = cmd[len("AT+UART="):].split(",")
            if (len(parts) != 3 or not all(p.isdigit() for p in parts)
                    or int(parts[0]) not in _BAUDS or parts[1] not in "01"
                    or parts[2] not in "012"):
                return error
            self.uart = ",".join(parts)
            return self._lines("OK")
        return error

    def _set_pin(self, value: str) -> str:
        if self.new_firmware:
            # 3.0: only the quoted form is a PIN
            if len(value) < 2 or value[0] != '"' or value[-1] != '"':
                return self._lines("ERROR:(0)")
            value = value[1:-1]
        # 2.0 keeps whatever follows '=', quotes included
        if not value:
            return self._lines("ERROR:(10)")
        if len(value) > 16:
            return self._lines("ERROR:(F)")
        self.pin = value
        return self._lines("OK")

    def split_commands(self, buffer: str) -> tuple[list[str], str]:
        """Complete command lines in ``buffer`` and the unfinished rest, as this firmware reads.

        2.0 ends a command only at ``\\r\\n``; 3.0 at ``\\n`` (a ``\\r`` before it dropped).
        """
        sep = "\n" if self.new_firmware else "\r\n"
        *done, rest = buffer.split(sep)
        if self.new_firmware:
            done = [line.rstrip("\r") for line in done]
        return done, rest


class AtResponder:
    """A :class:`SimulatedHC05` answering on a pty; :attr:`port` is the path to open.

    ``mode="data"`` models a module not in AT mode: bytes are read and never answered.
    Use as a context manager, or :meth:`start` / :meth:`stop`.
    """

    def __init__(self, module: SimulatedHC05, *, mode: str = "at") -> None:
        self.module = module
        self.mode = mode
        self._master, slave = os.openpty()
        tty.setraw(slave)  # no echo, no line editing: the bytes reach the module as sent
        self.port = os.ttyname(slave)
        self._slave = slave  # held open so the pty does not hang up between client opens
        self._stop = threading.Event()
        self._thread = threading.Thread(target=self._serve, name="hc05-at", daemon=True)

    def start(self) -> "AtResponder":
        """Start answering."""
        self._thread.start()
        return self

    def _serve(self) -> None:
        buffer = ""
        while not self._stop.is_set():
            ready, _, _ = select.select([self._master], [], [], 0.05)
            if not ready:
                continue
            try:
                data = os.read(self._master, 1024)
            except OSError:
                return
            if self.mode != "at":
                continue
            buffer += data.decode("ascii", errors="replace")
            lines, buffer = self.module.split_commands(buffer)
            for line in lines:
                os.write(self._master, self.module.answer(line).encode("ascii"))

    def stop(self) -> None:
        """Stop answering and close the pty."""
        self._stop.set()
        if self._thread.is_alive():
            self._thread.join(timeout=2.0)
        for fd in (self._master, self._slave):
            try:
                os.close(fd)
            except OSError:  # already closed
                pass

    def __enter__(self) -> "AtResponder":
        return self.start()

    def __exit__(self, *exc) -> None:
        self.stop()
