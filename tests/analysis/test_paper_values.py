"""Every corrected value of the paper's sections 1-2, with the paper's printed value beside it.

Each case keeps (correct, printed) as data; the test asserts the correct one to the digits that
the corrected value is known to (tolerance = half a unit of the last digit shown).
"""

from __future__ import annotations

import numpy as np
import pytest
from numpy.testing import assert_allclose

from analysis.bounce_pitch import (amplitude_ratio, characteristic_coefficients, free_response,
                                   modal_analysis, stiffness_matrix)
from analysis.parameters import bounce_pitch_preset, quarter_car_preset, stiffness_for_frequencies
from analysis.quarter_car import modes, undamped_natural_frequencies


def half_ulp(text: str) -> float:
    """Half a unit in the last printed digit of ``text`` ("0.07721" -> 5e-6)."""
    digits = text.split(".")[1] if "." in text else ""
    return 0.5 * 10.0 ** -len(digits)


def check(value: float, correct: str) -> None:
    assert abs(value - float(correct)) <= half_ulp(correct) * (1 + 1e-9), (value, correct)


@pytest.fixture(scope="module")
def bp():
    return modal_analysis(bounce_pitch_preset("table1"))


# (quantity, correct value, value printed in the paper)
BOUNCE_PITCH_CASES = [
    ("a", "49025.55", "49024.5"),
    ("b", "-280462.6", "-280506"),
    ("c", "400698.95", "400830"),
    ("omega1", "1.66385", "1.66394"),
    ("omega2", "1.71824", "1.7184"),
    ("f1", "0.26481", None),
    ("f2", "0.27347", None),
    ("r_high", "2.3060", "2.316"),
    ("r_low", "-1.0836", "-1.078"),
    ("norm_high", "33.089", "33.186"),
    ("norm_low", "22.682", "22.644"),
    ("shape_high_x", "0.030222", None),
    ("shape_high_theta", "0.069692", None),
    ("shape_low_x", "0.044088", None),
    ("shape_low_theta", "-0.047773", None),
    ("q0_high", "2.5547", "2.2091"),
    ("q0_low", "-1.7512", "-1.7447"),
    ("x_cos_high", "0.07721", "0.6657"),
    ("x_cos_low", "-0.07721", "-0.077"),
    ("theta_cos_high", "0.17804", "0.1331"),
    ("theta_cos_low", "0.08366", "0.083"),
    ("K11", "989.52", "989.52"),
    ("K12", "18.9952", "-633.29"),  # eq. 49 prints -(479.92+509.6)(0.64)
    ("K22", "405.3074", "405.44"),
]


def _bp_value(name: str, m) -> float:
    low, high = 0, 1  # ascending order; the paper's "mode 1" is the higher one
    free = free_response(bounce_pitch_preset("table1"), [0.0, 0.2617])
    a, b, c = m.coefficients
    return {
        "a": a, "b": b, "c": c,
        "omega1": m.omega[0], "omega2": m.omega[1],
        "f1": m.frequency_hz[0], "f2": m.frequency_hz[1],
        "r_high": m.ratios[high], "r_low": m.ratios[low],
        "norm_high": m.normalisers[high], "norm_low": m.normalisers[low],
        "shape_high_x": m.modal_matrix[0, high], "shape_high_theta": m.modal_matrix[1, high],
        "shape_low_x": m.modal_matrix[0, low], "shape_low_theta": m.modal_matrix[1, low],
        "q0_high": free.q0[high], "q0_low": free.q0[low],
        "x_cos_high": free.cos_coefficients[0, high], "x_cos_low": free.cos_coefficients[0, low],
        "theta_cos_high": free.cos_coefficients[1, high],
        "theta_cos_low": free.cos_coefficients[1, low],
        "K11": m.K[0, 0], "K12": m.K[0, 1], "K22": m.K[1, 1],
    }[name]


@pytest.mark.parametrize("name,correct,printed", BOUNCE_PITCH_CASES)
def test_bounce_pitch_reproduces_paper_md(bp, name, correct, printed):
    check(_bp_value(name, bp), correct)
    if printed is not None and name not in ("K11",):
        # the printed value really is different at the digits shown (that is why we list it)
        assert abs(float(printed) - float(correct)) > half_ulp(correct)


def test_mass_normalised_and_orthogonal(bp):
    x = bp.modal_matrix
    assert_allclose(x.T @ bp.M @ x, np.eye(2), atol=1e-12)
    assert_allclose(x.T @ bp.K @ x, np.diag(np.square(bp.omega)), rtol=1e-10, atol=1e-9)


def test_both_rows_give_the_same_ratio():
    p = bounce_pitch_preset("table1")
    for w in modal_analysis(p).omega:
        assert_allclose(amplitude_ratio(p, w, 0), amplitude_ratio(p, w, 1), rtol=1e-9)


