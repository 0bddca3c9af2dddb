"""Set an HC-05 up once over its AT mode: data baud, name and PIN, each verified by a query.

The HC-05 answers AT commands at 38400 baud 8N1 when it was powered up with KEY (EN) held
high; it then blinks slowly (about 2 s). Its data-mode rate must be 115200 for the tuktuk
firmware (``AT+UART=115200,0,0``; 230400 overflows the module's buffer). Two firmware
dialects are common and differ in the PIN syntax and the line ends:

* ``2.0-20100601``: ``AT+PSWD=1234``, read back as ``+PSWD:1234``; answers end in ``\\r\\n``.
* ``3.0-20170601``: ``AT+PSWD="1234"`` (quoted), read back as ``+PIN:"1234"``; answers end
  in ``\\n``.

Commands are always sent with ``\\r\\n`` (both dialects take it) and answers are split on any
line end. The dialect comes from ``AT+VERSION?``; an unknown version is tried in the 2.0 syntax
first, then in the 3.0 one, and the read-back decides.

Examples
--------
>>> parse_error("ERROR:(F)")
'ERROR:(F) PIN too long (16 characters at most)'
>>> pin_command("1234", "3.0-20170601")
'AT+PSWD="1234"'
"""

from __future__ import annotations

import re
import time
from dataclasses import dataclass, field

from tuktuk_tui.errors import InputError

__all__ = [
    "AT_BAUD",
    "UART_BAUDS",
    "AtError",
    "AtPort",
    "SetupReport",
    "parse_error",
    "pin_command",
    "setup",
    "check_setup_args",
]

#: AT mode is always 38400 baud 8N1, whatever the data-mode rate (HC-05 AT command set).
AT_BAUD = 38400
#: Rates ``AT+UART`` takes.
UART_BAUDS = (4800, 9600, 19200, 38400, 57600, 115200, 230400, 460800, 921600, 1382400)

#: HC-05 AT error codes (hex, as in ``ERROR:(F)``) and what they mean.
_ERRORS = {
    "0": "command not understood by this firmware",
    "3": "name too long (32 characters at most)",
    "4": "no name given",
    "F": "PIN too long (16 characters at most)",
    "10": "PIN empty",
}

_ENTER_AT = ("the HC-05 does not answer 'AT' at 38400 baud on {port}: it is not in AT mode. "
             "Unplug its power, hold the KEY/EN button (or tie KEY/EN to 3.3 V), power it "
             "again: the LED blinks slowly (every 2 s); then run this again")

_NAME_RE = re.compile(r"[A-Za-z0-9 _.\-]{1,32}")
_PIN_RE = re.compile(r"[0-9]{4,16}")


def parse_error(line: str) -> str:
    """``ERROR:(F)`` with its meaning appended (unknown codes as they are)."""
    m = re.fullmatch(r"ERROR:\((\w+)\)", line.strip())
    if not m:
        return line.strip()
    code = m.group(1).upper().lstrip("0") or "0"
    meaning = _ERRORS.get(code)
    return f"{line.strip()} {meaning}" if meaning else line.strip()


def pin_command(pin: str, version: str) -> str:
    """``AT+PSWD`` in the syntax of firmware ``version`` (quoted from 3.0 on)."""
    return f'AT+PSWD="{pin}"' if version.startswith("3.") else f"AT+PSWD={pin}"


class AtError(InputError):
    """The module answered ``ERROR:(…)`` or nothing; the message says what to do."""


