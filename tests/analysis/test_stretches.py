"""Spectra over gap-free stretches (analysis.stretches pieces and plans, analysis.spectra
estimates): never a Welch segment across a junction.

Reference numbers beside each case: segment counts are 1 + (n - nperseg) // hop, hop =
nperseg - nperseg // 2 (scipy's Welch without padding); PSDs are checked against a plain
numpy mean over Hann segments, and a single piece against scipy's Welch of its rows.
"""

from __future__ import annotations

import numpy as np
import pytest
from numpy.testing import assert_allclose
from scipy import signal

from analysis import spectra, stretches
from analysis.errors import AnalysisInputError
from analysis.stretches import Piece

FS = 250.0
# Seat over differential: the sprung half of a quarter car, body mode 1.1 Hz, zeta 0.3
# (eq. 4 with the masses divided out), discretised by the bilinear transform.
W0, ZETA = 2 * np.pi * 1.1, 0.3
B, A = signal.bilinear([2 * ZETA * W0, W0 ** 2], [1, 2 * ZETA * W0, W0 ** 2], FS)


def _laps(n_laps: int, lap_s: float, seed: int, noise: float = 1.0):
    """Differential x and seat y of separate laps placed end to end, and the laps' pieces.

    Each lap is its own drive: its own 0.05 Hz swell (road grade, phase at random), its own
    offset, and a seat that responded to this lap's road since well before the lap began.
    """
    rng = np.random.default_rng(seed)
    n_lap, warm = int(lap_s * FS), int(30 * FS)
    xs, ys, pieces, start = [], [], [], 0
    for k in range(n_laps):
        t = np.arange(n_lap + warm) / FS
        x = (rng.normal(0, noise, t.size) + 2 * np.sin(2 * np.pi * 0.05 * t + rng.uniform(0, 6.3))
             + rng.uniform(-3, 3))
        y = signal.lfilter(B, A, x)
        xs.append(x[-n_lap:])
        ys.append(y[-n_lap:])
        pieces.append(Piece(start, start + n_lap, f"lap {k + 1}"))
        start += n_lap
    return np.concatenate(xs), np.concatenate(ys), tuple(pieces)


def _joined(x, pieces):
    """The old report's input: each lap's mean removed, laps concatenated end to end."""
    return np.concatenate([x[p.start:p.stop] - x[p.start:p.stop].mean() for p in pieces])


def _manual_psd(x, pieces, nper):
    """Mean over every Hann segment inside the pieces of the one-sided density (numpy only)."""
    w = np.hanning(nper + 1)[:-1]  # periodic Hann, as scipy's get_window("hann")
    hop = nper - nper // 2
    acc, k = 0.0, 0
    for p in pieces:
        for s in range(p.start, p.stop - nper + 1, hop):
            seg = x[s:s + nper]
            acc = acc + np.abs(np.fft.rfft(w * (seg - seg.mean()))) ** 2
            k += 1
    psd = acc / k / (FS * np.sum(w ** 2))
    psd[1:-1] *= 2.0  # one-sided; DC and Nyquist (even nper) not doubled
    return psd, k


def test_segment_bookkeeping_counts_each_piece_and_skips_the_short_one():
    pieces = (Piece(0, 15000, "lap 1"), Piece(20000, 29000, "lap 2"), Piece(30000, 31200, "lap 3"))
    plan = stretches.plan_segments(pieces, FS, resolution_hz=0.1, min_averages=8)
    # 0.1 Hz at 250 Hz: 2500 samples, hop 1250: 1 + 12500 // 1250 = 11, 1 + 6500 // 1250 = 6.
    assert (plan.nperseg, plan.noverlap, plan.resolution_hz) == (2500, 1250, 0.1)
    assert [(p.label, p.n_segments) for p in plan.used] == [("lap 1", 11), ("lap 2", 6)]
    assert [(p.label, p.n_samples, p.n_segments) for p in plan.skipped] == [("lap 3", 1200, 0)]
    assert plan.n_segments == 17
    assert (plan.n_samples_used, plan.n_samples_skipped) == (24000, 1200)
    text = plan.describe()
    assert "17 Welch segments of 2500 samples" in text and "0.1 Hz" in text
    assert "lap 1: 11, lap 2: 6" in text and "lap 3, 1200 samples" in text and "left out" in text


