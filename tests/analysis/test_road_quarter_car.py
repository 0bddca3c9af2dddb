"""ISO 8608 road, quarter-car time response against scipy and against the fast path, files."""

from __future__ import annotations

import json

import numpy as np
import pytest
from numpy.testing import assert_allclose
from scipy import signal

from analysis.errors import AnalysisInputError
from analysis.parameters import (QuarterCarParameters, parse_parameters, parse_quantity,
                                 quarter_car_preset)
from analysis.quarter_car import (frequency_response, printed_g, simulate, simulate_on_wheel,
                                  state_space, transfer_functions)
from analysis.ride_spectrum import spectral_rms, spectral_rms_map
from analysis.road import (ISO8608_GD_N0, bump_profile, iso8608_profile, pothole_profile,
                           temporal_psd)
from analysis.weighting import weight


def test_iso8608_class_values():
    # ISO 8608 Table 1 geometric means, 10^-6 m^3
    assert [ISO8608_GD_N0[c] * 1e6 for c in "ABCDEFGH"] == [16, 64, 256, 1024, 4096, 16384,
                                                            65536, 262144]


def test_road_is_reproducible_and_has_the_class_psd():
    a = iso8608_profile("C", 30, 200, 250, seed=7)
    b = iso8608_profile("c", 30, 200, 250, seed=7)
    c = iso8608_profile("C", 30, 200, 250, seed=8)
    assert np.array_equal(a.z, b.z) and not np.array_equal(a.z, c.z)
    f, pxx = signal.welch(a.z, fs=250, nperseg=4096)
    band = (f > 0.5) & (f < 15)
    ratio = pxx[band] / temporal_psd(f[band], "C", 30)
    assert abs(np.median(ratio) - 1) < 0.1
    # one class up is 4x the PSD: 2x the r.m.s.
    d = iso8608_profile("D", 30, 200, 250, seed=7)
    assert_allclose(np.std(d.z) / np.std(a.z), 2.0, rtol=1e-12)


def test_bump_and_pothole():
    b = bump_profile(0.05, 0.5, 18, 250, 3, t_start=1.0)
    assert_allclose(b.z.max(), 0.05, rtol=1e-2)  # sampled: 25 points over the bump
    v = 18 / 3.6
    inside = np.nonzero(b.z > 0)[0]
    assert_allclose((inside[-1] - inside[0] + 2) / 250, 0.5 / v, atol=2 / 250)
    assert b.z[: int(0.99 * 250)].max() == 0
    p = pothole_profile(0.03, 0.4, 18, 250, 3)
    assert_allclose(p.z.min(), -0.03, rtol=1e-2)
    with pytest.raises(AnalysisInputError):
        bump_profile(-0.05, 0.5, 18, 250, 3)
    with pytest.raises(AnalysisInputError):
        iso8608_profile("Z", 30, 10, 250)
    with pytest.raises(AnalysisInputError):
        iso8608_profile("C", 0, 10, 250)


@pytest.mark.parametrize("name", ["normal", "field", "modified"])
def test_simulate_equals_scipy_lsim(name):
    p = quarter_car_preset(name)
    road = iso8608_profile("D", 30, 20, 250, seed=1)
    a, b, c, d = state_space(p)
    _, y, _ = signal.lsim((a, b, c, d), road.z, road.t, interp=True)
    r = simulate(p, road.z, road.fs)
    for i, key in enumerate(("body_displacement", "wheel_displacement", "body_acceleration",
                             "wheel_acceleration", "suspension_travel", "dynamic_tyre_load")):
        got = getattr(r, key)
        assert np.max(np.abs(got - y[:, i])) <= 1e-9 * np.max(np.abs(y[:, i])) + 1e-15, key


def test_chunked_simulation_is_seamless():
    p = quarter_car_preset("field")
    road = iso8608_profile("C", 40, 30, 250, seed=2)
    whole = simulate(p, road.z, 250)
    first = simulate(p, road.z[:3001], 250)
    second = simulate(p, road.z[3000:], 250, initial_state=first.final_state)
    assert_allclose(second.body_acceleration, whole.body_acceleration[3000:], rtol=0,
                    atol=1e-10 * np.max(np.abs(whole.body_acceleration)))


def test_step_response_settles_to_road():
    p = quarter_car_preset("field")
    z = np.full(5000, 0.01)
    z[0] = 0.0
    r = simulate(p, z, 250)
    assert_allclose(r.body_displacement[-1], 0.01, rtol=1e-3)
    assert_allclose(r.dynamic_tyre_load[-1], 0.0, atol=1e-2)


def test_python_control_transfer_functions_match_closed_form():
    p = quarter_car_preset("field")
    tfs = transfer_functions(p)
    f = np.array([0.3, 1.1, 5.0, 9.9, 30.0])
    for key, tf in tfs.items():
        assert_allclose(tf(2j * np.pi * f), frequency_response(p, f, key), rtol=1e-9)
    # G(s) = X_s/R has unit DC gain; the printed eq. 35 has 1/k_s.
    assert_allclose(tfs["body_displacement"].dcgain(), 1.0)
    assert_allclose(printed_g(p).dcgain(), 1.0 / p.k_s)


@pytest.mark.parametrize("name,road_class,speed", [("field", "C", 30), ("field-soft", "D", 20),
                                                   ("normal", "C", 40)])
