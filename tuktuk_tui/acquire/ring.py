"""A fixed-size ring of the last N seconds of samples, for the live screen.

The acquisition thread appends decoded blocks; the UI pulls a copy on its own timer
(data rate is not frame rate: 250 samples/s, 5 redraws/s). Memory is allocated once, so it
stays flat over
hours of streaming. A lock makes :meth:`RingBuffer.snapshot` consistent with
:meth:`RingBuffer.append` from another thread; the critical sections are array copies only.

Examples
--------
>>> import numpy as np
>>> from tuktuk_tui.device.decoder import SampleBlock
>>> ring = RingBuffer(seconds=2, rate_hz=10)
>>> n = 30
>>> ring.append(SampleBlock(np.arange(n), np.arange(n) / 10, np.zeros((n, 3)), np.zeros((n, 3)),
...                         np.zeros(n, np.uint8)))
>>> snap = ring.snapshot()
>>> len(snap), int(snap.seq[0]), int(snap.seq[-1])
(20, 10, 29)
"""

from __future__ import annotations

import threading

import numpy as np

from tuktuk_tui.device.decoder import SampleBlock
from tuktuk_tui.device.protocol import DEFAULT_RATE_HZ

__all__ = ["RingBuffer"]


class RingBuffer:
    """The last ``seconds * rate_hz`` samples (seq, t, seat xyz, diff xyz, flags).

    Parameters
    ----------
    seconds : float
        Window length kept.
    rate_hz : float
        Highest sample rate expected; the capacity is ``ceil(seconds * rate_hz)``.
    """

    def __init__(self, seconds: float = 30.0, rate_hz: float = DEFAULT_RATE_HZ):
        if not (seconds > 0 and rate_hz > 0):
            raise ValueError("ring buffer needs a positive window and rate")
        self.capacity = int(np.ceil(seconds * rate_hz))
        self.seconds = float(seconds)
        self._seq = np.zeros(self.capacity, np.int64)
        self._t = np.zeros(self.capacity)
        self._acc = np.zeros((self.capacity, 6))
        self._flags = np.zeros(self.capacity, np.uint8)
        self._head = 0  # next write position
        self._count = 0
        self._total = 0
        self._lock = threading.Lock()

    def __len__(self) -> int:
        return self._count

    @property
    def total(self) -> int:
        """Samples appended since creation (not only those kept)."""
        return self._total

    def clear(self) -> None:
        """Forget every sample (e.g. after a device restart)."""
        with self._lock:
            self._head = self._count = 0

    def append(self, block: SampleBlock) -> None:
        """Append a block (only its last ``capacity`` samples if it is longer)."""
        n = len(block)
        if n == 0:
            return
        cap = self.capacity
        start = max(0, n - cap)
        seq, t = block.seq[start:], block.t[start:]
        acc = np.hstack([block.seat[start:], block.diff[start:]])
        flags = block.flags[start:]
        m = n - start
        with self._lock:
            idx = (self._head + np.arange(m)) % cap
            self._seq[idx] = seq
            self._t[idx] = t
            self._acc[idx] = acc
            self._flags[idx] = flags
            self._head = int((self._head + m) % cap)
            self._count = min(cap, self._count + m)
            self._total += n

    def latest_t(self) -> float | None:
        """Device time of the newest sample, or ``None`` when empty."""
        with self._lock:
            if self._count == 0:
                return None
            return float(self._t[(self._head - 1) % self.capacity])

    def snapshot(self, seconds: float | None = None) -> SampleBlock:
        """A copy of the samples of the last ``seconds`` (default: the window) in time order."""
        seconds = self.seconds if seconds is None else seconds
        with self._lock:
            count = self._count
            idx = (self._head - count + np.arange(count)) % self.capacity
            seq, t = self._seq[idx], self._t[idx]
            acc, flags = self._acc[idx], self._flags[idx]
        if count and t[-1] - t[0] > seconds:
            keep = t >= t[-1] - seconds
            seq, t, acc, flags = seq[keep], t[keep], acc[keep], flags[keep]
        return SampleBlock(seq, t, acc[:, :3].copy(), acc[:, 3:].copy(), flags)
