"""The virtual tuk-tuk as a child process: ``tuktuk simulate`` writing frames to a pty.

The connect screen starts it and the app stops it on exit. Running the simulator as a
separate process means the app reads a real pseudo-terminal through pyserial, exactly as it
reads the HC-05: the virtual tuk-tuk sits where the hardware sits.
The only other channel is the child's stdin (``tuktuk simulate --control-stdin``): the live
screen writes ``speed 40`` when a 40 km/h lap starts, and the idle speed when it ends, so the
virtual vehicle drives the lap the plan asks for.
"""

from __future__ import annotations

import os
import re
import subprocess
import sys
import threading
import time
from dataclasses import dataclass, field

from tuktuk_tui.errors import InputError

__all__ = ["Simulator", "find_port"]

_PORT = re.compile(r"(/dev/(?:pts/\d+|tty\S+)|/tmp/\S+)")


def find_port(line: str) -> str | None:
    """The pty path that ``tuktuk simulate`` prints (``/dev/pts/N``), or None."""
    match = _PORT.search(line)
    return match.group(1).rstrip(".,;") if match else None


@dataclass
class Simulator:
    """A running ``tuktuk simulate`` child and the pty it writes to."""

    process: subprocess.Popen
    port: str
    output: list[str] = field(default_factory=list)
    """Every line the child printed so far (its port, ``speed … km/h`` acknowledgements)."""
    idle_kmh: float = 30.0
    """Speed between laps: ``--speed`` of the extra arguments (``tuktuk simulate``'s default)."""

    @classmethod
    def start(cls, extra_args: tuple[str, ...] = (), timeout_s: float = 15.0) -> "Simulator":
        """Start the simulator and wait (with a deadline) until it prints its pty path."""
        cmd = [sys.executable, "-m", "tuktuk_tui", "simulate", "--control-stdin", *extra_args]
        env = dict(os.environ, PYTHONUNBUFFERED="1")
        process = subprocess.Popen(
            cmd, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, stdin=subprocess.PIPE,
            text=True, env=env,
        )
        lines: list[str] = []
        found: list[str] = []
        done = threading.Event()

        def read() -> None:
            assert process.stdout is not None
            for line in process.stdout:  # keeps draining so the child never blocks on stdout
                lines.append(line.rstrip())
                if not found and (port := find_port(line)):
                    found.append(port)
                    done.set()
            done.set()

        threading.Thread(target=read, name="simulator-stdout", daemon=True).start()
        deadline = time.monotonic() + timeout_s
        while not done.wait(0.05):
            if time.monotonic() > deadline:
                break
        if not found:
            process.kill()
            process.wait(5)
            tail = "; ".join(lines[-3:]) or "no output"
            raise InputError(f"the virtual tuk-tuk did not start ({tail}); "
                             "try 'tuktuk simulate' in a terminal")
        return cls(process, found[0], lines, _speed_option(extra_args))

    @property
    def running(self) -> bool:
        """Whether the child is still alive."""
        return self.process.poll() is None

    def set_speed(self, speed_kmh: float | None) -> bool:
        """Drive at ``speed_kmh`` from now on (``None``: the idle speed); False if it is gone."""
        speed = self.idle_kmh if speed_kmh is None else float(speed_kmh)
        stdin = self.process.stdin
        if stdin is None or not self.running:
            return False
        try:
            stdin.write(f"speed {speed:g}\n")
            stdin.flush()
        except (BrokenPipeError, OSError, ValueError):  # ValueError: stdin already closed
            return False
        return True

    def stop(self) -> None:
        """Terminate the child (SIGTERM, then SIGKILL after 3 s)."""
        if self.process.stdin is not None:
            try:
                self.process.stdin.close()
            except (BrokenPipeError, OSError):
                pass  # the child is gone already; terminate below is then a no-op
        if self.process.poll() is None:
            self.process.terminate()
            try:
                self.process.wait(3)
            except subprocess.TimeoutExpired:
                self.process.kill()
                self.process.wait(3)


def _speed_option(args: tuple[str, ...]) -> float:
    """The ``--speed`` value among ``tuktuk simulate`` arguments (30 km/h when absent)."""
    for i, arg in enumerate(args):
        value = arg.split("=", 1)[1] if arg.startswith("--speed=") else (
            args[i + 1] if arg == "--speed" and i + 1 < len(args) else None)
        if value is not None:
            try:
                return float(value)
            except ValueError:
                break  # simulate itself refuses it in one line
    return 30.0
