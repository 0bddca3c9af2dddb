"""ISO 2631-1 weightings: analog against ISO 8041-1 Annex B and ISO 2631-1 Tables 3/4; digital
error per sample rate; streaming state (chunked output == one-shot)."""

from __future__ import annotations

import numpy as np
import pytest
from numpy.testing import assert_allclose

from analysis.errors import AnalysisInputError
from analysis.weighting import (
    PHASE_TOLERANCE_DEG,
    WEIGHTINGS,
    WeightingFilter,
    analog_magnitude,
    analog_response,
    band_coverage,
    design_digital,
    weight,
)

# ISO 8041-1:2017 Annex B design-goal factors at exact band centres 10^(n/10) Hz, 4 s.f.,
# from n = -10 upwards.
ANNEX_B = {
    'Wk': (-10, [0.03121, 0.04931, 0.07756, 0.1207, 0.1832, 0.2644, 0.3504, 0.4188, 0.4588, 0.4767, 0.4825, 0.4846, 0.4935, 0.5308, 0.6335, 0.8071, 0.9648, 1.039, 1.054, 1.037, 0.9884, 0.8989, 0.7743, 0.6373, 0.5103, 0.4031, 0.316, 0.2451, 0.1857, 0.1339, 0.08873, 0.05311, 0.02922, 0.01528, 0.007795, 0.003935, 0.001978]),
    'Wd': (-10, [0.06242, 0.09867, 0.1553, 0.242, 0.3682, 0.533, 0.7097, 0.854, 0.9443, 0.9914, 1.011, 1.007, 0.9707, 0.8913, 0.7733, 0.6398, 0.5143, 0.4081, 0.3226, 0.255, 0.2017, 0.1597, 0.1266, 0.1004, 0.07958, 0.06299, 0.04965, 0.03872, 0.02946, 0.0213, 0.01414, 0.008478, 0.004668, 0.002442, 0.001246, 0.0006293, 0.0003164]),
    'Wf': (-17, [0.02407, 0.03803, 0.06021, 0.09619, 0.1575, 0.2675, 0.4537, 0.6951, 0.9, 1.004, 0.9928, 0.8501, 0.6149, 0.3884, 0.2225, 0.1157, 0.05434, 0.02352, 0.009705, 0.003916, 0.001566]),
    'Wc': (-10, [0.06238, 0.09858, 0.1551, 0.2415, 0.3669, 0.5302, 0.7042, 0.8442, 0.9292, 0.9716, 0.991, 1.0, 1.006, 1.012, 1.017, 1.023, 1.024, 1.013, 0.9739, 0.8941, 0.7762, 0.6425, 0.5166, 0.4098, 0.3236, 0.2549, 0.2002, 0.1557, 0.1182, 0.08538, 0.05665, 0.03394, 0.01868, 0.009772, 0.004987, 0.002518, 0.001266]),
    'We': (-10, [0.06252, 0.09893, 0.156, 0.2435, 0.3715, 0.5394, 0.7198, 0.8635, 0.9389, 0.9423, 0.8798, 0.7683, 0.6372, 0.5127, 0.407, 0.3218, 0.2543, 0.2012, 0.1594, 0.1263, 0.1002, 0.07954, 0.06314, 0.05011, 0.03975, 0.03147, 0.02481, 0.01935, 0.01473, 0.01065, 0.007071, 0.004239, 0.002334, 0.001221, 0.0006232, 0.0003147, 0.0001582]),
    'Wj': (-10, [0.03099, 0.04897, 0.07703, 0.1199, 0.1821, 0.263, 0.3489, 0.4176, 0.4585, 0.4776, 0.4844, 0.4851, 0.4832, 0.4819, 0.4889, 0.5246, 0.6251, 0.7948, 0.947, 1.016, 1.03, 1.026, 1.019, 1.012, 1.006, 1.0, 0.9911, 0.972, 0.9304, 0.8465, 0.7075, 0.5338, 0.37, 0.2437, 0.1565, 0.09951, 0.06297]),
    'Wb': (-10, [0.02494, 0.03941, 0.06198, 0.09645, 0.1464, 0.2113, 0.28, 0.3347, 0.3666, 0.3808, 0.3853, 0.3864, 0.3916, 0.4168, 0.496, 0.6653, 0.885, 1.026, 1.054, 1.026, 0.9745, 0.9042, 0.8144, 0.7088, 0.5973, 0.4906, 0.395, 0.3118, 0.2389, 0.1734, 0.1154, 0.06929, 0.03818, 0.01999, 0.0102, 0.005154, 0.002591]),
}
# ISO 2631-1:1997 Tables 3 (Wk, Wd, Wf) and 4 (Wc, We, Wj) at NOMINAL frequencies, factor.
TABLE_3_4 = {
    'Wk': ([0.1, 0.125, 0.16, 0.2, 0.25, 0.315, 0.4, 0.5, 0.63, 0.8, 1.0, 1.25, 1.6, 2.0, 2.5, 3.15, 4.0, 5.0, 6.3, 8.0, 10.0, 12.5, 16.0, 20.0, 25.0, 31.5, 40.0, 50.0, 63.0, 80.0, 100.0, 125.0, 160.0, 200.0, 250.0, 315.0, 400.0],
           [0.0312, 0.0486, 0.079, 0.121, 0.182, 0.263, 0.352, 0.418, 0.459, 0.477, 0.482, 0.484, 0.494, 0.531, 0.631, 0.804, 0.967, 1.039, 1.054, 1.036, 0.988, 0.902, 0.768, 0.636, 0.513, 0.405, 0.314, 0.246, 0.186, 0.132, 0.0887, 0.054, 0.0285, 0.0152, 0.0079, 0.00398, 0.00195]),
    'Wd': ([0.1, 0.125, 0.16, 0.2, 0.25, 0.315, 0.4, 0.5, 0.63, 0.8, 1.0, 1.25, 1.6, 2.0, 2.5, 3.15, 4.0, 5.0, 6.3, 8.0, 10.0, 12.5, 16.0, 20.0, 25.0, 31.5, 40.0, 50.0, 63.0, 80.0, 100.0, 125.0, 160.0, 200.0, 250.0, 315.0, 400.0],
           [0.0624, 0.0973, 0.158, 0.243, 0.365, 0.53, 0.713, 0.853, 0.944, 0.992, 1.011, 1.008, 0.968, 0.89, 0.776, 0.642, 0.512, 0.409, 0.323, 0.253, 0.212, 0.161, 0.125, 0.1, 0.08, 0.0632, 0.0494, 0.0388, 0.0295, 0.0211, 0.0141, 0.00863, 0.00455, 0.00243, 0.00126, 0.00064, 0.00031]),
    'Wf': ([0.02, 0.025, 0.0315, 0.04, 0.05, 0.063, 0.08, 0.1, 0.125, 0.16, 0.2, 0.25, 0.315, 0.4, 0.5, 0.63, 0.8, 1.0, 1.25, 1.6, 2.0, 2.5, 3.15, 4.0],
           [0.0242, 0.0377, 0.0597, 0.0971, 0.157, 0.267, 0.461, 0.695, 0.895, 1.006, 0.992, 0.854, 0.619, 0.384, 0.224, 0.116, 0.053, 0.0235, 0.00998, 0.00377, 0.00155, 0.00064, 0.00025, 9.7e-05]),
    'Wc': ([0.1, 0.125, 0.16, 0.2, 0.25, 0.315, 0.4, 0.5, 0.63, 0.8, 1.0, 1.25, 1.6, 2.0, 2.5, 3.15, 4.0, 5.0, 6.3, 8.0, 10.0, 12.5, 16.0, 20.0, 25.0, 31.5, 40.0, 50.0, 63.0, 80.0],
           [0.0624, 0.0972, 0.158, 0.243, 0.364, 0.527, 0.708, 0.843, 0.929, 0.972, 0.991, 1.0, 1.007, 1.012, 1.017, 1.022, 1.024, 1.013, 0.974, 0.891, 0.776, 0.647, 0.512, 0.409, 0.325, 0.256, 0.199, 0.156, 0.118, 0.0844]),
    'We': ([0.1, 0.125, 0.16, 0.2, 0.25, 0.315, 0.4, 0.5, 0.63, 0.8, 1.0, 1.25, 1.6, 2.0, 2.5, 3.15, 4.0, 5.0, 6.3, 8.0, 10.0, 12.5, 16.0, 20.0, 25.0, 31.5, 40.0, 50.0, 63.0, 80.0],
           [0.0625, 0.0975, 0.159, 0.245, 0.368, 0.536, 0.723, 0.862, 0.939, 0.941, 0.88, 0.772, 0.632, 0.512, 0.409, 0.323, 0.253, 0.202, 0.16, 0.125, 0.1, 0.0801, 0.0625, 0.05, 0.0399, 0.0316, 0.0247, 0.0194, 0.0148, 0.0105]),
    'Wj': ([0.1, 0.125, 0.16, 0.2, 0.25, 0.315, 0.4, 0.5, 0.63, 0.8, 1.0, 1.25, 1.6, 2.0, 2.5, 3.15, 4.0, 5.0, 6.3, 8.0, 10.0, 12.5, 16.0, 20.0, 25.0, 31.5, 40.0, 50.0, 63.0, 80.0],
           [0.031, 0.0483, 0.0785, 0.12, 0.181, 0.262, 0.351, 0.417, 0.458, 0.478, 0.484, 0.485, 0.483, 0.482, 0.489, 0.524, 0.528, 0.793, 0.946, 1.017, 1.03, 1.026, 1.018, 1.012, 1.007, 1.001, 0.991, 0.972, 0.931, 0.843]),
}

