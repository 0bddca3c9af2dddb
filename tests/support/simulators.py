"""``tuktuk simulate`` at rest on a pty behind a stable link, for tests of the rig check.

One helper for every test that needs a simulator process: it starts ``tuktuk simulate --speed 0``
with the test's extra arguments, waits for the link path it prints first, and stops every
process it started when the test ends.
"""

from __future__ import annotations

import os
import subprocess
import sys
from contextlib import contextmanager
from pathlib import Path
from typing import Callable, Iterator

__all__ = ["simulators_at_rest"]


@contextmanager
def simulators_at_rest(folder: Path, *, duration_s: float, prefix: str = "ttySIM"
                       ) -> Iterator[Callable[..., str]]:
    """Yield ``start(*args) -> link path``; each call starts one simulator at rest."""
    procs: list[subprocess.Popen] = []

    def start(*args: str) -> str:
        link = Path(folder) / f"{prefix}{len(procs)}"
        proc = subprocess.Popen(
            [sys.executable, "-m", "tuktuk_tui", "simulate", "--speed", "0", "--duration",
             f"{duration_s:g}", "--link", str(link), *args],
            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
            env=dict(os.environ, PYTHONUNBUFFERED="1"))
        procs.append(proc)
        assert proc.stdout.readline().strip() == str(link), proc.stderr.read()
        return str(link)

    try:
        yield start
    finally:
        for proc in procs:
            proc.kill()
            proc.wait(5)
