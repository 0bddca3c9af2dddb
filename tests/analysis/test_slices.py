"""Weighting once per continuous stretch and evaluating slices of it (ISO 2631-1 clause 6)."""

from __future__ import annotations

import numpy as np
import pytest

from analysis import iso2631
from analysis.errors import AnalysisInputError
from analysis.preprocess import continuous_breaks, gap_threshold_s
from analysis.weighting import weight

FS = 250.0


def _noise(n, seed=0):
    from scipy import signal as sg

    rng = np.random.default_rng(seed)
    return sg.sosfiltfilt(sg.butter(4, [0.3, 40.0], btype="band", fs=FS, output="sos"),
                          rng.normal(size=n))


def test_evaluate_axis_is_evaluate_weighted_of_the_weighted_signal():
    x = _noise(int(40 * FS))
    a = iso2631.evaluate_axis(x, FS, axis="z")
    b = iso2631.evaluate_weighted(weight(x, FS, "Wk"), FS, axis="z", unweighted=x)
    assert a == b


def test_slice_numbers_are_direct_computations_on_the_slice():
    x = _noise(int(60 * FS), seed=1)
    w = iso2631.weight_continuous(x, FS, "Wk")
    aw = weight(x, FS, "Wk")
    np.testing.assert_array_equal(w.weighted, aw)
    run = iso2631.running_rms(aw, FS)
    for sl in (slice(2500, 3250), slice(100, 900), slice(10000, 14000)):
        ev = iso2631.evaluate_weighted(w.weighted[sl], FS, axis="z", running=w.running(sl),
                                       unweighted=x[sl])
        s = aw[sl]
        rms = np.sqrt(np.mean(s * s))
        np.testing.assert_allclose(ev.weighted_rms, rms, rtol=1e-9)
        np.testing.assert_allclose(ev.vdv, (np.sum(s ** 4) / FS) ** 0.25, rtol=1e-9)
        np.testing.assert_allclose(ev.peak, np.max(np.abs(s)), rtol=1e-9)
        np.testing.assert_allclose(ev.crest_factor, np.max(np.abs(s)) / rms, rtol=1e-9)
        # MTVV: the running r.m.s. of the whole stretch over the slice; only full 1 s windows
        # of the stretch count (the slice at 100 starts inside the stretch's first second).
        full = np.arange(len(x))[sl] >= FS - 1
        np.testing.assert_allclose(ev.mtvv, np.max(run[sl][full]), rtol=1e-9)
        assert ev.n_samples == sl.stop - sl.start


def test_short_stretches_weighted_alone_differ_from_slices():
    """Why slicing: 3 s weighted on its own is not the same samples weighted in context."""
    x = _noise(int(60 * FS), seed=2)
    aw = weight(x, FS, "Wk")
    diffs = []
    for i0 in range(int(5 * FS), int(50 * FS), int(3 * FS)):
        sl = slice(i0, i0 + int(3 * FS))
        alone = iso2631.evaluate_axis(x[sl], FS).weighted_rms
        diffs.append(abs(alone / np.sqrt(np.mean(aw[sl] ** 2)) - 1))
    assert np.median(diffs) > 0.005


def test_weighting_never_crosses_a_break():
    x = np.r_[_noise(int(20 * FS), seed=3) * 5.0, _noise(int(20 * FS), seed=4) * 0.2]
    k = int(20 * FS)
    w = iso2631.weight_continuous(x, FS, "Wk", breaks=[k])
    assert w.stretches == ((0, k), (k, x.size))
    np.testing.assert_array_equal(w.weighted[:k], weight(x[:k], FS, "Wk"))
    np.testing.assert_array_equal(w.weighted[k:], weight(x[k:], FS, "Wk"))
    np.testing.assert_array_equal(w.running_linear[k:], iso2631.running_rms(w.weighted[k:], FS))
    # The running r.m.s. restarts after the break: its first second is not a full window.
    assert not w.full_window[k:k + int(FS) - 1].any() and w.full_window[k + int(FS) - 1]
    joined = weight(x, FS, "Wk")
    assert not np.allclose(joined[k:k + 500], w.weighted[k:k + 500], rtol=1e-3)


def test_missing_samples_split_the_stretch_and_stay_missing():
    x = _noise(int(20 * FS), seed=5)
    x[2000:2010] = np.nan
    w = iso2631.weight_continuous(x, FS, "Wd")
    assert w.stretches == ((0, 2000), (2010, x.size))
    assert np.all(np.isnan(w.weighted[2000:2010]))
    np.testing.assert_array_equal(w.weighted[2010:], weight(x[2010:], FS, "Wd"))
    with pytest.raises(AnalysisInputError, match="NaN"):
        iso2631.evaluate_weighted(w.weighted[1500:2500], FS, running=w.running(slice(1500, 2500)))


def test_continuous_breaks_from_time_sequence_and_recorded_gaps():
    t = np.arange(1000) / FS
    assert continuous_breaks(t, FS) == ()
    t_gap = np.r_[t[:400], t[400:] + 1.0]
    assert continuous_breaks(t_gap, FS) == (400,)
    seq = np.r_[np.arange(400), np.arange(400, 1000) + 500]  # 2 s of lost frames
    assert continuous_breaks(t, FS, seq=seq) == (400,)
    seq_small = np.r_[np.arange(400), np.arange(400, 1000) + 3]  # 12 ms: joined
    assert continuous_breaks(t, FS, seq=seq_small) == ()
    # A recorded gap (t_start, t_end) breaks at the first sample from t_end on, when it is
    # longer than the cut threshold; a shorter one is joined.
    assert continuous_breaks(t, FS, gaps=[(1.0, 2.0)]) == (500,)
    assert continuous_breaks(t, FS, gaps=[(1.0, 1.0 + 0.5 * gap_threshold_s(FS))]) == ()


def test_triaxial_select_equals_slices_of_the_whole():
    acc = np.column_stack([_noise(int(30 * FS), s) for s in (7, 8, 9)])
    sl = slice(int(10 * FS), int(13 * FS))
    ev = iso2631.evaluate_triaxial(acc, FS, select=sl)
    for i, ax in enumerate("xyz"):
        aw = weight(acc[:, i], FS, "Wk" if ax == "z" else "Wd")
        np.testing.assert_allclose(ev.axis(ax).weighted_rms, np.sqrt(np.mean(aw[sl] ** 2)),
                                   rtol=1e-9)
    assert ev.axis("z").n_samples == 750
    wf = weight(acc[:, 2], FS, "Wf")  # MSDV too: Wf (0.1 Hz high-pass) over the whole record
    np.testing.assert_allclose(ev.msdv.msdv, np.sqrt(np.sum(wf[sl] ** 2) / FS), rtol=1e-9)
