"""ISO 2631-1 evaluation: closed-form checks on sines and shocks, comfort/health/exposure rules,
the live evaluator against the offline one, and bad input."""

from __future__ import annotations

import math

import numpy as np
import pytest
from numpy.testing import assert_allclose

from analysis.errors import AnalysisInputError
from analysis.iso2631 import (
    COMFORT_BANDS,
    LiveEvaluator,
    combine_vdv,
    comfort_reaction,
    daily_exposure,
    evaluate_axis,
    evaluate_triaxial,
    health_verdict,
    motion_sickness_dose,
    running_rms,
    vibration_dose_value,
)
from analysis.weighting import analog_magnitude, weight

FS = 250.0


def _sine(f0, amp, seconds, fs=FS):
    t = np.arange(int(seconds * fs)) / fs
    return amp * np.sin(2 * np.pi * f0 * t)


def test_sine_closed_forms():
    amp, seconds = 1.5, 120.0
    # 8 Hz: whole cycles in every 1 s window, so the running r.m.s. does not ripple.
    r = evaluate_axis(_sine(8.0, amp, seconds) + 9.81, FS, axis="z")
    w = float(analog_magnitude("Wk", 8.0))  # 1.036 (Table 3)
    assert r.weighting == "Wk" and r.filter_method == "fft"
    assert_allclose(r.weighted_rms, w * amp / math.sqrt(2), rtol=2e-3)
    # Steady sine: running r.m.s. equals a_w, so MTVV/a_w = 1; CF = √2; VDV = B·(3T/8)^¼.
    # (the abrupt start rings the filter for ~1 s: +0.6 % at t = 1.07 s)
    assert_allclose(r.mtvv, r.weighted_rms, rtol=1e-2)
    assert_allclose(r.crest_factor, math.sqrt(2), rtol=5e-3)
    assert_allclose(r.vdv, w * amp * (3 * seconds / 8) ** 0.25, rtol=3e-3)
    assert_allclose(r.peak, w * amp, rtol=3e-3)
    assert not r.additional_methods_needed and r.reasons == ()
    assert r.warnings == ()  # 250 Hz represents 0.5-80 Hz with the FFT realisation
    rx = evaluate_axis(_sine(1.0, 1.0, 60.0), FS, axis="x")
    assert rx.weighting == "Wd"
    assert_allclose(rx.weighted_rms, 1.011 / math.sqrt(2), rtol=3e-3)


def test_shocks_trigger_additional_methods():
    rng = np.random.default_rng(1)
    x = 0.1 * rng.normal(size=int(300 * FS))
    x[int(100 * FS):int(100 * FS) + 25] += 20 * np.hanning(25)  # one pothole-like jolt
    r = evaluate_axis(x, FS, axis="z")
    assert r.crest_factor > 9 and r.mtvv_ratio > 1.5 and r.vdv_ratio > 1.75
    assert r.additional_methods_needed and len(r.reasons) == 3
    assert abs(r.mtvv_time_s - 100.5) < 1.0
    assert r.mtvv_exponential < r.mtvv_linear * 1.5


def test_iir_realisation_agrees_with_fft_on_broadband_signal():
    rng = np.random.default_rng(2)
    x = 9.81 + rng.normal(size=(int(120 * FS)))
    a = evaluate_axis(x, FS, filter_method="fft")
    b = evaluate_axis(x, FS, filter_method="fitted")
    # The fitted IIR is within 0.003 dB and 1.2° of the analog H over 0.5-80 Hz at 250 Hz.
    assert_allclose(b.weighted_rms, a.weighted_rms, rtol=1e-3)
    assert_allclose(b.vdv, a.vdv, rtol=2e-3)
    assert_allclose(b.peak, a.peak, rtol=2e-2)
    assert b.warnings == ()
    c = evaluate_axis(x, FS, filter_method="bilinear")
    assert c.weighted_rms < 0.98 * a.weighted_rms and c.warnings  # 7.8 dB off at 80 Hz, and says so


def test_running_rms_linear_and_exponential_on_a_step():
    x = np.concatenate([np.zeros(500), np.ones(1000)])
    lin = running_rms(x, FS, method="linear")
    assert_allclose(lin[500 + 249:], 1.0)
    assert_allclose(lin[500 + 124], math.sqrt(125 / 250))
    expo = running_rms(x, FS, method="exponential")
    # P reaches 1 - e^-1 of the step after tau = 1 s.
    assert_allclose(expo[500 + 249] ** 2, 1 - math.exp(-1), rtol=1e-2)