# Points skipped on purpose (iso2631_reference.json "discrepancies"): Table 3 prints Wd(10 Hz) = 212
# where the formula and ISO 8041-1 give 201.7 (misprint); one transcription of Table 4 prints
# Wj(4 Hz) = 528 where the formula gives 628 (typo).
SKIP_TABLE = {("Wd", 10.0), ("Wj", 4.0)}


@pytest.mark.parametrize("name", sorted(ANNEX_B))
def test_analog_within_001_db_of_iso_8041_annex_b(name):
    first, factors = ANNEX_B[name]
    f = 10.0 ** (np.arange(first, first + len(factors)) / 10.0)
    err_db = 20 * np.log10(analog_magnitude(name, f) / np.array(factors))
    # Annex B is rounded to 4 s.f. (<= 0.0043 dB); the formula itself is exact.
    assert np.max(np.abs(err_db)) < 0.01


@pytest.mark.parametrize("name", sorted(TABLE_3_4))
def test_analog_within_01_db_of_iso_2631_table_at_nominal_frequencies(name):
    freqs, factors = TABLE_3_4[name]
    checked = 0
    for f, v in zip(freqs, factors):
        if (name, f) in SKIP_TABLE:
            continue
        err = 20 * np.log10(float(analog_magnitude(name, f)) / v)
        assert abs(err) < 0.1, (name, f, err)
        checked += 1
    assert checked >= len(freqs) - 1


