"""The first seconds of a connection, kept for the rig check (:mod:`analysis.rig_check`).

The acquisition thread hands each decoded block to :meth:`RigWindow.add` with the laptop's
clock at its arrival; the window keeps references to those blocks (no copy: the decoder
builds a fresh block per chunk and nobody writes to it afterwards) until ``seconds`` of
device time have arrived, then it is full and the reader forgets it. Link losses on the way
are counted; the config frame (rate, DLPF, WHO_AM_I of both sensors) and the CRC errors
since the window opened are taken when it fills. Another thread (the check's worker) reads
:meth:`RigWindow.contents` once :attr:`RigWindow.full` is set, or after :meth:`close`.

Examples
--------
>>> import numpy as np
>>> from tuktuk_tui.device.decoder import FrameDecoder, SampleBlock
>>> window = RigWindow(seconds=1.0)
>>> block = SampleBlock(np.arange(300), np.arange(300) / 250, np.zeros((300, 3)),
...                     np.zeros((300, 3)), np.full(300, 3, np.uint8))
>>> window.add(block, 12.5, FrameDecoder())
True
>>> contents = window.contents()
>>> len(contents.blocks), contents.arrivals, contents.link_drops
(1, (12.5,), 0)
"""

from __future__ import annotations

import threading
from dataclasses import dataclass

from tuktuk_tui.device.decoder import SampleBlock

__all__ = ["RigWindow", "RigWindowContents"]


@dataclass(frozen=True)
class RigWindowContents:
    """What the window holds: the blocks, each one's arrival on the laptop's clock
    (``time.monotonic()``, s), the device's config frame, and the link's troubles meanwhile."""

    blocks: tuple[SampleBlock, ...]
    arrivals: tuple[float, ...]
    config: object | None
    """:class:`~tuktuk_tui.device.protocol.DeviceConfig` at the end (``None``: none came)."""
    crc_errors: int
    link_drops: int
    seconds: float
    """Seconds of device time asked for."""
    full: bool
    """Whether that many seconds arrived (``False``: closed before, e.g. on a deadline)."""


class RigWindow:
    """``seconds`` of device time from the next block on; filled by the acquisition thread."""

    def __init__(self, seconds: float, *, crc_errors_before: int = 0) -> None:
        if not seconds > 0:
            raise ValueError("a rig window needs a positive length")
        self.seconds = float(seconds)
        self._crc_before = int(crc_errors_before)
        self._blocks: list[SampleBlock] = []
        self._arrivals: list[float] = []
        self._first_t: float | None = None
        self._last_t: float | None = None
        self._config = None
        self._crc_errors = 0
        self._drops = 0
        self._closed = False
        self.full = threading.Event()
        """Set once ``seconds`` of device time have arrived."""
        # add() runs on the reader thread, close()/contents() on others: one short lock
        # around list appends, taken about 50 times a second.
        self._lock = threading.Lock()

    @property
    def collected_s(self) -> float:
        """Seconds of device time collected so far."""
        first, last = self._first_t, self._last_t
        return 0.0 if first is None or last is None else last - first

    @property
    def closed(self) -> bool:
        """Whether the window takes no more blocks (full, or closed by :meth:`close`)."""
        return self._closed

    def add(self, block: SampleBlock, arrival_s: float, decoder) -> bool:
        """Keep ``block`` (arrived at ``arrival_s``); ``decoder`` gives the config frame and
        the CRC counter. Returns whether the window is now closed (the reader drops it)."""
        with self._lock:
            if self._closed:
                return True
            if len(block):
                self._blocks.append(block)
                self._arrivals.append(float(arrival_s))
                if self._first_t is None:
                    self._first_t = float(block.t[0])
                self._last_t = float(block.t[-1])
            self._note(decoder)
            if self.collected_s >= self.seconds:
                self._closed = True
                self.full.set()
            return self._closed

    def _note(self, decoder) -> None:
        # A reconnect starts a fresh decoder that knows no config until the device repeats its
        # frame (every 2 s): keep the last one seen rather than forget it.
        if decoder.config is not None:
            self._config = decoder.config
        self._crc_errors = max(0, int(decoder.stats.crc_errors) - self._crc_before)

    def link_lost(self) -> None:
        """The link dropped while the window was open (a no-go of the link item)."""
        with self._lock:
            if not self._closed:
                self._drops += 1

    def close(self) -> None:
        """Take no more blocks (a deadline passed, or the check is abandoned)."""
        with self._lock:
            self._closed = True

    def contents(self) -> RigWindowContents:
        """A consistent copy of the window's lists and figures (call from any thread)."""
        with self._lock:
            return RigWindowContents(tuple(self._blocks), tuple(self._arrivals), self._config,
                                     self._crc_errors, self._drops, self.seconds,
                                     self.full.is_set())
