"""Property tests (hypothesis): inverses and invariants of the models."""

from __future__ import annotations

import math

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

from analysis.bounce_pitch import modal_analysis
from analysis.parameters import (BouncePitchParameters, QuarterCarParameters, field_consistent,
                                 parse_quantity)
from analysis.quarter_car import modes, undamped_natural_frequencies
from analysis.modal import validation_check


@settings(max_examples=60, deadline=None)
@given(st.floats(0.5, 3.0), st.floats(6.5, 12.0), st.floats(0.05, 1.0))
def test_field_consistent_is_the_inverse_of_the_frequencies(f_body, ratio, xi):
    # m_s/m_u = 10 needs f_wheel/f_body >= 6.48 (two springs in series)
    f_wheel = ratio * f_body
    p = field_consistent(f_body, f_wheel, xi_s=xi)
    fb, fw = undamped_natural_frequencies(p)
    assert math.isclose(fb, f_body, rel_tol=1e-9) and math.isclose(fw, f_wheel, rel_tol=1e-9)
    assert math.isclose(p.xi_s, xi, rel_tol=1e-12)


@settings(max_examples=60, deadline=None)
@given(st.floats(100, 1e5), st.floats(1e3, 1e6), st.floats(0.0, 5e3), st.floats(0.1, 100))
def test_uniform_scale_scales_frequencies_by_its_root(k_s, k_t, c_s, alpha):
    p = QuarterCarParameters(m_s=350, m_u=35, k_s=k_s, k_t=k_t, C_s=c_s)
    f = np.array(undamped_natural_frequencies(p))
    g = np.array(undamped_natural_frequencies(p.scaled(k_s=alpha, k_t=alpha)))
    assert np.allclose(g, f * math.sqrt(alpha), rtol=1e-9)
    check = validation_check(p, tuple(f * math.sqrt(alpha)))
    assert math.isclose(check.uniform_scale, alpha, rel_tol=1e-9)


@settings(max_examples=60, deadline=None)
@given(st.floats(100, 1e5), st.floats(1e3, 1e6), st.floats(1.0, 5e3))
def test_damped_poles_are_stable(k_s, k_t, c_s):
    m = modes(QuarterCarParameters(m_s=350, m_u=35, k_s=k_s, k_t=k_t, C_s=c_s))
    assert all(z.real < 0 for z in m.poles)
    assert all(0 < zeta <= 1 + 1e-9 for zeta in m.pole_damping_ratio)


@settings(max_examples=60, deadline=None)
@given(st.floats(50, 2000), st.floats(10, 500), st.floats(100, 1e4), st.floats(100, 1e4),
       st.floats(0.1, 2.0), st.floats(0.1, 2.0))
def test_bounce_pitch_modes_are_mass_orthonormal(m, j0, k1, k2, d1, d2):
    bp = BouncePitchParameters(M=m, J0=j0, k1=k1, k2=k2, d1=d1, d2=d2)
    r = modal_analysis(bp)
    x = r.modal_matrix
    assert np.allclose(x.T @ r.M @ x, np.eye(2), atol=1e-9)
    assert np.allclose(x.T @ r.K @ x, np.diag(np.square(r.omega)), rtol=1e-7,
                       atol=1e-9 * np.max(r.K))


def test_impossible_frequency_pairs_are_refused_with_the_limit():
    import pytest
    from analysis.errors import AnalysisInputError

    with pytest.raises(AnalysisInputError, match="at least 6.48"):
        field_consistent(1.0, 6.0)
    field_consistent(1.0, 6.49)


def test_decoupled_body_has_pure_bounce_and_pitch():
    bp = BouncePitchParameters(M=50, J0=10, k1=100, k2=100, d1=1, d2=1)
    r = modal_analysis(bp)
    assert np.allclose(np.abs(r.modal_matrix), np.diag([1 / math.sqrt(50), 1 / math.sqrt(10)]))
    assert r.ratios[0] == 0.0 and math.isinf(r.ratios[1])
    assert math.isinf(r.nodes_m[0]) and r.nodes_m[1] == 0.0


@given(st.floats(1e-3, 1e6))
def test_units_scale(value):
    assert math.isclose(parse_quantity(f"{value!r} kN/m", "stiffness"), value * 1e3,
                        rel_tol=1e-12)
    assert math.isclose(parse_quantity(f"{value!r} mm", "length"), value * 1e-3, rel_tol=1e-12)
