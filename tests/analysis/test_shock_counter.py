"""The live shock counter (analysis.shock_counter) finds what the offline table finds."""

from __future__ import annotations

import doctest

import numpy as np
import pytest

import analysis.shock_counter
from analysis.errors import AnalysisInputError
from analysis.shock_counter import LiveShockCounter
from analysis.shock_events import find_shocks
from tuktuk_tui.device.protocol import G0, lsb_per_g
from tuktuk_tui.sim.virtual import VirtualTukTuk


def _lap_with_shocks(seed: int = 3):
    """40 s of the virtual tuk-tuk at 40 km/h with potholes (wheel first) and seat-only jolts."""
    tuk = VirtualTukTuk(speed_kmh=40.0, seed=seed)
    fs = float(tuk.rate_hz)
    counts, _ = tuk.counts(int(40 * fs))
    acc = counts.astype(float) * (G0 / lsb_per_g(tuk.range_g))
    seat, diff = acc[:, 2].copy(), acc[:, 5].copy()
    rng = np.random.default_rng(seed)
    for at in range(int(3 * fs), seat.size - 200, int(2.7 * fs)):
        size = rng.uniform(5.0, 30.0) * rng.choice([-1.0, 1.0])
        if rng.random() < 0.6:
            diff[at:at + 6] += 3 * size * np.sin(np.pi * np.arange(6) / 6)
            at += 10
        seat[at:at + 15] += size * np.sin(np.pi * np.arange(15) / 15)
    return fs, seat, diff


def test_chunked_live_count_matches_the_offline_table():
    fs, seat, diff = _lap_with_shocks()
    # The wheel's own road input at 40 km/h peaks near 18 m/s²: a differential threshold above
    # it leaves the seat-only jolts "not from the road", so both kinds are compared.
    table = find_shocks(seat, fs, diff_z=diff, diff_threshold=20.0)
    rng = np.random.default_rng(0)
    edges = np.sort(rng.choice(np.arange(1, seat.size), 300, replace=False))
    counter = LiveShockCounter(fs, diff_threshold=20.0)
    for s_chunk, d_chunk in zip(np.split(seat, edges), np.split(diff, edges)):
        state = counter.feed(s_chunk, d_chunk)
    offline = [e for e in table.events if e.t_s >= 2.0]
    assert len(offline) >= 10
    assert state.count == len(offline)
    assert state.road_count == sum(1 for e in offline if e.road_input)
    assert 0 < state.road_count < state.count
    last = offline[-1]
    assert state.last_t_s == pytest.approx(last.t_s, abs=1 / fs)
    assert state.last_peak == pytest.approx(last.peak, abs=0.1)
    assert state.last_road_input == last.road_input and not state.settling


def test_nothing_counted_while_settling_and_reset_starts_a_lap():
    fs = 250.0
    z = np.full(int(6 * fs), 9.81)
    z[100:110] += 20.0          # at 0.4 s: still settling
    z[1000:1010] += 20.0        # at 4 s
    counter = LiveShockCounter(fs)
    first = counter.feed(z[:200])
    assert first.settling and first.count == 0
    assert counter.feed(z[200:]).count == 1
    counter.reset()   # a new lap: the count restarts, the gravity level and the clock go on
    again = counter.feed(z[:1200])
    assert again.count == 2 and again.last_t_s == pytest.approx(6.0 + 4.0)
    assert again.last_road_input is None and not again.settling


def test_bad_settings_are_refused():
    with pytest.raises(AnalysisInputError):
        LiveShockCounter(0.0)
    with pytest.raises(AnalysisInputError):
        LiveShockCounter(250.0).feed(np.zeros(10), np.zeros(9))


def test_docstring_examples_hold():
    result = doctest.testmod(analysis.shock_counter, optionflags=doctest.ELLIPSIS)
    assert result.attempted > 0 and result.failed == 0
