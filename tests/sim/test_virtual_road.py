"""The virtual tuk-tuk's road: ISO 8608 down to 0.05 m wavelengths, seen through the tyre's
contact patch, so the seat and differential spectra fall off gradually up to 50 Hz."""

from __future__ import annotations

import numpy as np
import pytest
from scipy.signal import coherence, welch

from analysis.road import contact_patch_gain, spatial_psd
from tuktuk_tui.sim.vehicle import ROUTE_DX_M, TYRE_PATCH_M, VirtualTukTuk

FS = 250
LSB_MS2 = 9.80665 / 8192  # ±4 g


def _vertical(tuk: VirtualTukTuk, seconds: float) -> tuple[np.ndarray, np.ndarray]:
    counts, _ = tuk.counts(int(seconds * FS))
    return counts[:, 2] * LSB_MS2, counts[:, 5] * LSB_MS2


def _band(f, psd, lo, hi):
    return float(psd[(f >= lo) & (f < hi)].mean())


def test_the_loop_road_has_the_iso8608_slope_to_10_cycles_per_metre():
    tuk = VirtualTukTuk(20, seed=2026)
    n, g = welch(tuk.road_surface, fs=1 / ROUTE_DX_M, nperseg=2**14)
    band = (n >= 0.05) & (n <= 10)
    slope = np.polyfit(np.log10(n[band]), np.log10(g[band]), 1)[0]
    assert slope == pytest.approx(-2.0, abs=0.05)
    short = (n >= 5) & (n <= 10)
    assert g[short].mean() == pytest.approx(spatial_psd(n[short], "C", n_max=20).mean(), rel=0.2)
    # What the tyre follows is the surface averaged over the patch: sinc² below it.
    _, w = welch(tuk.wheel_input, fs=1 / ROUTE_DX_M, nperseg=2**14)
    mid = (n >= 3) & (n <= 5)
    expected = (g[mid] * contact_patch_gain(n[mid], TYRE_PATCH_M) ** 2).mean() / g[mid].mean()
    assert w[mid].mean() / g[mid].mean() == pytest.approx(expected, rel=0.1)


def test_differential_spectrum_falls_off_gradually_to_50_hz_at_20_kmh():
    # Above the 9.4 Hz wheel hop the wheel is mass-controlled, a_u ≈ (k_t/m_u)·z_road, so its
    # PSD follows the road's Gz(f) ∝ f^-2 (a point contact loses ≈ 1.5 decades from 10 to
    # 50 Hz) times the patch's sinc²(f·L/v), whose first zero is at v/L = 55.6 Hz at 20 km/h.
    # Together: ≈ 0.7 decade at 16-20 Hz, 1.9 at 30-35 Hz, 2.7 at 40-50 Hz below the wheel-hop
    # band. Bounds with half a decade to spare up to 35 Hz; above, where the uniform-pressure
    # average nears its zero, 3.5 decades. A road cut at ISO 8608's 2.83 cycle/m (15.7 Hz here)
    # falls five decades to the sensor noise by 20 Hz.
    seat, diff = _vertical(VirtualTukTuk(20, seed=11), 60)
    f, p = welch(diff, fs=FS, nperseg=500)
    ref = _band(f, p, 9, 11)
    for lo, hi in ((16, 20), (20, 25), (25, 30), (30, 35)):
        assert np.log10(ref / _band(f, p, lo, hi)) < 2.0, (lo, hi)
    for lo, hi in ((35, 40), (40, 45), (45, 50)):
        assert np.log10(ref / _band(f, p, lo, hi)) < 3.5, (lo, hi)
    # The seat sees the same road through the suspension: coherent with the differential
    # where the road still moves it above the sensor noise.
    fc, coh = coherence(seat, diff, fs=FS, nperseg=500)
    assert _band(fc, coh, 16, 30) > 0.8


def test_the_patch_attenuates_the_wheel_as_the_model_says():
    # Same road, same sensor noise; the quarter car is linear, so the ratio of the two wheel
    # spectra is the patch's sinc²(f·L/v) (2 Hz band means, 16-44 Hz at 20 km/h).
    _, point = _vertical(VirtualTukTuk(20, seed=12, patch_length_m=0.0), 60)
    _, patch = _vertical(VirtualTukTuk(20, seed=12), 60)
    f, pp = welch(point, fs=FS, nperseg=500)
    _, pa = welch(patch, fs=FS, nperseg=500)
    v = 20 / 3.6
    for lo in range(16, 44, 2):
        m = (f >= lo) & (f < lo + 2)
        expected = float((contact_patch_gain(f[m] / v, TYRE_PATCH_M) ** 2).mean())
        assert pa[m].mean() / pp[m].mean() == pytest.approx(expected, rel=0.25), lo