def test_the_known_misprints_really_are_off():
    # If these ever agree, the skip list above is hiding nothing and should be revisited.
    assert abs(20 * np.log10(float(analog_magnitude("Wd", 10.0)) / 0.212)) > 0.4
    assert abs(20 * np.log10(float(analog_magnitude("Wj", 4.0)) / 0.528)) > 1.0


# Measured error of the default ("fitted") IIR against the analog H over the nominal band below
# Nyquist: magnitude (dB), phase (degrees, up to 0.45 fs), and the upper edge of its 0.1 dB valid
# band (numbers from digital_error_table, stated in the report; a little margin above them).
@pytest.mark.parametrize(
    "fs, max_err_db, max_phase_deg, valid_hi_min, covers",
    [(100.0, 0.13, 115.0, 49.0, False), (250.0, 0.005, 1.5, 100.0, True),
     (500.0, 0.001, 0.05, 130.0, True), (1000.0, 0.0005, 0.05, 210.0, True)],
)
@pytest.mark.parametrize("name", ["Wk", "Wd", "Wc", "We", "Wb"])
def test_digital_error_per_rate(name, fs, max_err_db, max_phase_deg, valid_hi_min, covers):
    d = design_digital(name, fs)
    assert d.method == "fitted"
    assert d.max_error_db <= max_err_db
    assert d.max_phase_error_deg <= max_phase_deg
    assert d.valid_band_hz[0] <= 0.5 and d.valid_band_hz[1] >= valid_hi_min
    assert d.covers_nominal_band is covers
    assert (d.warning is None) is covers
    # The stated valid band is honest: check the error independently on a fine grid inside it.
    f = np.geomspace(0.5, min(d.valid_band_hz[1], 80.0), 500)
    assert np.max(np.abs(d.error_db(f))) <= d.tolerance_db + 1e-9
    # Stable: every pole inside the unit circle.
    for row in d.sos:
        assert np.max(np.abs(np.roots(row[3:]))) < 1.0


