"""The virtual tuk-tuk in real time on a pseudo-terminal, as an HC-05's rfcomm port would be.

:func:`run_pty` streams a :class:`~tuktuk_tui.sim.stream.FirmwareStream` on a new pty; during
a link-loss window the pty is closed and a new one opened when it ends. :func:`point_link`
keeps a stable symlink pointing at the current pty.
"""

from __future__ import annotations

import os
import time
from pathlib import Path

from tuktuk_tui.errors import InputError
from tuktuk_tui.sim.stream import FirmwareStream, StreamCounters

__all__ = ["check_link_path", "point_link", "run_pty"]


def check_link_path(link: str) -> None:
    """Refuse a ``--link`` path that is not a symlink already or cannot be made.

    The link is replaced while the simulator runs; an existing regular file or folder there
    would be lost, so it is never overwritten.
    """
    path = Path(link)
    if os.path.lexists(path) and not path.is_symlink():
        raise InputError(f"--link {link} exists and is not a symlink; give a new path "
                         "(e.g. /tmp/ttyTUKTUK) — it is never overwritten")
    if not path.parent.is_dir():
        raise InputError(f"--link {link}: folder {path.parent} does not exist")


def point_link(link: str, target: str) -> None:
    """Make the symlink ``link`` point at ``target`` atomically (temp link, rename).

    A reader never sees the link missing or half-made (like a stale /dev/rfcomm0 node, it
    may point at a pty that just closed). Raises :class:`InputError` when it cannot.
    """
    check_link_path(link)
    tmp = f"{link}.{os.getpid()}.tmp"
    try:
        if os.path.lexists(tmp):
            os.unlink(tmp)
        os.symlink(target, tmp)
        os.replace(tmp, link)
    except OSError as exc:
        raise InputError(f"cannot make the link {link}: {exc.strerror or exc}") from exc


class _Pty:
    """A pty pair in raw mode; the master is non-blocking (a full buffer = the HC-05 is not
    being read, and the firmware then drops frames instead of waiting)."""

    def __init__(self, link: str | None):
        import tty

        self.master, self.slave = os.openpty()
        tty.setraw(self.slave)  # no echo, no CR/LF mapping, no signals from 0x03 bytes
        os.set_blocking(self.master, False)
        self.path = os.ttyname(self.slave)
        self.link = link
        if link:
            point_link(link, self.path)

    @property
    def name(self) -> str:
        """The path a reader opens: the symlink if there is one, else the slave."""
        return self.link or self.path

    def queued(self) -> int:
        """Bytes written but not yet read on the slave side (FIONREAD)."""
        import fcntl
        import struct
        import termios

        try:
            return struct.unpack("i", fcntl.ioctl(self.slave, termios.FIONREAD, b"\0" * 4))[0]
        except OSError:
            return 0

    def write(self, data: bytes) -> int:
        """Write what fits now; return the bytes written (0 when the buffer is full)."""
        try:
            return os.write(self.master, data)
        except BlockingIOError:
            return 0
        except OSError:
            return 0

    def close(self) -> None:
        """Remove the link and close both ends (the reader sees the port vanish)."""
        if self.link and os.path.lexists(self.link):
            os.unlink(self.link)
        for fd in (self.master, self.slave):
            try:
                os.close(fd)
            except OSError:
                pass


def run_pty(stream: FirmwareStream, duration_s: float | None = None, *, link: str | None = None,
            tick_s: float = 0.02, tx_buffer: int = 4096, unread_limit: int = 2048,
            print_fn=print,
            stop_check=None) -> StreamCounters:
    """Stream in real time on a new pseudo-terminal until ``duration_s`` (``None`` = forever).

    Prints the pty path (or ``link``, a symlink kept pointing at the current pty) as the
    first line. During a link-loss window the pty is closed (the reader gets an error, as
    when an rfcomm device vanishes) and a new one is opened when the window ends.
    """
    rate = stream.model.rate_hz
    pty = _Pty(link)
    print_fn(pty.name)
    pending = b""
    start = time.monotonic()
    generated = 0
    stopped = False
    try:
        while True:
            now = time.monotonic() - start
            if duration_s is not None and now >= duration_s:
                due = int(round(duration_s * rate)) - generated
            else:
                due = int(now * rate) - generated
            while due > 0:
                # In runs of one link state: a window's edge inside this catch-up closes or
                # reopens the port at that sample, not at the next tick.
                run = stream.link_run(due)
                down = stream.link_down()
                if down and pty is not None:
                    pty.close()
                    pty, pending = None, b""
                    print_fn("link lost")
                elif not down and pty is None:
                    pty = _Pty(link)
                    print_fn(f"link back {pty.name}")
                # More than ``unread_limit`` bytes waiting means no one reads the port (as an
                # HC-05 without a connection): drop instead of piling up a stale backlog.
                unread = pty is not None and pty.queued() > unread_limit
                data = stream.next_bytes(run, tx_blocked=len(pending) > tx_buffer, unread=unread)
                generated += run
                due -= run
                if pty is not None:
                    pending += data
                    if due > 0 and pending:  # what came before a window edge goes out first
                        pending = pending[pty.write(pending):]
            if pty is not None and pending:
                written = pty.write(pending)
                pending = pending[written:]
            if duration_s is not None and generated >= int(round(duration_s * rate)):
                break
            if stop_check is not None and stop_check():
                stopped = True
                break
            time.sleep(tick_s)
        # Let the last bytes drain to a reader (bounded; not when asked to stop).
        deadline = time.monotonic() + (0.0 if stopped else 1.0)
        while pty is not None and pending and time.monotonic() < deadline:
            pending = pending[pty.write(pending):]
            time.sleep(0.01)
        # Wait (bounded) until the reader has taken what is in the kernel's buffer. Bytes pass
        # through the tty flip buffer asynchronously, so "empty" must hold for a while.
        drain_deadline = time.monotonic() + (0.0 if stopped else 1.5)
        empty_since = None
        while pty is not None and time.monotonic() < drain_deadline:
            if pty.queued():
                empty_since = None
            elif empty_since is None:
                empty_since = time.monotonic()
            elif time.monotonic() - empty_since > 0.15:
                break
            time.sleep(0.01)
    finally:
        if pty is not None:
            pty.close()
    return stream.counters
