"""The rig check in the app: the first seconds after the link opens, at rest.

:class:`RigWatch` asks the acquisition for a window of :data:`CHECK_S` seconds of device time
from the first samples after the config frame (:meth:`Acquisition.watch_rig`), waits for it
on the screen's timer (:meth:`RigWatch.poll`, cheap), then runs
:func:`analysis.rig_check.check_rig` on it in a worker (:meth:`RigWatch.run_check`) and hands
the verdict to the acquisition, which stores it in the manifest of the session being recorded
and of every session it records later (key ``rig_check``, the shape ``tuktuk check
--session`` stores). :meth:`RigWatch.lines` gives the widget its text: one go / no-go line,
then one line per problem with what to fix.

Why four seconds: 1000 samples at 250 Hz put the noise estimate within ±2.2 %
(``1/sqrt(2n)``) of the datasheet comparison, resolve one lost frame in 1000 (the 0.1 %
warning limit of the link), and keep the HC-05's ≈ 20 ms delivery bursts at both ends
within 1 % of the laptop-clock rate (the limit is 3 %). The window starts at the first
samples after the firmware's config frame (every 2 s), so the verdict is there at most
about 6 s after connecting. A virtual tuk-tuk is told to stand still first (the window opens
:data:`SETTLE_S` later); a lap started during the check cancels it (the rig is no longer at
rest).
"""

from __future__ import annotations

import textwrap
import time
from dataclasses import dataclass
from typing import Callable

from tuktuk_tui.device.protocol import DEFAULT_RATE_HZ
from tuktuk_tui.safe_text import printable

__all__ = ["CHECK_S", "GRACE_S", "SETTLE_S", "RigStatus", "RigWatch", "verdict_lines"]

#: Seconds of samples at rest the app checks (see the module for why four).
CHECK_S = 4.0
#: Laptop seconds beyond :data:`CHECK_S` before the check runs on what arrived: the wait for
#: the first config frame (2 s) and one reconnect; as ``tuktuk check`` waits.
GRACE_S = 6.0
#: Seconds a virtual tuk-tuk gets to stand still before the window opens: the pty's backlog
#: at the old speed (≈ 0.5 s) and the body mode's ringing (≈ 1 Hz, ζ ≈ 0.3: e^-ζωt is 2 %
#: after 2 s), which would read as noise.
SETTLE_S = 2.0

WAITING, COLLECTING, READY, CHECKING, DONE, CANCELLED, FAILED = (
    "waiting", "collecting", "ready", "checking", "done", "cancelled", "failed")


@dataclass(frozen=True)
class RigStatus:
    """Where the check stands: ``state``, seconds collected of ``seconds``, the verdict."""

    state: str
    collected_s: float
    seconds: float
    check: object | None = None
    """:class:`analysis.rig_check.RigCheck` once ``state`` is ``done``."""
    note: str = ""