class AtPort:
    """AT commands over a serial port: one command, its answer lines, ``OK`` or an error.

    Parameters
    ----------
    port : str
        Device path or pyserial URL (the USB-serial adapter wired to the HC-05).
    baud : int
        38400 for AT mode.
    timeout_s : float
        How long to wait for ``OK`` / ``ERROR`` after a command.
    """

    def __init__(self, port: str, baud: int = AT_BAUD, *, timeout_s: float = 1.0) -> None:
        import serial

        self.port = port
        self.timeout_s = float(timeout_s)
        try:
            self._serial = serial.serial_for_url(port, baudrate=baud, timeout=0.05)
        except (serial.SerialException, OSError, ValueError) as exc:
            raise InputError(f"cannot open {port}: {exc}; give the USB-serial adapter's "
                             "port with --port (see 'tuktuk ports')") from exc
        self._pending = ""
        #: Every (command, answer lines) exchanged, for the report.
        self.log: list[tuple[str, list[str]]] = []

    def close(self) -> None:
        """Close the port."""
        self._serial.close()

    def __enter__(self) -> "AtPort":
        return self

    def __exit__(self, *exc) -> None:
        self.close()

    def command(self, cmd: str) -> list[str]:
        """Send ``cmd`` and return the answer lines before ``OK``.

        Raises :class:`AtError` on ``ERROR:(…)``, and :class:`TimeoutError` when neither
        ``OK`` nor an error came within ``timeout_s``.
        """
        # a late answer to an earlier line must not be read as this one's
        self._serial.reset_input_buffer()
        self._pending = ""
        self._serial.write((cmd + "\r\n").encode("ascii"))
        lines: list[str] = []
        deadline = time.monotonic() + self.timeout_s
        while time.monotonic() < deadline:
            chunk = self._serial.read(256)
            if not chunk:
                continue
            self._pending += chunk.decode("ascii", errors="replace")
            # any of \r\n, \n, \r ends a line: the dialects differ here
            *done, self._pending = re.split(r"\r\n|\n|\r", self._pending)
            for line in (d.strip() for d in done):
                if not line:
                    continue
                if line == "OK":
                    self.log.append((cmd, lines))
                    return lines
                if line.startswith("ERROR"):
                    self.log.append((cmd, lines + [line]))
                    raise AtError(f"{cmd}: the module answered {parse_error(line)}")
                lines.append(line)
        raise TimeoutError(f"{cmd}: no answer within {self.timeout_s:g} s")

    def query(self, cmd: str, *prefixes: str) -> str:
        """The value of a ``+KEY:value`` answer to ``cmd`` (the first line with a prefix)."""
        for line in self.command(cmd):
            for prefix in prefixes:
                if line.upper().startswith(prefix.upper()):
                    return line[len(prefix):].strip()
        raise AtError(f"{cmd}: no {'/'.join(prefixes)} line in the answer")

    def wake(self, tries: int = 3) -> None:
        """``AT`` until ``OK``; :class:`AtError` with how to enter AT mode when it never comes."""
        # A first line end flushes whatever half-command the module may hold; its answer
        # (ERROR to an empty line, or nothing) is drained before the real AT.
        self._serial.write(b"\r\n")
        self._drain()
        for _ in range(tries):
            try:
                self.command("AT")
                return
            except TimeoutError:
                continue
        raise AtError(_ENTER_AT.format(port=self.port))

    def _drain(self, quiet_s: float = 0.15, longest_s: float = 1.0) -> None:
        """Read and drop bytes until the line has been quiet for ``quiet_s``."""
        start = last = time.monotonic()
        while time.monotonic() - last < quiet_s and time.monotonic() - start < longest_s:
            if self._serial.read(256):
                last = time.monotonic()


@dataclass(frozen=True)
class SetupReport:
    """What ``setup`` found and changed."""

    version: str
    before: dict = field(default_factory=dict)
    after: dict = field(default_factory=dict)
    changed: tuple[str, ...] = ()

    def lines(self) -> list[str]:
        """Human-readable summary, one line per setting."""
        out = [f"HC-05 firmware {self.version}"]
        for key in ("uart", "name", "pin"):
            if key not in self.after:
                continue
            was, now = self.before.get(key), self.after[key]
            out.append(f"{key}: {was} -> {now} (verified)" if was != now
                       else f"{key}: {now} (unchanged)")
        return out