# The stage-by-stage realisations, for comparison (matched: exact poles, fitted numerators).
@pytest.mark.parametrize(
    "fs, matched_db, bilinear_db",
    [(100.0, 1.2, 140.0), (250.0, 0.13, 7.7), (500.0, 0.006, 1.2), (1000.0, 0.001, 0.29)],
)
def test_matched_and_bilinear_errors(fs, matched_db, bilinear_db):
    m = design_digital("Wk", fs, method="matched")
    b = design_digital("Wk", fs, method="bilinear")
    assert m.max_error_db <= matched_db
    assert b.max_error_db >= bilinear_db  # the bilinear transform really is this far off
    assert b.warning is not None  # never silently within tolerance where it is not


@pytest.mark.parametrize("fs", [100.0, 250.0, 500.0, 1000.0])
def test_wf_and_wj_digital(fs):
    wf = design_digital("Wf", fs)
    assert wf.covers_nominal_band and wf.max_error_db < 0.01
    wj = design_digital("Wj", fs)
    assert wj.max_error_db < 0.05


def test_fitted_beats_matched_beats_bilinear_at_250_hz():
    f = design_digital("Wk", 250.0)
    m = design_digital("Wk", 250.0, method="matched")
    b = design_digital("Wk", 250.0, method="bilinear")
    assert b.max_error_db > 50 * m.max_error_db and m.max_error_db > 20 * f.max_error_db
    assert f.valid_band_hz[1] > m.valid_band_hz[1] > 3 * b.valid_band_hz[1]
    assert f.covers_nominal_band and not m.covers_nominal_band
    with pytest.raises(ValueError):
        f.sos[0, 0] = 1.0  # memoised designs are read-only


def test_low_rate_warns_instead_of_silently_passing():
    d = design_digital("Wk", 100.0)
    assert d.warning is not None and "100 Hz" in d.warning and "Nyquist" in d.warning
    assert "0.5-80 Hz" in d.warning
    band, warning = band_coverage("Wk", 100.0, "fft")
    assert band == (0.0, 50.0) and "missing" in warning
    assert band_coverage("Wk", 250.0, "fft")[1] is None
    with pytest.raises(AnalysisInputError):
        design_digital("Wk", 40.0)
    with pytest.raises(AnalysisInputError):
        analog_magnitude("Wz", 1.0)


@pytest.mark.parametrize("name", sorted(WEIGHTINGS))
def test_streaming_chunks_equal_one_shot(name):
    rng = np.random.default_rng(7)
    x = rng.normal(size=(3000, 3)) + np.array([0.0, 0.0, 9.81])
    one = weight(x, 250.0, name, method="fitted")
    filt = WeightingFilter(name, 250.0, channels=3)
    cuts = np.sort(rng.choice(np.arange(1, 3000), size=40, replace=False))
    parts = [filt.process(c) for c in np.split(x, cuts)]
    parts.append(filt.process(np.empty((0, 3))))
    assert_allclose(np.concatenate(parts), one, rtol=0, atol=1e-12)
    filt.reset()
    assert_allclose(filt.process(x[:500]), one[:500], rtol=0, atol=1e-12)


