"""The real app in a real terminal: ``tuktuk`` in tmux at 80×24 on a ``tuktuk simulate`` pty.

For tests where the terminal itself matters (column widths, wide glyphs, control sequences).
:func:`app_in_tmux` starts the simulator with the test's arguments, opens the app on its port in
a private tmux server, yields what the pane shows, and stops both when the test ends.
"""

from __future__ import annotations

import os
import subprocess
import sys
from contextlib import contextmanager
from dataclasses import dataclass
from pathlib import Path
from typing import Iterator

from tests.support.tools import require_tool

__all__ = ["TmuxApp", "app_in_tmux"]


@dataclass(frozen=True)
class TmuxApp:
    """A running app in tmux: :meth:`screen` is the pane's text, :meth:`keys` types into it."""

    tmux: tuple[str, ...]
    session: str

    def screen(self) -> str:
        """The pane as plain text, one line per terminal row."""
        return subprocess.run([*self.tmux, "capture-pane", "-p", "-t", self.session],
                              capture_output=True, text=True).stdout

    def keys(self, *keys: str) -> None:
        """Send tmux key names (``"C-q"``, ``"Enter"``) or text to the app."""
        subprocess.run([*self.tmux, "send-keys", "-t", self.session, *keys], check=True)


@contextmanager
def app_in_tmux(recordings: Path, *simulate_args: str, name: str = "tuktuk"
                ) -> Iterator[TmuxApp]:
    """Start ``tuktuk simulate *simulate_args`` and ``tuktuk --port PTY`` in tmux at 80×24."""
    require_tool("tmux")
    tuktuk = Path(sys.executable).with_name("tuktuk")
    session = f"{name}-{os.getpid()}"
    sim = subprocess.Popen([str(tuktuk), "simulate", *simulate_args], stdout=subprocess.PIPE,
                           stderr=subprocess.DEVNULL, text=True)
    tmux = ("tmux", "-L", session)
    try:
        port = sim.stdout.readline().strip()
        assert port.startswith("/dev/"), port
        env = "TERM=xterm-256color COLUMNS=80 LINES=24"
        subprocess.run([*tmux, "new-session", "-d", "-s", session, "-x", "80", "-y", "24",
                        f"env {env} {tuktuk} --recordings {recordings} --port {port}"],
                       check=True)
        yield TmuxApp(tmux, session)
    finally:
        subprocess.run([*tmux, "kill-server"], capture_output=True)
        sim.terminate()
        sim.wait(5)
