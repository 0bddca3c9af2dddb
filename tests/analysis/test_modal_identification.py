"""Modal report (paper comparisons, the 10 % rule) and identification from two-sensor data."""

from __future__ import annotations

import json

import numpy as np
import pytest
from numpy.testing import assert_allclose

from analysis.errors import AnalysisInputError
from analysis.identification import identify, transmissibility_model
from analysis.modal import PAPER_PRINTED, modal_report, paper_comparisons, validation_check
from analysis.parameters import bounce_pitch_preset, quarter_car_preset
from analysis.quarter_car import G0, simulate
from analysis.road import iso8608_profile
from tuktuk_tui.jsonout import to_jsonable


def test_every_printed_value_has_a_row_and_a_reason():
    rows = paper_comparisons(quarter_car_preset("normal"), bounce_pitch_preset())
    quantities = {r.quantity for r in rows}
    for _eq, quantity, _printed, _unit, reason in PAPER_PRINTED.values():
        assert quantity in quantities and reason
    for r in rows:
        assert r.reason and "\n" not in r.reason
    by_q = {r.quantity: r for r in rows}
    assert_allclose(by_q["K off-diagonal −k1d1 + k2d2"].correct, 18.9952, rtol=1e-12)
    assert by_q["ξs (normal)"].matches and by_q["ξs (normal)"].printed == 0.62


def test_soft_xi_u_is_truncated_in_the_paper():
    rows = {r.quantity: r for r in paper_comparisons(quarter_car_preset("soft"), None)}
    assert not rows["ξu (soft)"].matches and "truncated" in rows["ξu (soft)"].reason
    assert rows["ξs (soft)"].matches


def test_no_printed_rows_for_other_parameters():
    rows = paper_comparisons(quarter_car_preset("field"), None)
    assert [r.section for r in rows] == ["eq. 35"]


@pytest.mark.parametrize("name", ["soft", "normal", "hard", "modified"])
def test_table_ii_fails_the_papers_own_rule(name):
    check = validation_check(quarter_car_preset(name))
    assert not check.passed and check.verdict.startswith("FAIL")
    assert all(d < -0.8 for d in check.deviation)
    # a uniform stiffness scale near 40x reconciles both modes at once
    assert 30 < check.uniform_scale < 50 and check.scaled_passed


def test_uniform_scale_is_exact_for_uniform_error():
    # A car whose k_s and k_t are both 1/40 of the field car's: the scale is 40 exactly.
    field = quarter_car_preset("field")
    wrong = field.scaled(k_s=1 / 40, k_t=1 / 40)
    check = validation_check(wrong, ((1.12, 1.12), (9.97, 9.97)))
    assert_allclose(check.uniform_scale, 40.0, rtol=1e-9)
    assert_allclose(check.scaled_hz, (1.12, 9.97), rtol=1e-9)
    assert_allclose((check.exact_k_s, check.exact_k_t), (field.k_s, field.k_t), rtol=1e-9)


def test_field_presets_pass_and_range_edges():
    assert validation_check(quarter_car_preset("field")).passed
    # 9 % off passes, 11 % off fails
    p = quarter_car_preset("field")
    assert validation_check(p, (1.12 * 1.09, 9.97 * 0.91)).passed
    assert not validation_check(p, (1.12 * 1.12, 9.97)).passed
    with pytest.raises(AnalysisInputError):
        validation_check(p, (10.0, 1.0))


def test_like_for_like_predicted_peaks_match_a_simulated_spectrum():
    from analysis import spectral_peaks
    from analysis.modal import predicted_spectrum_peaks

    p = quarter_car_preset("field")
    (body, wheel), edges = predicted_spectrum_peaks(p)
    assert edges == (False, False)
    r = simulate(p, iso8608_profile("C", 30, 600, 250, seed=2).z, 250)
    peaks = spectral_peaks.natural_frequency_peaks
    measured_body = peaks(r.body_acceleration, 250).sprung.frequency_hz
    measured_wheel = peaks(r.wheel_acceleration, 250).unsprung.frequency_hz
    # both resonances are broad (ξ 0.35 / 0.45): a spectrum's peak scatters by several %
    assert abs(measured_body / body - 1) < 0.1
    assert abs(measured_wheel / wheel - 1) < 0.1
    check = validation_check(p, (measured_body, measured_wheel))
    assert check.predicted_passed
    # Table II has no resonance in the searched bands at all
    table = validation_check(quarter_car_preset("normal"))
    assert table.predicted_at_band_edge == (True, True) and not table.predicted_passed


