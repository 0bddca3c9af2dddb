"""The road down to short wavelengths and the tyre's contact-patch enveloping (analysis.road)."""

from __future__ import annotations

import numpy as np
import pytest
from scipy.signal import welch

from analysis.errors import AnalysisInputError
from analysis.road import (N_MAX_SHORT, contact_patch_filter, contact_patch_gain, iso8608_profile,
                           spatial_psd)

DX = 0.01  # m
THIRD_OCTAVES = 0.05 * 2 ** (np.arange(0, 23) / 3)  # 0.05 ... 10.1 cycle/m


def _band_means(n, psd, edges):
    return np.array([psd[(n >= a) & (n < b)].mean() for a, b in zip(edges[:-1], edges[1:])])


@pytest.mark.parametrize("seed", [1, 2026])
def test_profile_follows_the_iso8608_slope_from_0_05_to_10_cycles_per_metre(seed):
    # A 700 m loop every 1 cm, to 20 cycle/m (0.05 m wavelength), read back by Welch the way
    # an analyst would: 1/3-octave band means within 40 % of Gd(n) (the lowest band holds
    # two bins of 7 segments, a standard error of about 25 %) and the fitted slope -2 ± 0.05.
    road = iso8608_profile("C", 3.6, 700.0, 1 / DX, seed=seed, n_max=N_MAX_SHORT)
    n, g = welch(road.z, fs=1 / DX, nperseg=2**14)
    ratio = _band_means(n, g, THIRD_OCTAVES) / _band_means(n, spatial_psd(n, "C", n_max=20),
                                                          THIRD_OCTAVES)
    assert np.all((ratio > 0.6) & (ratio < 1.4)), ratio.round(2)
    band = (n >= 0.05) & (n <= 10)
    slope = np.polyfit(np.log10(n[band]), np.log10(g[band]), 1)[0]
    assert slope == pytest.approx(-2.0, abs=0.05)


def test_the_default_band_still_ends_at_the_classification_limit():
    road = iso8608_profile("C", 3.6, 700.0, 1 / DX, seed=3)
    n, g = welch(road.z, fs=1 / DX, nperseg=2**14)
    assert g[(n > 3.2) & (n < 10)].max() < 1e-6 * g[(n > 2) & (n < 2.7)].min()


def test_gain_is_the_moving_average_over_the_patch():
    length = 0.1
    n = np.array([0.0, 1.0, 4.4, 10.0, 20.0])
    gain = contact_patch_gain(n, length)
    np.testing.assert_allclose(gain, np.sin(np.pi * n * length) / (np.pi * n * length + 1e-300)
                               * (n > 0) + (n == 0), atol=1e-12)
    assert gain[0] == 1.0 and abs(gain[3]) < 1e-12 and abs(gain[4]) < 1e-12  # zeros at k/L
    assert contact_patch_gain(5.0, 0.0) == 1.0  # point contact follows everything


def test_filter_is_the_average_over_the_patch_in_space():
    # On a grid where L is a whole odd number of samples, the frequency-domain filter equals
    # the plain circular moving average of those samples (up to the band-limited ends).
    rng = np.random.default_rng(4)
    z = rng.normal(size=4000)
    k = 11  # 0.11 m at 1 cm
    direct = np.convolve(np.r_[z[-(k // 2):], z, z[: k // 2]], np.ones(k) / k, mode="valid")
    ours = contact_patch_filter(z, DX, k * DX)
    # Equal below 8 cycle/m; nearer the grid's Nyquist (50 cycle/m) the discrete average
    # sin(π n k dx)/(k sin(π n dx)) departs from the continuous sinc, so compare below it.
    keep = np.fft.rfftfreq(z.size, DX) < 8
    lo = lambda x: np.fft.irfft(np.fft.rfft(x) * keep, z.size)  # noqa: E731
    np.testing.assert_allclose(lo(ours), lo(direct), atol=0.02 * np.std(lo(direct)))


def test_wheel_input_is_attenuated_below_the_patch_length_as_the_model_says():
    length = 0.1
    road = iso8608_profile("C", 3.6, 700.0, 1 / DX, seed=5, n_max=N_MAX_SHORT)
    wheel = contact_patch_filter(road.z, DX, length)
    n, g = welch(road.z, fs=1 / DX, nperseg=2**14)
    _, w = welch(wheel, fs=1 / DX, nperseg=2**14)
    model = contact_patch_gain(n, length) ** 2
    # Wavelengths far above L pass; 1/3-octave bands to 8 cycle/m follow sinc² within 10 %.
    edges = THIRD_OCTAVES[THIRD_OCTAVES <= 8.1]
    measured = _band_means(n, w, edges) / _band_means(n, g, edges)
    expected = _band_means(n, g * model, edges) / _band_means(n, g, edges)
    np.testing.assert_allclose(measured, expected, rtol=0.10)
    assert measured[0] > 0.99 and measured[-1] < 0.25
    # Around the first zero (n = 1/L = 10 cycle/m) the tyre passes almost nothing.
    near_zero = (n > 9.8) & (n < 10.2)
    assert w[near_zero].mean() < 1e-3 * g[near_zero].mean()


@pytest.mark.parametrize("bad", [-0.1, float("nan"), float("inf")])
def test_bad_patch_length_is_one_line(bad):
    with pytest.raises(AnalysisInputError, match="contact patch length"):
        contact_patch_gain(1.0, bad)


def test_bad_profile_is_one_line():
    with pytest.raises(AnalysisInputError, match="profile must be"):
        contact_patch_filter(np.array([0.0, np.nan, 1.0, 2.0]), DX, 0.1)
    with pytest.raises(AnalysisInputError, match="spacing"):
        contact_patch_filter(np.zeros(10), 0.0, 0.1)