def test_fast_path_agrees_with_time_domain_within_2_percent(name, road_class, speed):
    p = quarter_car_preset(name)
    fs = 250.0
    road = iso8608_profile(road_class, speed, 1200, fs, seed=11)
    r = simulate(p, road.z, fs)
    skip = int(20 * fs)  # the start-up transient of a road that starts at rest
    aw = weight(r.body_acceleration, fs, "Wk")
    fast = spectral_rms(p, road_class, speed, fs=fs)
    time_rms = {
        "body_acceleration_weighted": np.sqrt(np.mean(aw[skip:] ** 2)),
        "body_acceleration": np.sqrt(np.mean(r.body_acceleration[skip:] ** 2)),
        "wheel_acceleration": np.sqrt(np.mean(r.wheel_acceleration[skip:] ** 2)),
        "suspension_travel": np.sqrt(np.mean(r.suspension_travel[skip:] ** 2)),
        "dynamic_tyre_load": np.sqrt(np.mean(r.dynamic_tyre_load[skip:] ** 2)),
    }
    for key, value in time_rms.items():
        assert abs(getattr(fast, key) / value - 1) < 0.02, (key, value, getattr(fast, key))


def test_map_matches_single_points():
    p = quarter_car_preset("field")
    ks, cs = np.meshgrid(p.k_s * np.array([0.8, 1.0, 1.2]), p.C_s * np.array([0.5, 1.0]))
    m = spectral_rms_map(p, ks, cs, "C", 30, fs=250, n_freq=4000)
    for i in range(ks.shape[0]):
        for j in range(ks.shape[1]):
            one = spectral_rms(p.with_values(k_s=ks[i, j], C_s=cs[i, j]), "C", 30, fs=250)
            assert_allclose(m["body_acceleration_weighted"][i, j],
                            one.body_acceleration_weighted, rtol=1e-9)
            assert_allclose(m["suspension_travel"][i, j], one.suspension_travel, rtol=1e-9)


def test_on_wheel_reproduces_full_model_body_response():
    # Driving the sprung mass with the full model's own wheel acceleration gives its body
    # acceleration back: the base-excitation form is exact for the sprung half.
    p = quarter_car_preset("field")
    road = iso8608_profile("C", 30, 60, 250, seed=4)
    full = simulate(p, road.z, 250)
    # start from rest: the full model's wheel starts at rest too
    half = simulate_on_wheel(p, full.wheel_acceleration, 250)
    err = half.body_acceleration - full.body_acceleration
    assert np.max(np.abs(err[2500:])) < 1e-2 * np.max(np.abs(full.body_acceleration))
    assert_allclose(half.suspension_travel[2500:], full.suspension_travel[2500:],
                    atol=1e-2 * np.max(np.abs(full.suspension_travel)))


# ----------------------------------------------------------------------------- parameter files
def test_parse_toml_with_units_and_base():
    text = """
    name = "my tuk-tuk"
    base = "normal"
    k_s = "18.2 kN/m"
    C_s = "1.5 kN*s/m"
    m_u = "35000 g"
    """
    q = parse_parameters(text, "toml", "car.toml").quarter_car
    assert (q.k_s, q.C_s, q.m_u, q.m_s, q.k_t, q.name) == (18200.0, 1500.0, 35.0, 350.0,
                                                         3075.0, "my tuk-tuk")


def test_parse_json_both_models():
    data = {"quarter_car": {"m_s": 350, "m_u": 35, "k_s": 20000, "k_t": "116.6 kN/m",
                            "C_s": "1871 N·s/m"},
            "bounce_pitch": {"base": "table1", "d1": "700 mm", "J0": "150 kg*m^2"}}
    s = parse_parameters(json.dumps(data), "json", "car.json")
    assert s.quarter_car.k_t == pytest.approx(116600.0)
    assert s.bounce_pitch.d1 == pytest.approx(0.7) and s.bounce_pitch.J0 == 150.0
    assert s.bounce_pitch.k1 == 479.92


@pytest.mark.parametrize("text,fmt,fragment", [
    ('k_s = "-5 N/m"\nbase = "normal"', "toml", "impossible"),
    ('k_s = "5 kg"\nbase = "normal"', "toml", "not a stiffness unit"),
    ('k_s = 5', "toml", "missing"),
    ('kss = 5\nbase = "normal"', "toml", "unknown key"),
    ('k_s = ', "toml", "not valid TOML"),
    ('{"k_s": 1e999, "base": "normal"}', "json", "not finite"),
    ('[1, 2]', "json", "top level"),
    ('base = "sporty"', "toml", "unknown preset"),
    ('m_s = 0\nbase = "normal"', "toml", "impossible"),
    ('C_s = true\nbase = "normal"', "toml", "not a number"),
    ('[bounce_pitch]\nbase = "table1"\nd1 = "0.6 N/m"', "toml", "not a length unit"),
])
def test_bad_files_are_refused_with_one_clear_line(text, fmt, fragment):
    with pytest.raises(AnalysisInputError) as info:
        parse_parameters(text, fmt, "bad.toml")
    message = str(info.value)
    assert fragment in message and "\n" not in message


def test_parameters_validate_directly():
    with pytest.raises(AnalysisInputError):
        QuarterCarParameters(m_s=350, m_u=35, k_s=float("nan"), k_t=1000, C_s=1)
    assert parse_quantity("0.64", "length") == 0.64
    assert parse_quantity("1.2 t", "mass") == 1200.0
