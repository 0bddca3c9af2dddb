"""Spectra: PSD scaling (Parseval), amplitude of a sine, sprung/unsprung peaks with resolution,
band r.m.s., and H1 transmissibility of a known filter with coherence."""

from __future__ import annotations

import math

import numpy as np
import pytest
from numpy.testing import assert_allclose
from scipy import signal

from analysis.errors import AnalysisInputError
from analysis.spectra import amplitude_spectrum, band_rms, transmissibility, welch_psd
from analysis.spectral_peaks import natural_frequency_peaks

FS = 250.0


def test_welch_psd_integrates_to_variance():
    rng = np.random.default_rng(0)
    x = rng.normal(scale=0.7, size=int(300 * FS))
    p = welch_psd(x, FS)
    assert_allclose(p.resolution_hz, FS / p.nperseg)
    assert p.resolution_hz == pytest.approx(0.1, rel=0.01)
    assert_allclose(np.trapezoid(p.psd, p.frequency_hz), 0.49, rtol=0.03)
    short = welch_psd(x[: int(20 * FS)], FS)  # 20 s: segments shortened to keep 8 averages
    assert short.n_averages >= 8 and short.resolution_hz > 0.1


def test_amplitude_spectrum_reads_sine_amplitude():
    t = np.arange(int(100 * FS)) / FS
    a = amplitude_spectrum(2.0 * np.sin(2 * np.pi * 5.0 * t) + 9.81, FS)
    i = int(np.argmax(a.amplitude))
    assert a.frequency_hz[i] == pytest.approx(5.0)
    assert_allclose(a.amplitude[i], 2.0, rtol=1e-3)
    assert a.resolution_hz == pytest.approx(0.01)


def test_sprung_and_unsprung_peaks_from_two_resonances():
    # Road-like noise through a body mode at 1.12 Hz and a wheel mode at 9.9 Hz.
    rng = np.random.default_rng(4)
    n = int(600 * FS)
    e = rng.normal(size=n)
    body = signal.lfilter(*signal.iirpeak(1.12, 8, fs=FS), e)
    wheel = signal.lfilter(*signal.iirpeak(9.9, 10, fs=FS), e)
    p = natural_frequency_peaks(body + 0.5 * wheel, FS)
    assert abs(p.sprung.frequency_hz - 1.12) < p.sprung.resolution_hz
    assert abs(p.unsprung.frequency_hz - 9.9) < p.unsprung.resolution_hz
    assert p.sprung.resolution_hz == pytest.approx(0.1, rel=0.01)
    assert not p.sprung.at_band_edge and p.sprung.prominence > 10
    assert p.warnings == ()


def test_peak_warnings_low_rate_and_slope():
    rng = np.random.default_rng(8)
    # Noise through a 0.3 Hz low-pass: the PSD only falls through 0.5-3 Hz (a slope, no peak).
    x = signal.lfilter(*signal.butter(4, 0.3, fs=30.0), rng.normal(size=int(120 * 30.0)))
    p = natural_frequency_peaks(x, 30.0)
    assert any("Nyquist" in w for w in p.warnings)
    # Only a slope in 0.5-3 Hz, falling from the 0.5 Hz edge: no peak in band, and why.
    assert p.sprung is None and "0.5 Hz band edge" in p.sprung_reason
    assert any("0.5-3 Hz band: no peak in band" in w for w in p.warnings)


def test_band_rms_parseval():
    t = np.arange(int(100 * FS)) / FS
    x = np.sin(2 * np.pi * 2.0 * t) + 0.5 * np.sin(2 * np.pi * 6.0 * t)
    b = band_rms(x, FS, (4.0, 8.0))
    assert_allclose(b.rms, 0.5 / math.sqrt(2), rtol=1e-6)
    assert_allclose(b.total_rms, math.sqrt(0.5 + 0.125), rtol=1e-6)
    assert_allclose(b.fraction_of_power, 0.125 / 0.625, rtol=1e-6)
    with pytest.raises(AnalysisInputError):
        band_rms(x, FS, (8.0, 4.0))


def test_transmissibility_recovers_a_known_system():
    rng = np.random.default_rng(9)
    x = rng.normal(size=int(600 * FS))
    b, a = signal.butter(2, 3.0, fs=FS)  # the "suspension": 2nd-order low-pass at 3 Hz
    y = signal.lfilter(b, a, x)
    noisy = y + 0.05 * rng.normal(size=y.size)
    t = transmissibility(x, noisy, FS)
    _, h = signal.freqz(b, a, worN=t.frequency_hz, fs=FS)
    band = (t.frequency_hz > 0.5) & (t.frequency_hz < 5.0)
    assert_allclose(t.magnitude[band], np.abs(h[band]), rtol=0.03)
    assert np.all(t.coherence[band] > 0.95)
    high = t.frequency_hz > 60  # output there is mostly the added noise
    assert np.median(t.coherence[high]) < 0.2
    with pytest.raises(AnalysisInputError):
        transmissibility(x, y[:-1], FS)


def test_bad_input():
    with pytest.raises(AnalysisInputError, match="NaN"):
        welch_psd(np.r_[np.ones(100), np.nan], FS)
    with pytest.raises(AnalysisInputError):
        amplitude_spectrum(np.ones(3), FS)
