"""Fixtures of the acquisition tests: one deadline-bounded polling helper for the tests that
wait on the reader thread, a pty or a child process.

pytest runs with ``--import-mode=importlib``, so test files cannot import a sibling helper
module; the helper is handed out as the ``wait`` fixture instead (as tests/app/conftest.py
does for the pilot's ``wait``).
"""

from __future__ import annotations

import time
from typing import Callable

import pytest


def wait_until(cond: Callable[[], object], *, timeout: float, poll_s: float = 0.02) -> bool:
    """Poll ``cond`` every ``poll_s`` until it is true (True) or ``timeout`` s pass (False).

    ``timeout`` has no default on purpose: each call says how long its condition may take on
    a loaded 2-core CI machine, rather than inheriting one number for every kind of wait.
    The caller asserts the result, so a timeout fails the test at the line that waited.
    """
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        if cond():
            return True
        time.sleep(poll_s)
    return False


@pytest.fixture
def wait() -> Callable[..., bool]:
    """:func:`wait_until` as a fixture: ``assert wait(lambda: acq.ring.total == 100,
    timeout=15.0)``."""
    return wait_until