def check_setup_args(name: str | None, pin: str | None, baud: int) -> None:
    """Refuse values the module would reject or that the firmware cannot use, before any I/O."""
    if name is not None and not _NAME_RE.fullmatch(name):
        raise InputError(f"--name {name!r}: use 1-32 letters, digits, space, '_', '.', '-'")
    if pin is not None and not _PIN_RE.fullmatch(pin):
        raise InputError(f"--pin {pin!r}: use 4-16 digits (the HC-05 default is 1234)")
    if baud not in UART_BAUDS:
        raise InputError(f"--baud {baud}: the HC-05 takes "
                         f"{', '.join(map(str, UART_BAUDS))}; the tuktuk firmware needs 115200")


def _read_pin(at: AtPort) -> str:
    for line in at.command("AT+PSWD?"):
        if line.upper().startswith("+PIN:"):  # 3.0 shows the PIN quoted
            return line[5:].strip().strip('"')
        if line.upper().startswith("+PSWD:"):  # 2.0 shows it as stored, quotes and all
            return line[6:].strip()
    raise AtError("AT+PSWD?: no +PIN/+PSWD line in the answer")


def _set_pin(at: AtPort, pin: str, version: str) -> None:
    """Write the PIN in this firmware's syntax; an unknown firmware gets both, read back decides."""
    syntaxes = [pin_command(pin, version)]
    if version not in ("2.0-20100601", "3.0-20170601"):
        syntaxes = [f"AT+PSWD={pin}", f'AT+PSWD="{pin}"']
    for cmd in syntaxes:
        try:
            at.command(cmd)
        except AtError:
            continue
        if _read_pin(at) == pin:
            return
    raise AtError(f"the PIN did not read back as {pin} after {' / '.join(syntaxes)} "
                  f"(firmware {version}); set it by hand in a terminal at 38400 baud")


def setup(port: str, *, name: str | None = None, pin: str | None = None, baud: int = 115200,
          timeout_s: float = 1.0) -> SetupReport:
    """Put the HC-05 on ``port`` (in AT mode) to ``baud``, ``name`` and ``pin``; verify each.

    Settings already right are not written again (each write wears the module's flash).
    Raises :class:`AtError` (an :class:`InputError`) with what to do when the module is not in
    AT mode, refuses a value, or does not read a value back.
    """
    check_setup_args(name, pin, baud)
    with AtPort(port, timeout_s=timeout_s) as at:
        at.wake()
        try:
            version = at.query("AT+VERSION?", "+VERSION:")
            before = {"uart": at.query("AT+UART?", "+UART:")}
            if name is not None:
                before["name"] = at.query("AT+NAME?", "+NAME:")
            if pin is not None:
                before["pin"] = _read_pin(at)
            want_uart = f"{baud},0,0"
            if before["uart"] != want_uart:
                at.command(f"AT+UART={want_uart}")
            if name is not None and before["name"] != name:
                at.command(f"AT+NAME={name}")
            if pin is not None and before["pin"] != pin:
                _set_pin(at, pin, version)
            after = {"uart": at.query("AT+UART?", "+UART:")}
            if name is not None:
                after["name"] = at.query("AT+NAME?", "+NAME:")
            if pin is not None:
                after["pin"] = _read_pin(at)
        except TimeoutError as exc:
            raise AtError(f"{exc}: the module stopped answering on {port}; check its power "
                          "and that it is still in AT mode (slow blink)") from exc
    wanted = {"uart": f"{baud},0,0", "name": name, "pin": pin}
    for key, value in after.items():
        if value != wanted[key]:
            raise AtError(f"{key} reads back as {value!r}, not {wanted[key]!r}: the module did "
                          "not keep it; set it by hand in a terminal at 38400 baud")
    changed = tuple(k for k in after if before.get(k) != after[k])
    return SetupReport(version, before, after, changed)