def test_vdv_combination():
    assert_allclose(combine_vdv([2.0, 2.0]), 2.0 * 2 ** 0.25)
    a = _sine(5.0, 1.0, 20.0)
    assert_allclose(combine_vdv([vibration_dose_value(a[:2500], FS),
                                 vibration_dose_value(a[2500:], FS)]),
                    vibration_dose_value(a, FS), rtol=1e-12)


@pytest.mark.parametrize(
    "value, label, bands",
    [
        (0.2, "not uncomfortable", ("not uncomfortable",)),
        (0.537, "a little uncomfortable", ("a little uncomfortable", "fairly uncomfortable")),
        (0.985, "fairly uncomfortable", ("fairly uncomfortable", "uncomfortable")),
        (1.1, "uncomfortable", ("uncomfortable",)),
        (2.2, "very uncomfortable", ("very uncomfortable", "extremely uncomfortable")),
        (3.0, "extremely uncomfortable", ("extremely uncomfortable",)),
        # The exact edges as Annex C writes them: "less than 0.315", "0.315 to 0.63",
        # "0.5 to 1", "0.8 to 1.6", "1.25 to 2.5", "greater than 2".
        (0.0, "not uncomfortable", ("not uncomfortable",)),
        (0.3149, "not uncomfortable", ("not uncomfortable",)),
        (0.315, "a little uncomfortable", ("a little uncomfortable",)),
        (0.5, "a little uncomfortable", ("a little uncomfortable", "fairly uncomfortable")),
        (0.63, "a little uncomfortable", ("a little uncomfortable", "fairly uncomfortable")),
        (1.0, "fairly uncomfortable", ("fairly uncomfortable", "uncomfortable")),
        (1.6, "uncomfortable", ("uncomfortable", "very uncomfortable")),
        (2.0, "very uncomfortable", ("very uncomfortable",)),
        (2.0001, "very uncomfortable", ("very uncomfortable", "extremely uncomfortable")),
        (2.5, "very uncomfortable", ("very uncomfortable", "extremely uncomfortable")),
    ],
)
def test_comfort_reaction_annex_c(value, label, bands):
    c = comfort_reaction(value)
    assert c.label == label and c.bands == bands and "Annex C" in c.clause


def test_daily_exposure_and_driving_time():
    a_w = {"x": 0.3, "y": 0.2, "z": 0.5}
    vdv = {"x": 3.0, "y": 2.0, "z": 5.0}
    e = daily_exposure(a_w, vdv, 3600.0, daily_exposure_h=8.0)
    assert e.dominant_axis == "z" and e.k_aw == 0.5
    assert_allclose(e.a8, 0.5)
    assert_allclose(e.a8_per_hour, 0.5 / math.sqrt(8))
    assert_allclose(e.hours_to_action, 8.0)
    assert_allclose(e.hours_to_limit, 8.0 * (1.15 / 0.5) ** 2)
    assert e.exceeds_action and not e.exceeds_limit
    # VDV: 1.4·3 = 4.2 > 5? no: z dominates with 5.0; T = 1 h·(9.1/5)^4.
    assert e.vdv_dominant_axis == "z"
    assert_allclose(e.hours_to_vdv_action, (9.1 / 5.0) ** 4)
    assert_allclose(e.vdv_daily, 5.0 * 8 ** 0.25)
    # Horizontal dominates once 1.4·a_wx > a_wz (Directive Annex B: highest, not the vector sum).
    e2 = daily_exposure({"x": 0.4, "y": 0.1, "z": 0.5}, vdv, 3600.0)
    assert e2.dominant_axis == "x" and e2.k_aw == pytest.approx(0.56)


def test_health_caution_zone():
    v = health_verdict({"x": 0.1, "y": 0.1, "z": 0.6}, {"x": 1, "y": 1, "z": 6.0}, 3600.0,
                       daily_exposure_h=8.0)
    assert v.rms_zone == "within" and v.rms_8h == pytest.approx(0.6)
    assert v.vdv_zone == "within" and v.vdv_daily == pytest.approx(6.0 * 8 ** 0.25)
    low = health_verdict({"x": 0.1, "y": 0.1, "z": 0.3}, {"x": 1, "y": 1, "z": 2.0}, 3600.0)
    assert low.rms_zone == "below" and low.vdv_zone == "below"
    high = health_verdict({"x": 0.1, "y": 0.1, "z": 1.2}, {"x": 1, "y": 1, "z": 12.0}, 3600.0)
    assert high.rms_zone == "above" and high.vdv_zone == "above"


