"""Batched (phone) sampling: the output states the share of time inside holes (intervals over
3× the median) and that a_w is a lower bound there; the resampled values stay in the raw range."""

from __future__ import annotations

import numpy as np
import pytest

from analysis.preparation import prepare
from analysis.preprocess import G0, HOLE_FACTOR, sampling_holes


def _phone_times(seconds: float, rng) -> np.ndarray:
    """Batches of samples 2-7 ms apart with 15-116 ms holes between batches (a phone)."""
    t, out = 0.0, []
    while t < seconds:
        for _ in range(int(rng.integers(5, 30))):
            out.append(t)
            t += rng.uniform(0.002, 0.007)
        t += rng.uniform(0.015, 0.116)
    return np.array(out)


def _holes_by_definition(t):
    dt = np.diff(t)
    hole = dt > HOLE_FACTOR * np.median(dt)
    return int(hole.sum()), float(dt[hole].sum()) / float(dt.sum())


def test_batched_samples_state_the_share_of_time_in_holes_and_a_lower_bound():
    rng = np.random.default_rng(8)
    t = _phone_times(60.0, rng)
    acc = np.column_stack([rng.normal(scale=0.5, size=(t.size, 2)),
                           G0 + rng.normal(scale=1.0, size=t.size)])
    n_holes, share = _holes_by_definition(t)
    p = prepare({"seat": acc}, t=t)
    assert p.resampled and p.holes.n_holes == n_holes
    assert p.holes.share == pytest.approx(share, rel=1e-9)
    line = next(w for w in p.warnings if "holes in the sampling" in w)
    assert f"{100 * share:.1f} % of the time lies inside {n_holes} holes" in line
    assert "over 3× the median" in line and "a_w" in line and "lower bounds" in line
    # PCHIP cannot overshoot: every resampled value lies in the raw range of its axis.
    raw = p.raw_channels["seat"]
    assert np.all(raw.min(axis=0) >= acc.min(axis=0) - 1e-12)
    assert np.all(raw.max(axis=0) <= acc.max(axis=0) + 1e-12)


def test_regular_sampling_has_no_holes_and_cut_gaps_are_not_holes():
    rng = np.random.default_rng(9)
    t = np.arange(6000) / 100.0
    acc = np.column_stack([rng.normal(scale=0.3, size=(t.size, 2)),
                           G0 + rng.normal(scale=0.5, size=t.size)])
    p = prepare({"seat": acc}, t=t)
    assert p.holes is None and not any("holes" in w for w in p.warnings)
    # A 2 s gap is cut out (not bridged): it is no hole, and the rest is regular.
    keep = (t < 20.0) | (t >= 22.0)
    h = sampling_holes(t[keep], max_gap_s=0.2)
    assert h.n_holes == 0 and h.share == 0.0
