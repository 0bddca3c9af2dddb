"""Shocks counted live, as the samples arrive: for the live view's shock counter and the last
shock's size.

The same definition as :func:`analysis.shock_events.find_shocks` (|seat z − gravity| over a
threshold; samples over it less than a minimum interval apart are one shock, whose peak is the
largest; road input when the differential reached its threshold up to ``lead_max_s`` before the
seat's peak), fed in chunks of any size. Two differences follow from not having the whole lap: the
gravity level is the mean of every sample seen so far (nothing is counted in the first
``settle_s`` seconds, while it settles), and a shock is reported once ``min_interval_s`` has passed
after its last sample over the threshold (before that a larger sample could still join it).

Examples
--------
>>> import numpy as np
>>> fs = 250.0
>>> z = np.full(int(10 * fs), 9.81)
>>> z[1000:1013] += 30 * np.sin(np.pi * np.arange(13) / 13)
>>> counter = LiveShockCounter(fs)
>>> for chunk in np.array_split(z, 37):
...     state = counter.feed(chunk)
>>> state.count, round(state.last_peak, 1), round(state.last_t_s, 2)   # gravity: mean so far
(1, 29.5, 4.02)
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from analysis.errors import AnalysisInputError

__all__ = ["LiveShocks", "LiveShockCounter"]


@dataclass(frozen=True)
class LiveShocks:
    """The counter's state after a chunk.

    count : shocks since the start (or :meth:`LiveShockCounter.reset`); ``road_count`` how many
        of them the differential saw first.
    last_peak : the last shock's dynamic seat z, m/s² (signed), ``last_t_s`` its time since the
        start, s, ``last_road_input`` whether the wheel saw it first (None without a
        differential); all None before the first shock. Times count from the first sample
        fed, across :meth:`LiveShockCounter.reset`.
    settling : True while the gravity level is still settling (nothing is counted yet).
    """

    count: int
    road_count: int
    last_peak: float | None
    last_t_s: float | None
    last_road_input: bool | None
    settling: bool


class LiveShockCounter:
    """Count seat shocks chunk by chunk (see the module docstring).

    Parameters
    ----------
    fs : float
        Sample rate, Hz.
    threshold, min_interval_s, lead_max_s, diff_threshold
        As :func:`analysis.shock_events.find_shocks`.
    settle_s : float
        Seconds of samples before counting starts (the gravity level's first estimate).
    """

    def __init__(self, fs: float, *, threshold: float = 2.5, min_interval_s: float = 0.5,
                 lead_max_s: float = 0.3, diff_threshold: float | None = None,
                 settle_s: float = 2.0):
        if not (np.isfinite(fs) and fs > 0 and threshold > 0 and min_interval_s > 0
                and lead_max_s >= 0 and settle_s >= 0):
            raise AnalysisInputError("fs, threshold and min_interval_s must be positive")
        self.fs = float(fs)
        self.threshold = float(threshold)
        self.diff_threshold = self.threshold if diff_threshold is None else float(diff_threshold)
        self._gap = max(1, int(round(min_interval_s * fs)))
        self._lead = int(round(lead_max_s * fs))
        self._settle = int(round(settle_s * fs))
        self._n, self._sum, self._dsum = 0, 0.0, 0.0
        self._diff_hist = np.zeros(0)
        self.reset()

    def reset(self) -> None:
        """Start counting again (a new lap): the gravity level and the clock are kept."""
        self._count = self._road = 0
        self._last: tuple[float, float, bool | None] | None = None
        self._open: list | None = None  # [peak index, peak value, road, last index over]

    def _close(self) -> None:
        i, peak, road, _ = self._open
        self._count += 1
        self._road += bool(road)
        self._last = (peak, i / self.fs, road)
        self._open = None

    def feed(self, seat_z, diff_z=None) -> LiveShocks:
        """Add the next samples of the seat's z (and the differential's), m/s²; return the state."""
        z = np.asarray(seat_z, dtype=float).ravel()
        d = None if diff_z is None else np.asarray(diff_z, dtype=float).ravel()
        if d is not None and d.size != z.size:
            raise AnalysisInputError("diff_z and seat_z chunks must hold the same samples")
        start = self._n
        self._sum += float(np.sum(z))
        self._n += z.size
        gravity = self._sum / max(1, self._n)
        dyn = z - gravity
        hist = None
        if d is not None:
            self._dsum += float(np.sum(d))
            hist = np.r_[self._diff_hist, np.abs(d - self._dsum / max(1, self._n))]
        for k in np.flatnonzero(np.abs(dyn) >= self.threshold):
            i = start + int(k)
            if i < self._settle:
                continue
            if self._open is not None and i - self._open[3] >= self._gap:
                self._close()
            if self._open is None or abs(dyn[k]) > abs(self._open[1]):
                road = None
                if hist is not None:
                    j = int(k) + self._diff_hist.size  # position of sample i in hist
                    window = hist[max(0, j - self._lead): j + 1]
                    at = j - window.size + 1 + int(np.argmax(window))
                    road = bool(window.max() >= self.diff_threshold and at < j)
                self._open = [i, float(dyn[k]), road, i]
            else:
                self._open[3] = i
        if self._open is not None and self._n - 1 - self._open[3] >= self._gap:
            self._close()
        if hist is not None:
            self._diff_hist = hist[-self._lead:] if self._lead else np.zeros(0)
        last = self._last
        return LiveShocks(count=self._count, road_count=self._road,
                          last_peak=None if last is None else last[0],
                          last_t_s=None if last is None else last[1],
                          last_road_input=None if last is None else last[2],
                          settling=self._n < self._settle)