@pytest.mark.parametrize("n", [40, 300, 2600, 9000, 31500])
def test_one_piece_is_exactly_the_one_record_estimate(n):
    x = np.random.default_rng(n).normal(size=n + 100)
    one = spectra.welch_psd(x[50:50 + n], FS, resolution_hz=0.1)
    mine = spectra.welch_psd(x, FS, pieces=(Piece(50, 50 + n),), resolution_hz=0.1)
    # The segment is the longest up to 10 s (0.1 Hz) that still gives 8 averages.
    fits = [c for c in range(8, min(2500, n) + 1) if 1 + (n - c) // (c - c // 2) >= 8]
    assert one.nperseg == max(fits)
    assert mine.plan.nperseg == one.nperseg and mine.n_averages == one.n_averages
    f, ref = signal.welch(x[50:50 + n], fs=FS, window="hann", nperseg=one.nperseg,
                          noverlap=one.nperseg // 2, detrend="constant")
    assert np.array_equal(mine.psd, one.psd) and np.array_equal(one.psd, ref)


def test_psd_is_the_mean_over_every_segment_of_every_piece():
    x, _, pieces = _laps(3, 23.0, seed=4)
    got = spectra.welch_psd(x, FS, pieces=pieces, resolution_hz=0.25)
    want, k = _manual_psd(x, pieces, got.plan.nperseg)
    assert got.plan.nperseg == 1000 and k == got.plan.n_segments == 3 * 10  # 1 + 4750 // 500
    assert_allclose(got.psd, want, rtol=1e-10)


def test_joining_laps_adds_low_frequency_power_the_stretches_do_not():
    # Quiet road (0.1 m/s² white noise: PSD 2 sigma² / fs flat) plus each lap's own swell:
    # glued end to end, every junction is a step of up to 4 m/s² that leaks into all bins.
    x, _, pieces = _laps(4, 30.0, seed=1, noise=0.1)
    truth = 2 * 0.1 ** 2 / FS
    per = spectra.welch_psd(x, FS, pieces=pieces, resolution_hz=0.1)
    joined = spectra.welch_psd(_joined(x, pieces), FS, resolution_hz=0.1)
    band = (per.frequency_hz >= 0.5) & (per.frequency_hz <= 3.0)
    # Reference (seed 1): per stretch 1.03 x the truth, joined 58 x.
    assert np.mean(per.psd[band]) == pytest.approx(truth, rel=0.3)
    assert np.mean(joined.psd[band]) > 3 * truth  # what the old report measured


def test_transmissibility_per_stretch_matches_the_model_and_a_continuous_record():
    x, y, pieces = _laps(4, 30.0, seed=1)
    st = spectra.transmissibility(x, y, FS, pieces=pieces, resolution_hz=0.25)
    f = st.frequency_hz
    band = (f >= 2.0) & (f <= 10.0)
    h_true = signal.freqz(B, A, worN=f, fs=FS)[1]
    # One 120 s drive without junctions, the same estimator: the single-record truth.
    xc, yc, _ = _laps(1, 120.0, seed=2)
    cont = spectra.transmissibility(xc, yc, FS, resolution_hz=0.25)
    joined = spectra.transmissibility(_joined(x, pieces), _joined(y, pieces), FS, resolution_hz=0.25)
    # Reference (seed 1): per stretch min coherence 0.972, |H1/H - 1| <= 0.022; continuous
    # 0.974, 0.021; joined 0.217, 0.44.
    assert st.coherence[band].min() > 0.95
    assert cont.coherence[band].min() > 0.95
    assert np.max(np.abs(st.h1[band] / h_true[band] - 1)) < 0.05
    assert joined.coherence[band].min() < 0.5
    assert np.max(np.abs(joined.h1[band] / h_true[band] - 1)) > 0.2
    assert st.plan.n_segments == 4 * 14 and st.n_averages == 56  # 1 + 6500 // 500


def test_coherence_divides_the_averaged_spectra_not_averages_ratios():
    x, y, pieces = _laps(2, 20.0, seed=7)
    st = spectra.transmissibility(x, y, FS, pieces=pieces, resolution_hz=0.25)
    kw = dict(fs=FS, window="hann", nperseg=st.plan.nperseg, noverlap=st.plan.noverlap)
    parts = []
    for p in st.plan.used:
        _, pxx = signal.welch(x[p.start:p.stop], **kw)
        _, pyy = signal.welch(y[p.start:p.stop], **kw)
        _, pxy = signal.csd(x[p.start:p.stop], y[p.start:p.stop], **kw)
        parts.append((p.n_segments, pxx, pyy, pxy))
    n = sum(w for w, *_ in parts)
    gxx, gyy, gxy = (sum(w * s[i] for w, *s in parts) / n for i in range(3))
    assert_allclose(st.h1, gxy / gxx, rtol=1e-10)
    assert_allclose(st.coherence, np.abs(gxy) ** 2 / (gxx * gyy), rtol=1e-10)


def test_split_pieces_cuts_at_gaps_and_missing_rows_and_names_the_parts():
    t = np.arange(10000) / FS
    finite = np.ones(10000, bool)
    finite[7000:7010] = False  # ten missing rows inside lap 2
    got = stretches.split_pieces([(0, 4000), slice(5000, 10000)], breaks=(2500, 4500, 6000),
                                 finite=finite, labels=["lap 1", "lap 2"], t=t)
    assert [(p.start, p.stop) for p in got] == [(0, 2500), (2500, 4000), (5000, 6000),
                                                (6000, 7000), (7010, 10000)]
    assert got[0].label == "lap 1 0.0–10.0 s" and got[-1].label == "lap 2 28.0–40.0 s"
    whole = stretches.split_pieces([(0, 4000)], labels=["lap 1"])
    assert whole == (Piece(0, 4000, "lap 1"),)
    assert stretches.longest_piece(got) == got[-1]


def test_nothing_long_enough_is_a_clear_error():
    with pytest.raises(AnalysisInputError, match="no gap-free stretch"):
        spectra.welch_psd(np.zeros(100), FS, pieces=(Piece(0, 5), Piece(10, 15)))
    with pytest.raises(AnalysisInputError, match="NaN"):
        spectra.welch_psd(np.r_[np.zeros(50), np.nan, np.zeros(49)], FS,
                          pieces=(Piece(0, 100),))
    with pytest.raises(AnalysisInputError, match="resolution"):
        stretches.plan_segments((Piece(0, 100),), FS, resolution_hz=float("nan"), min_averages=8)
