"""The live shock counter's feeder: chunks of any size give the shocks the offline definition
finds in the same samples, and a lap's start counts from zero again."""

from __future__ import annotations

import numpy as np

from analysis.shock_events import find_shocks
from tuktuk_tui.fieldtest.live_shocks import MIN_INTERVAL_S, THRESHOLD_M_S2, LiveShocks

FS = 250.0


def _ride(seconds: float, bumps) -> tuple[np.ndarray, np.ndarray]:
    rng = np.random.default_rng(4)
    n = int(seconds * FS)
    t = np.arange(n) / FS
    seat = 9.80665 + 0.5 * np.sin(2 * np.pi * 1.1 * t) + rng.normal(0, 0.05, n)
    diff = 9.80665 + 1.5 * np.sin(2 * np.pi * 10 * t) + rng.normal(0, 0.05, n)
    k = np.arange(13)
    for at, peak in bumps:
        i = int(at * FS)
        seat[i + k] += peak * np.sin(np.pi * k / 13)
        diff[i - 10 + k] += 2 * abs(peak) * np.sin(np.pi * k / 13)
    return seat, diff


def test_chunks_give_the_offline_shocks_and_a_lap_start_resets_the_count():
    seat, diff = _ride(40.0, [(5.0, 6.0), (12.0, -4.0), (12.2, 3.0), (30.0, 8.0)])
    offline = find_shocks(seat, FS, diff_z=diff, threshold=THRESHOLD_M_S2,
                          min_interval_s=MIN_INTERVAL_S)
    assert len(offline.events) == 3  # the two bumps 0.2 s apart are one shock
    live = LiveShocks()
    for chunk in np.array_split(np.arange(int(25 * FS)), 61):  # uneven redraw ticks
        reading = live.feed(seat[chunk], diff[chunk], FS)
    assert (reading.count, reading.road_count) == (2, 2)
    assert abs(reading.last_peak - offline.events[1].peak) < 0.05
    live.lap_started()
    assert (live.reading.count, live.reading.last_peak) == (0, None)
    reading = live.feed(seat[int(25 * FS):], diff[int(25 * FS):], FS)
    assert reading.count == 1 and abs(reading.last_peak - offline.events[2].peak) < 0.05


def test_nothing_is_counted_while_the_gravity_level_settles():
    seat, diff = _ride(10.0, [(1.0, 9.0)])
    reading = LiveShocks().feed(seat[: int(1.5 * FS)], diff[: int(1.5 * FS)], FS)
    assert reading.settling and reading.count == 0
