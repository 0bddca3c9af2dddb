"""The identification's stated uncertainty covers a gain mismatch between the two sensors.

The transmissibility is seat over differential, so a seat sensor 0.5 % more sensitive scales it
by 1.005 and moves C_s by several times its statistical error. Reference figures on the
``field`` quarter car, ISO 8608 class C at 30 km/h, 300 s at 250 Hz, seeds 0-19: without a gain
term the truth lay outside the 2σ interval of C_s on 20 of 20 seeds (median error 7σ); with a
0.5 % gain-ratio uncertainty it lay inside on 20 of 20 (median 1.1σ).
"""

from __future__ import annotations

import numpy as np
import pytest

from analysis.errors import AnalysisInputError
from analysis.identification import MPU6050_GAIN_RATIO_STD, identify
from analysis.parameters import quarter_car_preset
from analysis.quarter_car import G0, simulate
from analysis.road import iso8608_profile

FS = 250
SEEDS = range(20)


def _drive(seed: int, gain: float):
    p = quarter_car_preset("field")
    r = simulate(p, iso8608_profile("C", 30, 300, FS, seed=seed).z, FS)
    rng = np.random.default_rng(100 + seed)
    seat = gain * (r.body_acceleration + G0) + rng.normal(0, 0.02, r.t.size)
    diff = r.wheel_acceleration + G0 + rng.normal(0, 0.02, r.t.size)
    return p, seat, diff


def _inside_2_sigma(p, fit) -> bool:
    return abs(fit.k_s - p.k_s) <= 2 * fit.k_s_std and abs(fit.C_s - p.C_s) <= 2 * fit.C_s_std


@pytest.mark.slow
def test_truth_inside_2_sigma_with_a_half_percent_gain_mismatch():
    with_gain = without_gain = 0
    for seed in SEEDS:
        p, seat, diff = _drive(seed, 1.005)
        kw = dict(m_s=p.m_s, m_u=p.m_u, speed_kmh=30)
        with_gain += _inside_2_sigma(p, identify(seat, diff, FS, gain_ratio_std=0.005, **kw))
        without_gain += _inside_2_sigma(p, identify(seat, diff, FS, gain_ratio_std=0.0, **kw))
    assert with_gain >= 18, f"truth inside 2σ for {with_gain} of 20 seeds"
    # The gain term is what covers it: the statistical error alone is far too small.
    assert without_gain <= 5, f"without the gain term still inside for {without_gain} of 20"


def test_the_default_gain_uncertainty_is_the_mpu6050_tolerance_and_is_stated():
    # ±3 % per sensor, uniform, two independent sensors: √2 · 3 % / √3.
    assert MPU6050_GAIN_RATIO_STD == pytest.approx(0.0245, abs=5e-5)
    p, seat, diff = _drive(0, 1.0)
    fit = identify(seat, diff, FS, m_s=p.m_s, m_u=p.m_u, speed_kmh=30)
    calibrated = identify(seat, diff, FS, m_s=p.m_s, m_u=p.m_u, speed_kmh=30,
                          gain_ratio_std=0.002)
    assert fit.gain_ratio_std == MPU6050_GAIN_RATIO_STD
    assert fit.C_s_std > calibrated.C_s_std  # a calibration narrows the interval
    assert any("gain-ratio uncertainty of 2.4 %" in n for n in fit.notes), fit.notes
    with pytest.raises(AnalysisInputError, match="gain ratio uncertainty"):
        identify(seat, diff, FS, gain_ratio_std=-0.1)
