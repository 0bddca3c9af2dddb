"""Peaks named by what they are: no peak where the band holds none, the wheel mode only from
the differential.

Reference numbers (seeded signals, 250 Hz, 0.1 Hz bins): a bin-centred 4 Hz sine leaves about
1e-21 (m/s²)²/Hz in 0.5-3 Hz; a resonance at 4.5 Hz puts the 0.5-3 Hz maximum at the 3 Hz
edge with the spectrum still rising; a narrow line at 2.8 Hz (two bins from the edge) falls
by decades beyond the edge and stays a peak.
"""

from __future__ import annotations

import numpy as np
import pytest
from scipy import signal

from analysis.spectra import PowerSpectrum
from analysis.spectral_peaks import (
    find_peak,
    natural_frequency_peaks,
    no_peak_reason,
    peak_name,
    ride_modes,
)

FS = 250.0


def _noise_through(f0: float, q: float, seconds: float, seed: int) -> np.ndarray:
    e = np.random.default_rng(seed).normal(size=int(seconds * FS))
    return signal.lfilter(*signal.iirpeak(f0, q, fs=FS), e)


def test_a_pure_sine_leaves_the_sprung_band_without_a_peak():
    t = np.arange(int(120 * FS)) / FS
    p = natural_frequency_peaks(np.sin(2 * np.pi * 4.0 * t), FS)
    band = (p.spectrum.frequency_hz >= 0.5) & (p.spectrum.frequency_hz <= 3.0)
    assert p.spectrum.psd[band].max() < 1e-15  # rounding only, not power
    assert p.sprung is None
    assert p.sprung_reason.startswith("no peak in band") and "noise floor" in p.sprung_reason
    assert any("0.5-3 Hz band: no peak in band" in w for w in p.warnings)


def test_a_slope_rising_through_the_band_edge_is_no_peak():
    # A broad resonance at 4.5 Hz: 0.5-3 Hz only climbs toward it.
    x = _noise_through(4.5, 1.5, 300.0, seed=3)
    p = natural_frequency_peaks(x, FS)
    f, v = p.spectrum.frequency_hz, p.spectrum.psd
    band = np.flatnonzero((f >= 0.5) & (f <= 3.0))
    top = band[np.argmax(v[band])]
    assert band[-1] - top <= 2 and v[band[-1] + 2] > v[top]  # the scenario: top at the edge
    assert p.sprung is None
    assert "3 Hz band edge" in p.sprung_reason and "rises toward the edge" in p.sprung_reason


def test_a_line_two_bins_inside_the_edge_is_still_a_peak():
    x = _noise_through(2.8, 30.0, 300.0, seed=4) + 0.01 * np.random.default_rng(5).normal(
        size=int(300 * FS))
    p = natural_frequency_peaks(x, FS)
    assert p.sprung is not None and p.sprung_reason == ""
    assert p.sprung.frequency_hz == pytest.approx(2.8, abs=0.05)


def test_a_flat_band_has_no_prominent_peak():
    f = np.arange(0, 30.01, 0.1)
    psd = PowerSpectrum(f, np.where(f == 1.5, 1.05, 1.0), FS, 2500, 30, 0.1)
    pk = find_peak(f, psd.psd, (0.5, 3.0), resolution_hz=0.1)
    reason = no_peak_reason(psd, pk, (0.5, 3.0))
    assert reason.startswith("no peak in band") and "does not stand out" in reason
    bump = PowerSpectrum(f, 1.0 + 9.0 * np.exp(-((f - 1.5) / 0.2) ** 2), FS, 2500, 30, 0.1)
    assert no_peak_reason(bump, find_peak(f, bump.psd, (0.5, 3.0), resolution_hz=0.1),
                          (0.5, 3.0)) == ""


def test_the_wheel_mode_comes_from_the_differential_not_the_seat():
    # The demo's picture: the seat's 5-20 Hz maximum near 6 Hz (cushion and body-mode tail),
    # the wheel hop at 9.4 Hz on the differential.
    seat = (_noise_through(1.1, 3.0, 300.0, seed=1)
            + 0.3 * _noise_through(6.0, 3.0, 300.0, seed=2))
    diff = 3.0 * _noise_through(9.4, 2.0, 300.0, seed=2)
    modes = ride_modes(natural_frequency_peaks(seat, FS), natural_frequency_peaks(diff, FS))
    assert (modes.body.name, modes.body.sensor) == ("body (sprung)", "seat")
    assert modes.body.frequency_hz == pytest.approx(1.1, abs=0.1)
    assert (modes.wheel.name, modes.wheel.sensor) == ("wheel (unsprung)", "diff")
    assert modes.wheel.frequency_hz == pytest.approx(9.4, abs=0.3)
    assert modes.seat_band_max.name == "seat 5-20 Hz maximum"
    assert 5.5 < modes.seat_band_max.frequency_hz < 7.0


def test_a_seat_only_record_has_no_wheel_mode_and_never_says_unsprung():
    seat = _noise_through(1.1, 3.0, 300.0, seed=1) + 0.3 * _noise_through(6.0, 3.0, 300.0, 2)
    modes = ride_modes(natural_frequency_peaks(seat, FS), None)
    assert modes.wheel.peak is None and modes.wheel.sensor is None
    assert modes.wheel.reason == "differential z not recorded"
    assert "unsprung" not in modes.seat_band_max.name
    assert "unsprung" not in " ".join(natural_frequency_peaks(seat, FS).warnings)
    assert peak_name("diff", "sprung", (0.5, 3.0)) == "differential 0.5-3 Hz maximum"
