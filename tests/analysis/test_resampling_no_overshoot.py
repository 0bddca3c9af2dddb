"""Resampling onto the uniform grid never invents acceleration.

Lost frames and a phone's batch holes are filled by an interpolation that cannot overshoot
(PCHIP): the resampled values stay inside the range of the raw ones, and a lap's weighted peak
and a_w stay at the truth of the same signal without the holes.
"""

from __future__ import annotations

import numpy as np
import pytest

from analysis.iso2631 import evaluate_triaxial
from analysis.preparation import prepare
from analysis.preprocess import resample_uniform

FS = 250.0
G0 = 9.80665


def _phone_times(seconds: float, rng) -> np.ndarray:
    """Batches of samples 2-7 ms apart with 15-116 ms holes between batches (a phone)."""
    t, out = 0.0, []
    while t < seconds:
        for _ in range(int(rng.integers(5, 30))):
            out.append(t)
            t += rng.uniform(0.002, 0.007)
        t += rng.uniform(0.015, 0.116)
    return np.array(out)


def test_batched_samples_resample_inside_the_raw_range():
    rng = np.random.default_rng(3)
    t = _phone_times(60.0, rng)
    x = rng.normal(scale=2.0, size=t.size)  # broadband: a spline swings across every hole
    _, resampled = resample_uniform(t, x[:, None], 200.0)
    assert resampled.min() >= x.min() and resampled.max() <= x.max()
    _, spline = resample_uniform(t, x[:, None], 200.0, method="cubic")
    assert spline.max() > x.max() or spline.min() < x.min()  # what the default avoids


def test_lost_frames_leave_peak_and_a_w_at_the_truth():
    rng = np.random.default_rng(11)
    n = int(60 * FS)
    t = np.arange(n) / FS
    seat = np.column_stack([0.08 * rng.normal(size=n), 0.08 * rng.normal(size=n),
                            G0 + 0.05 * rng.normal(size=n)])
    keep = np.ones(n, bool)
    for start in (7.3, 19.9, 33.0, 41.5, 52.2):  # runs of 3-12 lost frames
        i = int(start * FS)
        keep[i:i + int(rng.integers(3, 13))] = False
    truth = evaluate_triaxial(prepare({"seat": seat}, t=t).channels["seat"], FS).axis("z")
    damaged = prepare({"seat": seat[keep]}, t=t[keep])
    assert damaged.fs == FS and damaged.t.size == n
    got = evaluate_triaxial(damaged.channels["seat"], FS).axis("z")
    # A cubic spline gave +62 % on the peak and +1.9 % on a_w of such a lap.
    assert got.peak == pytest.approx(truth.peak, rel=0.01)
    assert got.weighted_rms == pytest.approx(truth.weighted_rms, rel=0.01)
    assert any("PCHIP" in n for n in damaged.notes)
