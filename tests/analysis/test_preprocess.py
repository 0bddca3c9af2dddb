"""Preprocessing: gravity projection, held samples, irregular sampling, clipping, trimming."""

from __future__ import annotations

import math

import numpy as np
import pytest
from numpy.testing import assert_allclose

from analysis.errors import AnalysisInputError
from analysis.iso2631 import evaluate_triaxial
from analysis.preparation import prepare
from analysis.preprocess import (
    G0,
    detect_clipping,
    detect_held_samples,
    project_gravity,
    resample_uniform,
    sampling_jitter,
)


def _truth(t):
    """Seat-like acceleration in a level frame: body bounce, wheel hop, sway; gravity on z."""
    z = 0.8 * np.sin(2 * np.pi * 1.2 * t) + 0.4 * np.sin(2 * np.pi * 9.5 * t + 0.3)
    x = 0.3 * np.sin(2 * np.pi * 1.7 * t)
    y = 0.2 * np.sin(2 * np.pi * 0.9 * t + 1.0)
    return np.column_stack([x, y, z + G0])


def _rot_x(deg):
    c, s = math.cos(math.radians(deg)), math.sin(math.radians(deg))
    return np.array([[1, 0, 0], [0, c, -s], [0, s, c]])


def test_gravity_projection_undoes_a_tilt():
    fs = 100.0
    t = np.arange(int(120 * fs)) / fs
    level = _truth(t)
    tilted = level @ _rot_x(25.0).T
    g = project_gravity(tilted)
    assert g.tilt_deg == pytest.approx(25.0, abs=0.2)
    assert g.gravity_magnitude == pytest.approx(G0, rel=1e-3)
    # The vertical is recovered (subtracting 9.81 from the tilted z would give cos(25°) of it).
    assert_allclose(np.std(g.acceleration[:, 2]), np.std(level[:, 2]), rtol=1e-2)
    assert abs(np.mean(g.acceleration[:, 2])) < 1e-9
    naive = np.std(tilted[:, 2] - 9.81)
    assert naive < 0.95 * np.std(level[:, 2])


def test_held_samples_give_the_true_rate():
    rows_fs, true_fs = 200.0, 50.0
    t = np.arange(int(60 * rows_fs)) / rows_fs
    held_t = np.floor(t * true_fs) / true_fs  # sample and hold every 4th row
    v = _truth(held_t)
    h = detect_held_samples(v, t)
    assert h.fraction == pytest.approx(0.75, abs=0.001)
    assert h.true_rate_hz == pytest.approx(50.0, rel=0.01)
    p = prepare({"phone": v}, t=t)
    assert p.fs == 50.0 and p.resampled
    assert any("sample and hold" in w and "50.0 Hz" in w for w in p.warnings)


def test_irregular_sampling_resampled_with_jitter_warning():
    rng = np.random.default_rng(0)
    dt = rng.choice([0.003, 0.010, 0.011, 0.012], size=30000, p=[0.1, 0.5, 0.3, 0.1])
    t = np.cumsum(dt)
    v = _truth(t)
    j = sampling_jitter(t)
    assert j.irregular and j.dt_median_s == pytest.approx(0.010)
    p = prepare({"phone": v}, t=t)
    assert p.resampled
    msg = next(w for w in p.warnings if "irregular" in w)
    assert "std" in msg and "ms" in msg
    # Same evaluation as the regular truth at the same rate (spline interpolation error only).
    fs = p.fs
    tu = np.arange(p.t.size) / fs + t[0]
    ref = evaluate_triaxial(project_gravity(_truth(tu)).acceleration, fs)
    got = evaluate_triaxial(p.channels["phone"], fs)
    assert_allclose(got.axis("z").weighted_rms, ref.axis("z").weighted_rms, rtol=0.01)


def test_resample_drops_repeated_timestamps():
    t = np.array([0.0, 0.01, 0.01, 0.02, 0.03, 0.03, 0.04])
    v = np.arange(7.0)[:, None]
    tu, vu = resample_uniform(t, v, 100.0)
    assert_allclose(tu, [0, 0.01, 0.02, 0.03, 0.04])
    tu, vu = resample_uniform(t, v, 100.0, method="linear")
    assert_allclose(vu[:, 0], [0, 1, 3, 4, 6])


def test_clipping_flat_top_and_rail():
    fs = 100.0
    t = np.arange(int(30 * fs)) / fs
    v = _truth(t) * [1, 1, 2.0]
    clipped = np.minimum(v, 2 * G0)
    c = detect_clipping(clipped)
    assert c.clipped == (False, False, True) and c.n_at_max[2] > 3
    c2 = detect_clipping(v, full_scale=2 * G0)
    assert c2.clipped[2] and c2.fraction_clipped > 0
    # One peak just under ±2 g: not a verdict, but "possible clipping".
    w = _truth(t)
    w[100, 2] = 1.98 * G0
    c3 = detect_clipping(w)
    assert c3.clipped == (False, False, False) and c3.near_range_g == (None, None, 2.0)
    p = prepare({"seat": clipped}, t=t)
    assert any("clipping" in s for s in p.warnings)


def test_trim_and_uniform_rows_with_fs():
    fs = 100.0
    v = _truth(np.arange(int(30 * fs)) / fs)
    p = prepare({"seat": v}, fs=fs, start_s=5.0, end_s=15.0)
    assert p.t.size == 1001 and not p.resampled and p.fs == fs
    assert p.trimmed_s == (5.0, pytest.approx(15.0))


@pytest.mark.parametrize(
    "kwargs, message",
    [
        ({"channels": {"s": np.full((500, 3), np.nan)}, "fs": 100.0}, "NaN"),
        ({"channels": {"s": _truth(np.arange(50) / 100.0)}, "fs": 100.0}, "at least 1 s"),
        ({"channels": {"s": np.ones((500, 3)) * [0, 0, G0]}, "fs": 100.0}, "constant"),
        ({"channels": {"s": np.ones((500, 3))}}, "--fs"),
        ({"channels": {"s": _truth(np.arange(500) / 100.0)}, "fs": 100.0, "start_s": 9.0},
         "trimming"),
        ({"channels": {}}, "no acceleration"),
    ],
)
def test_prepare_bad_input(kwargs, message):
    channels = kwargs.pop("channels")
    with pytest.raises(AnalysisInputError, match=message):
        prepare(channels, **kwargs)


def test_long_gaps_are_cut_out_not_interpolated():
    fs = 100.0
    t = np.arange(int(60 * fs)) / fs
    keep = (t < 20.0) | (t >= 25.0)  # five seconds lost on the link
    v = _truth(t)
    p = prepare({"seat": v[keep]}, t=t[keep])
    assert p.resampled and p.t.size == int(keep.sum())
    assert np.max(np.diff(p.t)) == pytest.approx(5.0 + 1 / fs)
    assert any("gaps longer than" in w and "5.01 s" in w for w in p.warnings)
    tu, vu = resample_uniform(t[keep], v[keep], fs)  # without max_gap_s: interpolated through
    assert tu.size == t.size
