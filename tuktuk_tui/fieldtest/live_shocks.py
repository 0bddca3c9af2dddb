"""The live shock counter's data side: feeds :class:`analysis.shock_counter.LiveShockCounter`
with the seat's and the differential's z as the samples arrive, and starts it again at a lap's
start.

The live feed hands every new chunk (the samples since the last redraw tick) to :meth:`feed`;
the counter keeps its gravity level and its clock across laps (:meth:`lap_started` only clears
the count), so the shocks counted in a lap are those :func:`analysis.shock_events.find_shocks`
finds in the recorded lap afterwards (same threshold and minimum interval).
"""

from __future__ import annotations

from tuktuk_tui.ui.widgets.shock_counter import ShockReading

__all__ = ["LiveShocks", "THRESHOLD_M_S2", "MIN_INTERVAL_S"]

#: The shock definition of ``tuktuk shocks`` and the report bundle (|dynamic seat z|, m/s²).
THRESHOLD_M_S2 = 2.5
#: Samples over the threshold closer than this are one shock, s.
MIN_INTERVAL_S = 0.5


class LiveShocks:
    """The counter of one connection; built at the first samples, at the link's rate."""

    def __init__(self, *, threshold: float = THRESHOLD_M_S2,
                 min_interval_s: float = MIN_INTERVAL_S) -> None:
        self.threshold = float(threshold)
        self.min_interval_s = float(min_interval_s)
        self._counter = None
        self.reading: ShockReading | None = None
        """The last state, None before the first samples."""

    def feed(self, seat_z, diff_z, fs: float) -> ShockReading:
        """Count the new samples (seat and differential z, m/s², same length) at rate ``fs``."""
        from analysis.shock_counter import LiveShockCounter

        if self._counter is None:
            self._counter = LiveShockCounter(fs, threshold=self.threshold,
                                             min_interval_s=self.min_interval_s)
        s = self._counter.feed(seat_z, diff_z)
        self.reading = ShockReading(s.count, s.road_count, s.last_peak, s.settling,
                                    self.threshold)
        return self.reading

    def lap_started(self) -> None:
        """A lap starts: count from zero (the gravity level is kept)."""
        if self._counter is not None:
            self._counter.reset()
            old = self.reading
            self.reading = ShockReading(0, 0, None, bool(old and old.settling), self.threshold)