def test_report_json_round_trips():
    r = modal_report(quarter_car_preset("normal"))
    text = json.dumps(to_jsonable(r), allow_nan=False)
    data = json.loads(text)
    assert data["validation"]["passed"] is False
    assert_allclose(data["bounce_pitch_modes"]["omega"], [1.66385, 1.71824], atol=5e-6)
    # G(s) has unit DC gain: num[-1]/den[-1] == 1; printed eq. 35 has 1/k_s
    assert_allclose(r.g_numerator[-1] / r.g_denominator[-1], 1.0)
    assert_allclose(r.g_printed_numerator[-1] / r.g_denominator[-1], 1 / 510)


def test_modal_figures_data():
    from analysis.modal import modal_figures

    figs = modal_figures(modal_report(quarter_car_preset("normal")))
    assert [f.name for f in figs] == ["free_response"]
    assert_allclose(figs[0].series["θ (mrad)"][0], 261.7)
    assert abs(figs[0].series["x (mm)"][0]) < 1e-9


# ----------------------------------------------------------------------------- identification
def _drive(name: str, road_class: str, speed: float, seconds: float, seed: int):
    p = quarter_car_preset(name)
    road = iso8608_profile(road_class, speed, seconds, 250, seed=seed)
    r = simulate(p, road.z, 250)
    rng = np.random.default_rng(seed)
    # MPU-6050-like: gravity on z, white noise and 16384 LSB/g quantisation
    lsb = G0 / 16384
    seat = np.round((r.body_acceleration + G0 + rng.normal(0, 0.02, r.t.size)) / lsb) * lsb
    diff = np.round((r.wheel_acceleration + G0 + rng.normal(0, 0.02, r.t.size)) / lsb) * lsb
    return p, seat, diff


@pytest.mark.parametrize("name,road_class,speed,seed", [
    ("field", "C", 40, 1), ("field-soft", "C", 20, 2), ("field-hard", "D", 30, 3),
])
def test_identification_recovers_known_parameters_within_5_percent(name, road_class, speed,
                                                                    seed):
    p, seat, diff = _drive(name, road_class, speed, 1200, seed)
    fit = identify(seat, diff, 250, m_s=p.m_s, m_u=p.m_u, speed_kmh=speed)
    assert abs(fit.k_s / p.k_s - 1) < 0.05
    assert abs(fit.C_s / p.C_s - 1) < 0.05
    assert fit.k_t is not None and abs(fit.k_t / p.k_t - 1) < 0.05
    assert 0 < fit.k_s_std < 0.05 * fit.k_s and 0 < fit.C_s_std < 0.05 * fit.C_s
    assert fit.mean_coherence > 0.9
    assert_allclose(fit.xi_s, 0.35, rtol=0.05)


def test_identification_sees_a_different_damper():
    p = quarter_car_preset("field").with_values(C_s=800.0)
    road = iso8608_profile("C", 30, 600, 250, seed=9)
    r = simulate(p, road.z, 250)
    fit = identify(r.body_acceleration, r.wheel_acceleration, 250, speed_kmh=30)
    assert abs(fit.C_s / 800.0 - 1) < 0.05
    true = transmissibility_model(fit.f, 350, p.k_s, 800.0)
    assert np.max(np.abs(fit.t_fitted - true)) < 0.05 * np.max(np.abs(true))


def test_identification_refuses_short_or_dead_data():
    with pytest.raises(AnalysisInputError):
        identify(np.zeros(1000), np.zeros(1000), 250)
    rng = np.random.default_rng(0)
    a, b = rng.normal(size=(2, 250 * 120))
    with pytest.raises(AnalysisInputError, match="coherence"):
        identify(a, b, 250)