class RigWatch:
    """The rig check of one live feed: start, poll, check (in a worker), lines to show.

    Parameters
    ----------
    feed : LiveFeed
        The connection; its ``acquisition`` must offer ``watch_rig`` (a replay does not:
        then :attr:`available` is ``False``).
    seconds : float
        Seconds at rest to check.
    expected_rate_hz : int
        The rate the test plan is set for.
    drive : callable, optional
        A virtual tuk-tuk's speed control: ``drive(0.0)`` stops it for the check (the window
        opens :data:`SETTLE_S` later), ``drive(None)`` lets it idle again. ``None`` for a
        real vehicle: its driver stops it.
    """

    def __init__(self, feed, *, seconds: float = CHECK_S,
                 expected_rate_hz: int = DEFAULT_RATE_HZ,
                 drive: Callable[[float | None], None] | None = None,
                 clock: Callable[[], float] = time.monotonic) -> None:
        self.feed = feed
        self.seconds = float(seconds)
        self.expected_rate_hz = int(expected_rate_hz)
        self._drive = drive
        self._clock = clock
        self._window = None
        self._started = 0.0
        self._open_at: float | None = None
        self._state = WAITING
        self._check = None
        self._note = ""
        self._shown: tuple[object, int, int, list[str]] | None = None
        """The verdict's lines as last laid out (the widget asks 4 times a second)."""

    @property
    def available(self) -> bool:
        """Whether the feed's acquisition can keep a window for the check."""
        return callable(getattr(self.feed.acquisition, "watch_rig", None))

    @property
    def busy(self) -> bool:
        """Collecting or checking (a re-run waits for it to finish)."""
        started = self._window is not None or self._open_at is not None
        return self._state in (WAITING, COLLECTING, READY, CHECKING) and started

    def start(self) -> None:
        """Open a new window now, or :data:`SETTLE_S` after stopping a virtual tuk-tuk (the
        first check, or ``c`` to check again)."""
        self._state, self._check, self._note = WAITING, None, ""
        self._window = None
        self._open_at = self._clock()
        if self._drive is not None:
            self._drive(0.0)
            self._open_at += SETTLE_S
        self._open_window()

    def _open_window(self) -> None:
        if self._open_at is not None and self._clock() >= self._open_at:
            self._open_at = None
            self._window = self.feed.acquisition.watch_rig(self.seconds)
            self._started = self._clock()

    def poll(self) -> RigStatus:
        """The status now; moves to ``ready`` when the window is full or the deadline passed,
        to ``cancelled`` when a lap started meanwhile (UI thread, no numerics)."""
        if self._state == WAITING:
            self._open_window()
        window = self._window
        if self._state in (WAITING, COLLECTING) and self.feed.open_lap() is not None \
                and (window is not None or self._open_at is not None):
            if window is not None:
                window.close()
            self._open_at = None
            self._state = CANCELLED
            self._note = "a lap started during the check"
        elif window is not None and self._state in (WAITING, COLLECTING):
            if window.full.is_set() or self._clock() - self._started > self.seconds + GRACE_S:
                window.close()
                self._state = READY
                self._release()
            elif window.collected_s > 0:
                self._state = COLLECTING
        return self.status()

    def status(self) -> RigStatus:
        """The status as last polled."""
        collected = self._window.collected_s if self._window is not None else 0.0
        return RigStatus(self._state, min(collected, self.seconds), self.seconds, self._check,
                         self._note)

    @property
    def ready(self) -> bool:
        """The window is closed and its check has not run yet."""
        return self._state == READY

    def begin_check(self) -> None:
        """Mark the check as running (UI thread, before the worker starts)."""
        self._state = CHECKING

    def run_check(self):
        """Check the window and keep the verdict with the acquisition (which stores it in the
        session's manifest); returns the :class:`~analysis.rig_check.RigCheck`. Runs in a
        worker thread: numpy and a manifest write."""
        from analysis.rig_check import check_rig
        from tuktuk_tui.device.rig_check import rig_samples

        contents = self._window.contents()
        samples = rig_samples(contents.blocks, contents.arrivals, contents.config,
                              contents.crc_errors, expected_rate_hz=self.expected_rate_hz,
                              link_drops=contents.link_drops, requested_s=contents.seconds)
        check = check_rig(samples)
        self.feed.acquisition.set_rig_verdict(check.as_dict())
        self._check, self._state = check, DONE
        return check

    def failed(self, reason: str) -> None:
        """The check's worker failed: say so (the app has notified the error)."""
        self._state, self._note = FAILED, str(reason)

    def _release(self) -> None:
        if self._drive is not None and self.feed.open_lap() is None:
            self._drive(None)

    # -- the widget's text ----------------------------------------------------------------------
    def lines(self, width: int, rows: int = 4) -> list[str]:
        """The check as at most ``rows`` lines of at most ``width`` characters: the go / no-go
        line, then each problem (no-go first) with its fix, wrapped."""
        s = self.status()
        width = max(20, int(width))
        if s.state == WAITING:
            head = "rig check: waiting for samples after the rig's config frame…"
        elif s.state == COLLECTING:
            head = (f"rig check: keep the tuk-tuk still, engine off… "
                    f"{s.collected_s:.1f} of {s.seconds:g} s")
        elif s.state in (READY, CHECKING):
            head = "rig check: checking…"
        elif s.state == CANCELLED:
            head = f"rig check stopped: {s.note}; c checks again at rest"
        elif s.state == FAILED:
            head = f"rig check failed: {s.note}; c checks again"
        else:
            shown = self._shown
            if shown is None or shown[:3] != (s.check, width, rows):
                shown = self._shown = (s.check, width, rows, verdict_lines(s.check, width, rows))
            return list(shown[3])
        return [_fit(head, width)]


def _fit(text: str, width: int) -> str:
    text = printable(text)
    return text if len(text) <= width else text[: width - 1] + "…"


def verdict_lines(check, width: int, rows: int) -> list[str]:
    """The verdict of ``check`` (a :class:`~analysis.rig_check.RigCheck`), then each problem
    wrapped to ``width``, within ``rows``; a last line counts the problems that did not fit."""
    head = f"rig check {check.verdict()}"
    hint = " · c checks again"
    lines = [_fit(head + hint if len(head + hint) <= width else head, width)]
    problems = check.problems
    for k, finding in enumerate(problems):
        wrapped = textwrap.wrap(printable(finding.line()), width, initial_indent="  ",
                                subsequent_indent="    ")
        left = len(problems) - k - 1
        room = rows - len(lines) - (1 if left else 0)
        if len(wrapped) > room:
            rest = len(problems) - k
            lines.append(_fit(f"  … {rest} more: all stored with the session (rig_check)", width))
            break
        lines += wrapped
    return lines[:rows]