def test_sine_gain_matches_analog_for_fft_and_iir():
    fs = 500.0
    t = np.arange(int(60 * fs)) / fs
    for f0 in (1.0, 6.3, 16.0, 40.0):
        x = np.sin(2 * np.pi * f0 * t)
        expected = float(analog_magnitude("Wk", f0)) / np.sqrt(2)
        steady = slice(int(10 * fs), None)  # after the 0.4 Hz high-pass has settled
        for method in ("fft", "fitted"):
            y = weight(x, fs, "Wk", method=method)
            assert_allclose(np.sqrt(np.mean(y[steady] ** 2)), expected, rtol=2e-3)


def test_fft_weighting_has_no_gravity_transient():
    fs = 250.0
    x = np.full(int(30 * fs), 9.81)
    assert np.max(np.abs(weight(x, fs, "Wk"))) < 1e-9
    assert np.max(np.abs(weight(x, fs, "Wk", method="fitted"))) < 1e-9


from hypothesis import given, settings, strategies as st  # noqa: E402


@settings(max_examples=25, deadline=None)
@given(cuts=st.lists(st.integers(min_value=0, max_value=1200), max_size=12),
       name=st.sampled_from(["Wk", "Wd", "Wf"]), fs=st.sampled_from([100.0, 250.0, 1000.0]))
def test_any_chunking_equals_one_shot(cuts, name, fs):
    x = 9.81 + np.sin(np.arange(1200) * 0.37) + 0.1 * np.cos(np.arange(1200) * 2.1)
    filt = WeightingFilter(name, fs)
    parts = [filt.process(c) for c in np.split(x, sorted(cuts))]
    assert_allclose(np.concatenate(parts), weight(x, fs, name, method="fitted"), rtol=0, atol=1e-12)


def test_the_validity_statement_covers_phase_as_well_as_magnitude():
    # At 200 Hz the fitted Wk is within 0.1 dB over the whole 0.5-80 Hz band, but its phase is
    # 7.7° off: not within tolerance, and the warning says why it matters.
    d = design_digital("Wk", 200.0)
    assert d.valid_band_hz[0] <= 0.5 and d.valid_band_hz[1] >= 80.0
    assert d.max_phase_error_deg > PHASE_TOLERANCE_DEG
    assert not d.covers_nominal_band
    assert "phase" in d.warning and "crest factor" in d.warning
    low = design_digital("Wk", 100.0)
    assert "phase" in low.warning and "Nyquist" in low.warning
    ok = design_digital("Wk", 250.0)
    assert ok.max_phase_error_deg <= PHASE_TOLERANCE_DEG and ok.warning is None


@pytest.mark.parametrize("fs", [100.0, 200.0, 250.0])
def test_the_offline_default_is_exact_in_phase_at_the_record_rate(fs):
    # Two tones whose peak depends on their relative phase: the default weighting (FFT, the
    # analog H at every bin) gives the analog peak; the causal IIR at a rate where it is out of
    # tolerance would not.
    t = np.arange(int(60 * fs)) / fs
    x = np.sin(2 * np.pi * 4.0 * t) + np.sin(2 * np.pi * 12.0 * t)
    h4, h12 = analog_response("Wk", np.array([4.0, 12.0]))
    truth = (abs(h4) * np.sin(2 * np.pi * 4.0 * t + np.angle(h4))
             + abs(h12) * np.sin(2 * np.pi * 12.0 * t + np.angle(h12)))
    inner = slice(int(10 * fs), int(50 * fs))  # away from the 0.4 Hz high-pass's start-up
    y = weight(x, fs, "Wk")
    assert np.max(np.abs(y[inner] - truth[inner])) < 2e-3 * np.max(np.abs(truth))
    assert band_coverage("Wk", fs, "fft")[1] is None or fs / 2 < 80.0
    if not design_digital("Wk", fs).covers_nominal_band:
        iir = weight(x, fs, "Wk", method="fitted")
        assert np.max(np.abs(iir[inner] - truth[inner])) > 1e-2 * np.max(np.abs(truth))
