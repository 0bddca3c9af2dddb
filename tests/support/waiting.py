"""Waiting for a condition with a deadline, never for a fixed time.

One deadline loop for threads, child processes and ptys (:func:`wait_until`) and the same
loop between Textual pilot pauses (:func:`wait_for`). On a loaded 2-core CI machine a
condition may take many times longer than on a laptop, so each caller states how long its
condition may take and the helper fails at that line with what it waited for.
"""

from __future__ import annotations

import time
from typing import Callable, TypeVar

__all__ = ["wait_for", "wait_until"]

T = TypeVar("T")


def _timed_out(timeout: float, what: str, shows: Callable[[], str] | None) -> AssertionError:
    shown = f"; it shows:\n{shows()}" if shows is not None else ""
    return AssertionError(f"timed out after {timeout:.1f} s waiting for {what}{shown}")


def wait_until(condition: Callable[[], T], *, timeout: float, what: str = "the condition",
               poll_s: float = 0.02, shows: Callable[[], str] | None = None) -> T:
    """Poll ``condition`` every ``poll_s`` s until it returns a true value, and return it.

    ``timeout`` has no default on purpose: each call says how long its condition may take.
    On timeout an ``AssertionError`` names ``what`` (and the text ``shows()`` returns, e.g.
    a terminal's screen), so the test fails at the line that waited.

    Examples
    --------
    >>> wait_until(lambda: 42, timeout=1.0)
    42
    """
    deadline = time.monotonic() + timeout
    while True:
        value = condition()
        if value:
            return value
        if time.monotonic() > deadline:
            raise _timed_out(timeout, what, shows)
        time.sleep(poll_s)


async def wait_for(pilot, condition: Callable[[], T], timeout: float = 10.0,
                   what: str = "the condition", shows: Callable[[], str] | None = None) -> T:
    """:func:`wait_until` for a Textual app: poll between ``pilot.pause`` calls, so the app's
    messages and workers run while the test waits."""
    deadline = time.monotonic() + timeout
    while True:
        value = condition()
        if value:
            return value
        if time.monotonic() > deadline:
            raise _timed_out(timeout, what, shows)
        await pilot.pause(0.05)
