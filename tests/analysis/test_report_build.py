"""Report objects built from synthetic recordings: each number checked against its source."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest
from numpy.testing import assert_allclose

from tests.support.synth_report import synth_arrays, synth_recording

from analysis import iso2631  # noqa: E402
from analysis.errors import AnalysisInputError  # noqa: E402
from analysis.parameters import quarter_car_preset  # noqa: E402
from analysis.quarter_car import undamped_natural_frequencies  # noqa: E402
from analysis.report import G0, RecordingData, build_report  # noqa: E402
from tuktuk_tui.bundle.writer import report_to_dict  # noqa: E402


@pytest.fixture(scope="module")
def data():
    return synth_recording(lap_s=30.0)


@pytest.fixture(scope="module")
def report(data):
    return build_report(data, generated_at="2026-01-01T00:00:00Z")


def test_recording_data_rejects_bad_arrays():
    t = np.arange(10) / 250.0
    with pytest.raises(AnalysisInputError, match="shape"):
        RecordingData.from_arrays(t, np.zeros((10, 2)))
    with pytest.raises(AnalysisInputError, match="increasing"):
        RecordingData.from_arrays(t[::-1], np.zeros((10, 3)))
    with pytest.raises(AnalysisInputError, match="at least 2"):
        RecordingData.from_arrays(t[:1], np.zeros((1, 3)))
    seat = np.random.default_rng(1).normal(size=(10, 3)) + [0.0, 0.0, 9.81]
    d = RecordingData.from_arrays(t, seat, np.full((10, 3), np.nan))
    assert d.diff is None and d.diff_axes() == ()
    assert not d.t.flags.writeable


def test_lap_comfort_is_iso2631_on_exactly_the_lap_samples(data, report):
    lap = data.laps[2]
    row = next(r for r in report.comfort.rows if r.scope == "lap" and r.lap_id == lap.id)
    sl = data.index_range(lap.t_start, lap.t_end)
    assert row.trace.n_samples == sl.stop - sl.start == 7500
    assert row.trace.t_start == data.t[sl.start] and row.trace.t_end == data.t[sl.stop - 1]
    # Gravity removed as `tuktuk analyze` does: projection on the recording's measured vertical;
    # the whole (continuous) recording weighted once, the lap a slice of it.
    from analysis.preprocess import project_gravity
    from analysis.weighting import weight

    seat = project_gravity(data.seat).acceleration
    for i, axis in enumerate("xyz"):
        aw = weight(seat[:, i], data.fs, "Wk" if axis == "z" else "Wd")
        run = iso2631.running_rms(aw, data.fs)[sl]
        ref = iso2631.evaluate_weighted(aw[sl], data.fs, axis=axis)
        assert ref.weighted_rms == pytest.approx(np.sqrt(np.mean(aw[sl] ** 2)), rel=1e-12)
        ref = type(ref)(**{**ref.__dict__, "mtvv": float(run.max())})
        got = row.axis(axis)
        assert got.weighting == ("Wk" if axis == "z" else "Wd")
        assert_allclose(
            [got.a_w.value, got.mtvv.value, got.vdv.value, got.crest_factor.value, got.peak.value],
            [ref.weighted_rms, ref.mtvv, ref.vdv, ref.crest_factor, ref.peak], rtol=1e-12)
        assert "6.1" in got.a_w.trace.clause and "6.3.2" in got.vdv.trace.clause
        assert got.a_w.trace.n_samples == 7500
    a_v = math.sqrt(sum(row.axis(a).a_w.value ** 2 for a in "xyz"))
    assert_allclose(row.a_v.value, a_v, rtol=1e-12)
    assert row.label == iso2631.comfort_reaction(a_v).label
    assert row.label in row.labels_overlap
    assert (row.speed_kmh, row.run) == (lap.speed_kmh, lap.run)


def test_segments_are_evaluated_between_their_marks(data, report):
    segs = [r for r in report.comfort.rows if r.scope == "segment" and r.lap_id == 1]
    assert [r.segment for r in segs] == ["straight 1", "left curve"]
    lap = data.laps[0]
    assert segs[0].trace.t_start == pytest.approx(lap.t_start, abs=1 / data.fs)
    assert segs[1].trace.t_end == pytest.approx(lap.t_end, abs=1 / data.fs)
    assert segs[0].trace.n_samples + segs[1].trace.n_samples == 7500


def test_repeated_runs_flag_a_difference_over_10_percent():
    d = synth_recording(lap_s=25.0, speeds=(20, 30), run_gain={(30, 2): 1.3})
    r = build_report(d)
    lap_level = {(a.speed_kmh, a.metric): a for a in r.comfort.agreement if a.segment is None}
    assert lap_level[(30.0, "a_v")].flagged and lap_level[(30.0, "a_v")].spread > 0.2
    assert not lap_level[(20.0, "a_v")].flagged and lap_level[(20.0, "a_v")].spread < 0.1
    values = lap_level[(30.0, "a_wz")].values
    assert_allclose(lap_level[(30.0, "a_wz")].spread, (max(values) - min(values)) / np.mean(values))
    assert any("differ by more than 10 %" in w for w in r.warnings)


def test_exposure_energy_averages_the_laps_and_reaches_eu_values(report):
    laps = [r for r in report.comfort.laps() if r.speed_kmh == 20.0]
    ex = next(e for e in report.comfort.exposure if e.speed_kmh == 20.0)
    n = np.array([r.trace.n_samples for r in laps], float)
    for i, axis in enumerate("xyz"):
        aw = np.array([r.axis(axis).a_w.value for r in laps])
        assert_allclose(ex.a_w_axes[i].value, math.sqrt(np.sum(aw**2 * n) / n.sum()), rtol=1e-12)
    k_aw = max(1.4 * ex.a_w_axes[0].value, 1.4 * ex.a_w_axes[1].value, ex.a_w_axes[2].value)
    assert_allclose(ex.a8_per_hour.value, k_aw * math.sqrt(1 / 8), rtol=1e-12)
    # A(8) = a8_per_hour * sqrt(hours): at the reported times it equals 0.5 and 1.15 m/s².
    assert_allclose(ex.a8_per_hour.value * math.sqrt(ex.hours_to_action.value), 0.5, rtol=1e-9)
    assert_allclose(ex.a8_per_hour.value * math.sqrt(ex.hours_to_limit.value), 1.15, rtol=1e-9)
    assert "2002/44/EC" in ex.a8_per_hour.trace.clause
    assert any(e.speed_kmh is None for e in report.comfort.exposure)  # all laps together


def test_spectra_find_the_model_modes(report):
    f_body, f_wheel = undamped_natural_frequencies(quarter_car_preset("field"))
    assert [s.speed_kmh for s in report.spectra.speeds] == [20.0, 30.0, 40.0]
    for s in report.spectra.speeds:
        assert abs(s.sprung_peak_hz.value / f_body - 1) < 0.15
        assert abs(s.unsprung_peak_hz.value / f_wheel - 1) < 0.25
        assert len(s.frequency_hz) == len(s.psd_seat_z) == len(s.psd_diff_z)
        assert len(s.transmissibility_frequency_hz) == len(s.transmissibility) == len(s.coherence)
        assert max(s.frequency_hz) <= 50.0
        # Below the body mode the seat follows the differential: |T| ~ 1 with high coherence.
        assert 1.0 < s.transmissibility_at_sprung.value < 3.0


def test_modal_check_fails_table_ii_and_passes_the_field_model(report):
    m = report.modal
    by = {(c.model, c.mode.split()[0]): c for c in m.checks}
    assert not by[("normal", "body")].passed and not by[("normal", "wheel")].passed
    assert by[("field", "body")].passed and by[("field", "wheel")].passed
    assert by[("normal", "body")].relative_difference < -0.5  # Table II: far too soft
    assert "normal FAILS" in m.verdict and "field passes" in m.verdict
    names = {v.name: v for v in m.identified}
    p = quarter_car_preset("field")
    assert abs(names["k_s"].value / p.k_s - 1) < 0.15
    assert names["k_s"].unit == "N/m" and "eq. 4" in names["k_s"].trace.clause


def test_tuning_compares_original_and_zeta_design_on_every_lap(data, report):
    t = report.tuning
    assert t.available and len(t.rows) == len(data.laps)
    rec = {v.name: v.value for v in t.recommended}
    orig = {v.name: v.value for v in t.original}
    assert_allclose(rec["xi_s"], 0.3, rtol=1e-12)
    assert rec["k_s"] == orig["k_s"]
    for row in t.rows:
        # Less damping: a lower weighted r.m.s. and more rattle space (the trade-off shown).
        assert row.recommended_a_w.value < row.original_a_w.value
        assert row.recommended_travel_rms.value > row.original_travel_rms.value
        assert row.original_a_w.trace.sensor == "diff"


def test_only_the_seat_z_axis_recorded():
    t, seat, diff, seq, laps = synth_arrays(lap_s=25.0, speeds=(20,), runs=(1,))
    seat[:, :2] = np.nan
    d = RecordingData.from_arrays(t, seat, diff, fs=250.0, seq=seq, laps=laps)
    r = build_report(d)
    lap = r.comfort.laps()[0]
    assert [a.axis for a in lap.axes] == ["z"]
    assert not lap.a_v.valid and "missing x, y" in lap.a_v.note
    assert lap.label.endswith("(from a_wz only)")
    validity = {v.metric: v for v in r.data_quality.validity}
    assert not validity["a_v total value, Annex C label"].valid
    ex = r.comfort.exposure[0]
    assert ex.dominant_axis == "z" and "lower bound" in ex.a8_per_hour.note
    assert r.data_quality.seat_axes == ("z",)


def test_without_a_differential_sensor():
    t, seat, _, seq, laps = synth_arrays(lap_s=25.0, speeds=(20,), runs=(1, 2))
    d = RecordingData.from_arrays(t, seat, None, fs=250.0, seq=seq, laps=laps)
    r = build_report(d)
    s = r.spectra.speeds[0]
    assert s.sprung_peak_hz.valid and not s.unsprung_peak_hz.valid
    assert s.transmissibility == () and s.psd_diff_z == ()
    assert not r.tuning.available and "differential" in r.tuning.reason
    assert r.modal.checks == () and "cannot be checked" in r.modal.verdict


def test_lost_frames_clipping_and_held_samples_are_counted_per_lap():
    t, seat, diff, seq, laps = synth_arrays(lap_s=25.0, speeds=(20,), runs=(1, 2))
    base = build_report(RecordingData.from_arrays(t, seat, diff, fs=250.0, seq=seq, laps=laps,
                                                  range_g=4.0))
    base_q = {row.lap_id: row for row in base.data_quality.laps}
    assert base_q[2].lost_frames == 0 and base_q[2].held_samples == 0
    lap2 = laps[1]
    i0 = int(np.searchsorted(t, lap2.t_start)) + 1000
    keep = np.ones(t.size, bool)
    keep[i0:i0 + 50] = False  # 50 frames lost inside lap 2
    seat[i0 + 200:i0 + 204, 2] = 4 * G0  # 4 samples on the +4 g rail
    seat[i0 + 400:i0 + 403] = seat[i0 + 399]  # 3 held rows (the sensor repeated itself)
    diff[i0 + 400:i0 + 403] = diff[i0 + 399]
    d = RecordingData.from_arrays(t[keep], seat[keep], diff[keep], fs=250.0, seq=seq[keep],
                                  laps=laps, range_g=4.0)
    r = build_report(d)
    q = {row.lap_id: row for row in r.data_quality.laps}
    assert (q[2].lost_frames, q[2].gaps) == (50, 1)
    assert_allclose(q[2].gap_s, 50 / 250.0, rtol=1e-9)
    assert (q[1].lost_frames, q[1].gaps) == (0, 0)
    assert q[None].lost_frames == 50
    assert q[2].clipped_samples == base_q[2].clipped_samples + 4
    assert q[1].clipped_samples == base_q[1].clipped_samples
    assert q[2].held_samples == 3 and q[1].held_samples == 0
    assert any("50 frames lost" in w for w in r.warnings)
    assert r.data_quality.fs_measured == pytest.approx(250.0, rel=1e-9)


def test_a_recording_without_laps_still_reports():
    t, seat, diff, seq, _ = synth_arrays(lap_s=30.0, speeds=(30,), runs=(1,))
    r = build_report(RecordingData.from_arrays(t, seat, diff, fs=250.0, seq=seq))
    assert [row.scope for row in r.comfort.rows] == ["recording"]
    assert [s.speed_kmh for s in r.spectra.speeds] == [None]
    assert r.comfort.agreement == () and r.comfort.exposure == ()
    assert r.tuning.rows == ()


def test_the_same_data_give_the_same_report(data, report):
    again = build_report(data, generated_at="2026-01-01T00:00:00Z")
    assert json.dumps(report_to_dict(again), sort_keys=True) == \
        json.dumps(report_to_dict(report), sort_keys=True)