def test_free_response_meets_initial_conditions_and_eom():
    p = bounce_pitch_preset("table1")
    r = free_response(p, [0.0, 0.2617], [0.01, -0.02])
    assert_allclose(r.evaluate([0.0])[:, 0], [0.0, 0.2617], atol=1e-14)
    # EOM residual M x'' + K x = 0 by finite differences
    m = modal_analysis(p)
    t = np.linspace(0, 20, 20001)
    x = r.evaluate(t)
    dt = t[1] - t[0]
    acc = (x[:, 2:] - 2 * x[:, 1:-1] + x[:, :-2]) / dt**2
    around = r.evaluate([-1e-4, 1e-4])
    assert_allclose((around[:, 1] - around[:, 0]) / 2e-4, [0.01, -0.02], atol=1e-7)
    resid = m.M @ acc + m.K @ x[:, 1:-1]
    assert np.max(np.abs(resid)) < 1e-4 * np.max(np.abs(m.K @ x))


def test_nodes_pitch_centres(bp):
    # The higher mode (r = 2.306) is pitch-dominant: node 0.4337 m toward spring 1, inside.
    assert_allclose(bp.nodes_m, [-1 / -1.0835637, -1 / 2.3059993], rtol=1e-6)
    assert bp.node_inside_wheelbase == (False, True)
    # A point at the node does not move in that mode.
    for i in range(2):
        shape = bp.modal_matrix[:, i]
        assert abs(shape[0] + bp.nodes_m[i] * shape[1]) < 1e-14


def test_stiffness_matrix_sign_of_off_diagonal():
    k = stiffness_matrix(bounce_pitch_preset("table1"))
    assert k[0, 1] > 0 and k[0, 1] == k[1, 0]


# Table II: (preset, xi_s correct, paper, xi_u correct, paper, f1, f2)
TABLE_II = [
    ("soft", "0.6110", "0.61", "0.7874", "0.78", "0.1670", "1.5138"),
    ("normal", "0.6154", "0.62", "0.7925", "0.79", "0.1777", "1.6124"),
    ("hard", "0.6934", "0.69", "0.8939", "0.89", "0.1862", "1.6882"),
    ("modified", "0.3070", "0.3", "0.4544", None, "0.1694", "1.3999"),
]


@pytest.mark.parametrize("name,xs,xs_paper,xu,xu_paper,f1,f2", TABLE_II)
def test_quarter_car_table_ii(name, xs, xs_paper, xu, xu_paper, f1, f2):
    p = quarter_car_preset(name)
    check(p.xi_s, xs)
    check(p.xi_u, xu)
    fb, fw = undamped_natural_frequencies(p)
    check(fb, f1)
    check(fw, f2)
    # The paper's two-digit ξ values are the correct ones rounded, except ξu (paper truncates).
    assert abs(p.xi_s - float(xs_paper)) < 0.011
    m = modes(p)
    assert m.undamped_hz == (fb, fw)
    assert len(m.poles) == 4


def test_undamped_frequencies_equal_eigen_of_k_m():
    from analysis.quarter_car import mass_stiffness

    for name in ("soft", "normal", "hard", "modified", "field"):
        p = quarter_car_preset(name)
        m, k = mass_stiffness(p)
        w2 = np.sort(np.linalg.eigvals(np.linalg.solve(m, k)).real)
        assert_allclose(undamped_natural_frequencies(p), np.sqrt(w2) / (2 * np.pi), rtol=1e-12)


def test_poles_of_undamped_car_are_the_undamped_frequencies():
    p = quarter_car_preset("normal").with_values(C_s=0.0)
    m = modes(p)
    assert_allclose(m.pole_natural_hz, m.undamped_hz, rtol=1e-9)
    assert_allclose(m.pole_damping_ratio, [0, 0], atol=1e-9)


@pytest.mark.parametrize("f_body,f_wheel,ks,kt", [(1.058, 9.428, "18.2", "104.3"),
                                                  (1.181, 10.517, "22.7", "129.8")])
def test_field_consistent_stiffness(f_body, f_wheel, ks, kt):
    k_s, k_t = stiffness_for_frequencies(f_body, f_wheel, 350, 35)
    check(k_s / 1e3, ks)
    check(k_t / 1e3, kt)


@pytest.mark.parametrize("name,fb,fw", [("field-soft", 1.058, 9.428), ("field", 1.12, 9.97),
                                        ("field-hard", 1.181, 10.517)])
def test_field_presets_match_measured_peaks(name, fb, fw):
    assert_allclose(undamped_natural_frequencies(quarter_car_preset(name)), [fb, fw], rtol=1e-9)
