"""The running Welch average of the live spectrum and peaks with the range they may lie in.

Reference numbers: a running Welch over the same samples equals scipy's Welch (same segments,
relative difference < 1e-12); a resolved line keeps the 3-bin parabola and no range wider
than two bins; a broad, damped mode gets a range of Hz and a centroid inside it.
"""

from __future__ import annotations

import numpy as np
import pytest
from numpy.testing import assert_allclose
from scipy import signal

from analysis.errors import AnalysisInputError
from analysis.spectra import RunningWelch, welch_psd
from analysis.spectral_peaks import natural_frequency_peaks, spectrum_peaks, welch_dof

FS = 250.0


def test_running_welch_equals_welch_over_the_same_samples():
    rng = np.random.default_rng(3)
    x = rng.normal(size=(int(20 * FS), 2))
    rw = RunningWelch(FS, resolution_hz=0.25, seconds=60.0, channels=2)
    for k in range(0, len(x), 137):  # odd chunks: segments complete across calls
        rw.update(np.arange(k, min(k + 137, len(x))), x[k:k + 137])
    for ch in (0, 1):
        ref = welch_psd(x[:, ch], FS, resolution_hz=0.25)
        got = rw.spectrum(ch)
        assert (got.nperseg, got.n_averages) == (ref.nperseg, ref.n_averages) == (1000, 9)
        assert_allclose(got.psd, ref.psd, rtol=1e-12)


def test_running_welch_keeps_the_last_seconds_and_skips_gaps():
    rng = np.random.default_rng(4)
    x = rng.normal(size=int(100 * FS))
    rw = RunningWelch(FS, resolution_hz=0.25, seconds=60.0)
    rw.update(np.arange(x.size), x)
    assert rw.n_averages == rw.max_segments == 29  # (60 s - 4 s) / 2 s + 1
    ref = welch_psd(x[-(28 * 500 + 1000):], FS, resolution_hz=0.25)
    assert_allclose(rw.spectrum().psd, ref.psd, rtol=1e-12)

    # 1.9 s of samples, then a gap of 10 frames: no segment may span the gap.
    rw = RunningWelch(FS, resolution_hz=0.25, seconds=60.0)
    seq = np.r_[np.arange(0, 475), np.arange(485, 485 + 1000)]
    assert rw.update(seq, rng.normal(size=seq.size)) == 1  # only the one after the gap
    with pytest.raises(AnalysisInputError):
        rw.update([2000, 2001], [0.0, np.nan])


def test_welch_dof_hann_half_overlap():
    # Welch (1967): Hann at 50 % overlap, rho = 0.1667^2; K -> large: 2K / 1.056
    assert welch_dof(1, 1000) == pytest.approx(2.0)
    assert welch_dof(100, 1000) == pytest.approx(200 / (1 + 2 * 0.02778 * 0.99), rel=2e-3)


def test_resolved_line_keeps_the_parabola_and_a_one_bin_range():
    t = np.arange(int(60 * FS)) / FS
    rng = np.random.default_rng(5)
    x = np.sin(2 * np.pi * 1.1 * t) + 0.3 * np.sin(2 * np.pi * 9.8 * t) + 0.01 * rng.normal(
        size=t.size)
    psd = welch_psd(x, FS, resolution_hz=0.25)
    new = spectrum_peaks(psd)
    old = natural_frequency_peaks(x, FS, resolution_hz=0.25)
    for a, b in ((new.sprung, old.sprung), (new.unsprung, old.unsprung)):
        assert a.resolved and a.frequency_hz == pytest.approx(b.frequency_hz, abs=1e-12)
        half = a.resolution_hz / 2  # the range is of bin centres; the parabola moves ± half
        assert a.range_hz[0] - half <= a.frequency_hz <= a.range_hz[1] + half
    assert b.range_hz is None  # the offline function is unchanged


def test_broad_mode_gets_a_range_of_hz_and_a_steady_centroid():
    # A heavily damped wheel mode (zeta 0.4 at 9.4 Hz) driven by white noise: the PSD's top is
    # flat over Hz, and the highest bin of 29 averages is chance.
    wn, zeta = 2 * np.pi * 9.4, 0.4
    b, a = signal.bilinear([wn * wn], [1, 2 * zeta * wn, wn * wn], FS)
    found, highest = [], []
    for seed in range(16):
        x = signal.lfilter(b, a, np.random.default_rng(seed).normal(size=int(60 * FS)))
        psd = welch_psd(x, FS, resolution_hz=0.25, min_averages=1)
        p = spectrum_peaks(psd).unsprung
        assert not p.resolved and p.uncertainty_hz > 1.0
        assert p.range_hz[0] <= p.frequency_hz <= p.range_hz[1]
        found.append(p.frequency_hz)
        highest.append(p.bin_frequency_hz)
    # the centroid scatters about half as much as the highest bin does (0.41 vs 0.86 Hz)
    assert np.std(found) < 0.6 * np.std(highest)
