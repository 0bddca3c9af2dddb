"""The quarter car's modes: a pole at the origin gets no damping ratio, and no warning."""

from __future__ import annotations

import math
import warnings

from analysis.quarter_car import QuarterCarParameters, modes


def test_a_pole_at_the_origin_has_no_damping_ratio_and_no_warning():
    # A stiffness that rounds the body pole to exactly 0 (a fit that ran into k_s -> 0).
    p = QuarterCarParameters(m_s=250.0, m_u=40.0, k_s=1e-30, k_t=200_000.0, C_s=1500.0)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        m = modes(p)
    assert min(m.undamped_hz) == 0.0
    upper = [z for z in m.poles if z.imag >= -1e-12]
    at_origin = [r for z, r in zip(upper, m.pole_damping_ratio) if abs(z) == 0]
    assert at_origin and all(math.isnan(r) for r in at_origin)
    # The oscillating wheel mode keeps its ratio.
    assert any(0.0 < r < 1.0 for r in m.pole_damping_ratio)
