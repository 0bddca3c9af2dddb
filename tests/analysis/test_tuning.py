"""Tuning: band-stop (eq. 48), the two surface fits (eqs. 38-47), candidates and figures."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest
from numpy.testing import assert_allclose

from analysis.errors import AnalysisInputError
from analysis.parameters import quarter_car_preset
from analysis.quarter_car import simulate
from analysis.road import iso8608_profile
from analysis.tuning import (band_stop, bode_data, fit_full_quadratic, fit_paper_polynomial,
                             tuning_report, zeta_design)
from tuktuk_tui.jsonout import to_jsonable


def test_band_stop_eq_48_numbers():
    h = band_stop(4, 8)
    assert round(h.omega0, 3) == 35.543 and round(h.omega_c, 3) == 25.133
    assert round(h.centre_hz, 3) == 5.657
    assert abs(h.response(np.array([h.centre_hz]))[0]) < 1e-12
    # a second-order notch of bandwidth ωc around the geometric centre is -3 dB at 4 and 8 Hz
    assert_allclose(np.abs(h.response(np.array([4.0, 8.0]))), 1 / math.sqrt(2), rtol=1e-12)
    assert_allclose(np.abs(h.response(np.array([0.01, 500.0]))), 1.0, atol=1e-3)
    with pytest.raises(AnalysisInputError):
        band_stop(8, 4)


def test_bode_of_h_times_g_is_the_sum_in_db():
    p = quarter_car_preset("field")
    b = bode_data(p, band_stop())
    assert_allclose(b.hg_db, b.g_db + b.h_db, atol=1e-9)
    low = bode_data(p, band_stop(), f=np.array([0.001]))
    assert_allclose(low.g_db[0], 0.0, atol=1e-4)  # G = X_s/R -> 1 at low frequency


def test_zeta_design():
    p = quarter_car_preset("normal")
    z = zeta_design(p, 0.3)
    assert_allclose(z.C_s, 2 * 0.3 * math.sqrt(510 * 350))
    assert_allclose(z.xi_s, 0.3)
    assert z.k_s == p.k_s and z.k_t == p.k_t


def _grid(k0=20000.0, c0=1800.0):
    lv = np.array([0.8, 0.9, 1.0, 1.1, 1.2])
    u, v = np.meshgrid(lv, lv, indexing="ij")
    return (u * k0).ravel(), (v * c0).ravel(), k0, c0


def test_paper_polynomial_recovers_its_coefficients_and_critical_point_is_origin():
    k, c, k0, c0 = _grid()
    a1, a2, a3, b = 2e-9, 3e-7, -1e-8, 0.4
    y = a1 * k**2 + a2 * c**2 + a3 * k * c + b
    fit = fit_paper_polynomial(k, c, y, k0, c0)
    assert_allclose(fit.coefficients, [a1, a2, a3, b], rtol=1e-8)
    assert_allclose(fit.r_squared, 1.0)
    # eq. 47 with the explicit inverse gives the same on this well-posed problem
    x = np.column_stack([k**2, c**2, k * c, np.ones_like(k)])
    beta = np.linalg.inv(x.T @ x) @ x.T @ y
    assert_allclose(beta, fit.coefficients, rtol=1e-4)
    assert fit.stationary_point == (0.0, 0.0) and not fit.inside_box
    assert fit.verdict == "minimum"


def test_full_quadratic_finds_an_inside_minimum_and_a_saddle():
    k, c, k0, c0 = _grid()
    u, v = k / k0, c / c0
    bowl = 1.0 + 3 * (u - 0.95) ** 2 + 2 * (v - 1.07) ** 2 + 0.5 * (u - 0.95) * (v - 1.07)
    fit = fit_full_quadratic(k, c, bowl, k0, c0)
    assert fit.verdict == "minimum" and fit.inside_box
    assert_allclose(fit.stationary_point, (0.95 * k0, 1.07 * c0), rtol=1e-9)
    assert_allclose(fit.best_in_box[:2], (0.95 * k0, 1.07 * c0), rtol=3e-3)
    assert not fit.best_on_boundary
    # the paper's polynomial cannot represent that bowl: lower R², critical point at the origin
    paper = fit_paper_polynomial(k, c, bowl, k0, c0)
    assert paper.r_squared < fit.r_squared and not paper.inside_box
    saddle = fit_full_quadratic(k, c, (u - 1) ** 2 - (v - 1) ** 2, k0, c0)
    assert saddle.verdict == "saddle" and saddle.best_on_boundary
    cap = fit_full_quadratic(k, c, -(u - 1) ** 2 - (v - 1) ** 2, k0, c0)
    assert cap.verdict == "maximum"


@pytest.fixture(scope="module")
def field_report():
    road = iso8608_profile("C", 30, 94, 250, seed=1)
    return tuning_report(quarter_car_preset("field"), road=road)


def test_tuning_report_on_a_synthetic_road(field_report):
    rep = field_report
    assert [s.metric for s in rep.surfaces] == ["peak body acceleration",
                                                "Wk-weighted r.m.s. a_w"]
    for s in rep.surfaces:
        assert s.values.size == 25 and not s.paper.inside_box
        assert s.full.r_squared >= s.paper.r_squared
    names = [c.name for c in rep.tables[0].candidates]
    assert names == ["original", "ζ = 0.3", "paper's modification", "best in box",
                     "band-stop H·G"]
    by = {c.name: c for c in rep.tables[0].candidates}
    # the ideal band-stop removes 4-8 Hz energy from the body response
    assert by["band-stop H·G"].band_rms_4_8 < 0.6 * by["original"].band_rms_4_8
    assert by["band-stop H·G"].travel_rms is None
    # softer damping: better comfort, more rattle space (the trade-off the report shows)
    assert by["ζ = 0.3"].weighted_rms < by["original"].weighted_rms
    assert by["ζ = 0.3"].travel_rms > by["original"].travel_rms
    assert by["original"].comfort in by["original"].comfort_bands
    assert {f.name for f in rep.figures} == {"bode", "psd", "surface_peak", "surface_aw"}
    rows = {r.condition: r for r in rep.paper_rows}
    assert rows["normal"].paper_rms == 0.985 and rows["modified"].paper_peak == 0.582
    # Table II on an ISO class C road is ~40x calmer than the paper's figures: the note says
    # how rough the road would have to be
    assert rows["normal"].weighted_rms < 0.1
    assert any("would need Gd(n0)" in n for n in rep.notes)
    json.dumps(to_jsonable(rep), allow_nan=False)


def test_candidate_a_w_agrees_with_fast_path(field_report):
    from analysis.ride_spectrum import spectral_rms

    fast = spectral_rms(quarter_car_preset("field"), "C", 30, fs=250).body_acceleration_weighted
    original = field_report.tables[0].candidates[0].weighted_rms
    assert abs(original / fast - 1) < 0.1  # 84 s of one random road: within sampling scatter


def test_what_if_on_my_road_with_a_recorded_wheel():
    p = quarter_car_preset("field")
    road = iso8608_profile("D", 20, 60, 250, seed=3)
    measured = simulate(p, road.z, 250)
    synthetic = iso8608_profile("C", 20, 60, 250, seed=4)
    rep = tuning_report(p, wheel_acceleration=measured.wheel_acceleration + 9.80665, fs=250,
                        synthetic_road=synthetic)
    assert len(rep.tables) == 2
    original = rep.tables[0].candidates[0]
    # the recorded wheel drives the sprung mass: its comfort equals the full model's
    from analysis.weighting import weight

    aw = weight(measured.body_acceleration, 250, "Wk")[2500:]
    assert_allclose(original.weighted_rms, np.sqrt(np.mean(aw**2)), rtol=0.02)
    assert any("recorded lap" in n for n in rep.notes)


def test_tuning_refuses_bad_inputs():
    p = quarter_car_preset("field")
    with pytest.raises(AnalysisInputError):
        tuning_report(p)
    with pytest.raises(AnalysisInputError):
        tuning_report(p, road=iso8608_profile("C", 30, 12, 250))
    with pytest.raises(AnalysisInputError):
        zeta_design(p, -1)