def test_triaxial_totals_and_traceability():
    n = int(120 * FS)
    rng = np.random.default_rng(3)
    acc = rng.normal(scale=[0.3, 0.2, 0.6], size=(n, 3)) + [0.0, 0.0, 9.81]
    r = evaluate_triaxial(acc, FS)
    ax, ay, az = (r.axis(a).weighted_rms for a in "xyz")
    assert_allclose(r.comfort_total.value, math.sqrt(ax**2 + ay**2 + az**2))
    assert_allclose(r.health_total.value, math.sqrt((1.4 * ax) ** 2 + (1.4 * ay) ** 2 + az**2))
    assert r.comfort.value == r.comfort_total.value
    assert [a.weighting for a in r.axes] == ["Wd", "Wd", "Wk"]
    assert r.settings["k_health"] == {"x": 1.4, "y": 1.4, "z": 1.0}
    single = evaluate_axis(acc[:, 2], FS, axis="z")
    assert_allclose(r.axis("z").weighted_rms, single.weighted_rms, rtol=1e-12)
    assert r.msdv.weighting == "Wf" and r.msdv.msdv > 0


def test_msdv_of_a_slow_sine():
    seconds, amp = 600.0, 0.5
    m = motion_sickness_dose(_sine(0.16, amp, seconds, fs=50.0), 50.0)
    expected = float(analog_magnitude("Wf", 0.16)) * amp / math.sqrt(2) * math.sqrt(seconds)
    assert_allclose(m.msdv, expected, rtol=5e-3)


def test_low_rate_evaluation_warns():
    r = evaluate_axis(_sine(5.0, 1.0, 30.0, fs=60.0), 60.0, axis="z")
    assert r.warnings and "Nyquist (30 Hz)" in r.warnings[0]
    r2 = evaluate_axis(_sine(5.0, 1.0, 30.0, fs=100.0), 100.0, axis="z", filter_method="fitted")
    assert r2.warnings and "100 Hz" in r2.warnings[0]


@pytest.mark.parametrize("chunk", [1, 7, 100, 1000])
def test_live_evaluator_matches_offline_iir(chunk):
    rng = np.random.default_rng(5)
    x = 9.81 + 0.5 * rng.normal(size=3000)
    live = LiveEvaluator(FS)
    states = [live.update(x[i:i + chunk]) for i in range(0, len(x), chunk)]
    aw = weight(x, FS, "Wk", method="fitted")
    run = running_rms(aw, FS)
    last = states[-1]
    assert_allclose(last.running_rms, run[-1], rtol=1e-9)
    assert_allclose(last.weighted_rms, np.sqrt(np.mean(aw**2)), rtol=1e-9)
    assert_allclose(last.mtvv, run[249:].max(), rtol=1e-9)
    assert_allclose(last.peak, np.abs(aw).max(), rtol=1e-12)
    assert last.n_samples == 3000 and last.duration_s == pytest.approx(12.0)
    assert live.warning is None and LiveEvaluator(100.0).warning is not None
    # A lap start: statistics restart, the filter state carries on.
    live.reset()
    s = live.update(x[:500])
    assert s.n_samples == 500
    assert_allclose(s.weighted_rms, math.sqrt(np.mean(
        weight(np.concatenate([x, x[:500]]), FS, "Wk", method="fitted")[3000:] ** 2)), rtol=1e-9)


@pytest.mark.parametrize(
    "signal, fs, message",
    [
        (np.array([]), FS, "empty"),
        (np.ones(100), FS, "at least 1 s"),
        (np.r_[np.ones(500), np.nan], FS, "NaN"),
        (np.ones(500), -1.0, "sample rate"),
    ],
)
def test_bad_input(signal, fs, message):
    with pytest.raises(AnalysisInputError, match=message):
        evaluate_axis(signal, fs)
    with pytest.raises(AnalysisInputError):
        evaluate_triaxial(np.ones((500, 2)), FS)


def test_annex_c_is_one_table_of_contiguous_bands():
    # Each band starts where the one before it starts overlapping, and every value has a band.
    assert [b.label for b in COMFORT_BANDS][0] == "not uncomfortable"
    assert all(a.upper is not None and b.lower is not None and b.lower <= a.upper
               for a, b in zip(COMFORT_BANDS, COMFORT_BANDS[1:]))
    for value in np.linspace(0.0, 4.0, 4001):
        assert comfort_reaction(float(value)).bands
