"""`tuktuk analyze`: spectra per gap-free stretch, never across a cut gap.

A record with long gaps is resampled stretch by stretch and the stretches are joined end to end
(the time axis jumps over each gap, nothing is interpolated). Welch segments must still lie
inside one stretch: a segment straddling the junction sees a step and two unrelated signals.
The files are real files on disk in formats the importer reads (a text CSV with a time column, a
tuktuk session folder); each test fails on the old joined estimate (checked: one Welch average
over the joined rows puts the body peak at the 0.5 Hz band edge, 20-30x the low-frequency power,
24 segments instead of 11 + 11; one FFT over the joined rows gives the 4-8 Hz band 0 % of the
power instead of 3 %). Gap-free records keep exactly the one-record estimate.
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path

import numpy as np
import pytest
from numpy.testing import assert_allclose, assert_array_equal
from scipy import signal

from analysis import spectra, spectral_peaks
from analysis.preprocess import G0
from tuktuk_tui.cli import main
from tuktuk_tui.cli.analyze import add_arguments, analyze_path

FS = 100.0
NPERSEG = 1000  # 0.1 Hz at 100 Hz: 10 s segments
# (start s, duration s, z bias m/s²): 60 s, a 60 s gap, 60 s whose z reads 0.5 m/s² higher (a
# 50 mg zero-g drift of the sensor over the pause, or a re-seated phone), a 20 s gap, 5 s.
PIECES = ((0.0, 60.0, 0.0), (120.0, 60.0, 0.5), (200.0, 5.0, 0.0))


def _gap_csv(path: Path, seed: int = 0) -> Path:
    """A smooth road: 0.02 m/s² r.m.s. body bounce at 1.3-1.7 Hz, an 11 Hz wheel line, noise."""
    rng = np.random.default_rng(seed)
    body = signal.butter(1, [1.3, 1.7], "bandpass", fs=FS, output="sos")
    lines = ["time_s,ax,ay,az"]
    for t0, dur, bias in PIECES:
        n = int(dur * FS)
        t = t0 + np.arange(n) / FS
        b = signal.sosfilt(body, rng.normal(size=n + 500))[500:]
        z = G0 + bias + 0.02 * b / b.std() + 0.05 * np.sin(2 * np.pi * 11.0 * t) \
            + rng.normal(scale=0.03, size=n)
        x, y = rng.normal(scale=0.05, size=n), rng.normal(scale=0.05, size=n)
        lines += [f"{a:.3f},{b_:.5f},{c:.5f},{d:.5f}" for a, b_, c, d in zip(t, x, y, z)]
    path.write_text("\n".join(lines) + "\n")
    return path


def _args(argv) -> argparse.Namespace:
    parser = argparse.ArgumentParser()
    add_arguments(parser)
    return parser.parse_args([str(a) for a in argv])


def _run(argv, capsys):
    code = main(["analyze", *[str(a) for a in argv]])
    cap = capsys.readouterr()
    return code, cap.out, cap.err


def _rows(t: np.ndarray, t0: float, t1: float) -> slice:
    """Rows of the prepared record between two times (the stretch written at t0..t1)."""
    return slice(int(np.searchsorted(t, t0 - 1e-9)), int(np.searchsorted(t, t1 - 1e-9)))


def _welch(x):
    return signal.welch(x, fs=FS, window="hann", nperseg=NPERSEG, noverlap=NPERSEG // 2,
                        detrend="constant")


def test_psd_is_averaged_over_segments_inside_each_stretch(tmp_path):
    res = analyze_path(_args([_gap_csv(tmp_path / "gap.csv")]))
    prep, ev = res["prepared"], res["evaluation"]
    z = prep.channels["accelerometer"][:, 2]
    s = ev.sensor("accelerometer")
    # Reference built independently: scipy's Welch over each long stretch, the two averages
    # weighted by their 11 segments each; the 5 s stretch holds no 10 s segment.
    a, b = _rows(prep.t, 0.0, 60.0), _rows(prep.t, 120.0, 180.0)
    assert (a.stop - a.start, b.stop - b.start) == (6000, 6000)
    f, pa = _welch(z[a])
    _, pb = _welch(z[b])
    assert_allclose(s.peaks.spectrum.psd, (11 * pa + 11 * pb) / 22, rtol=1e-12)
    assert s.peaks.spectrum.n_averages == 22 and s.peaks.spectrum.nperseg == NPERSEG
    plan = s.spectrum_plan
    assert [(p.start, p.stop, p.n_segments) for p in plan.used] == [(0, 6000, 11),
                                                                    (6000, 12000, 11)]
    assert [(p.start, p.stop) for p in plan.skipped] == [(12000, 12500)]
    # The body peak, not the junction's step: the old joined estimate had its maximum at the
    # 0.5 Hz band edge and ~20x the power at 0.5-0.8 Hz.
    assert 1.3 < s.peaks.sprung.frequency_hz < 1.7 and not s.peaks.sprung.at_band_edge
    joined = spectra.welch_psd(z, FS)
    lo = (f >= 0.5) & (f <= 0.8)
    assert joined.psd[lo].mean() > 10 * s.peaks.spectrum.psd[lo].mean()  # the scenario bites
    # 4-8 Hz band r.m.s.: each stretch's own FFT, mean squares weighted by samples (joined,
    # the step's power made the band 0 % of the total instead of 3 %).
    c = _rows(prep.t, 200.0, 205.0)
    parts = [(sl.stop - sl.start, spectra.band_rms(z[sl], FS)) for sl in (a, b, c)]
    n = sum(k for k, _ in parts)
    assert_allclose(s.band.rms, np.sqrt(sum(k * r.rms ** 2 for k, r in parts) / n), rtol=1e-12)
    assert_allclose(s.band.total_rms, np.sqrt(sum(k * r.total_rms ** 2 for k, r in parts) / n),
                    rtol=1e-12)
    assert spectra.band_rms(z, FS).fraction_of_power < s.band.fraction_of_power / 3


def test_json_and_table_say_segments_stretches_and_what_was_left_out(tmp_path, capsys):
    path = _gap_csv(tmp_path / "gap.csv")
    code, out, err = _run([path, "--json"], capsys)
    assert code == 0, err
    doc = json.loads(out)
    pk = doc["sensors"]["accelerometer"]["peaks"]
    assert 1.3 < pk["sprung"]["frequency_hz"] < 1.7 and not pk["sprung"]["at_band_edge"]
    assert pk["spectrum"]["n_averages"] == 22
    plan = doc["sensors"]["accelerometer"]["spectrum_plan"]
    assert plan["nperseg"] == NPERSEG and plan["resolution_hz"] == pytest.approx(0.1)
    assert [p["n_segments"] for p in plan["used"]] == [11, 11]
    assert [p["n_samples"] for p in plan["skipped"]] == [500]
    assert [p["n_samples"] for p in doc["spectra"]["stretches"]] == [6000, 6000, 500]
    note = doc["spectra"]["notes"][0]
    assert "22 Welch segments of 1000 samples (10 s, resolution 0.1 Hz)" in note
    assert "within 2 gap-free stretches" in note and "0.0–60.0 s: 11" in note
    assert "120.0–180.0 s: 11" in note and "200.0–205.0 s, 500 samples" in note
    assert "never cross a gap" in doc["spectra"]["method"]
    assert any("shorter than one 1000-sample Welch segment" in w and "500 samples" in w
               for w in doc["warnings"])
    code, out, err = _run([path], capsys)
    assert code == 0, err
    assert "22 segments in 2 gap-free stretches, 1 too short left out" in out
    assert any(line.startswith("  note: z PSD (accelerometer): 22 Welch segments")
               for line in out.splitlines())
    assert any(line.startswith("  WARNING: z PSD: 1 gap-free stretch shorter")
               for line in out.splitlines())


def _gap_session(root: Path) -> Path:
    """A two-sensor session: 60 s, 30 s of lost frames, 60 s; one lap across the gap.

    Each stretch has its own slow swell on the seat (a different road grade) and the wheel
    sensor its own bias, as after a stop: joined, the segments at the junction see steps.
    """
    from tuktuk_tui.device.decoder import SampleBlock
    from tuktuk_tui.recording.session import Session

    fs = 250.0
    rng = np.random.default_rng(5)
    s = Session.create(root, "gap-test", created="2026-01-05T10:00:00Z",
                       device={"rate_hz": 250, "range_g": 4})
    seq0 = 0
    for t0, bias in ((0.0, 0.0), (90.0, 0.8)):
        n = int(60 * fs)
        t = t0 + np.arange(n) / fs
        road = rng.normal(size=n + 1000)
        diff_z = signal.lfilter(*signal.iirpeak(10.0, 3, fs=fs), road)[1000:] * 3.0
        seat_z = signal.lfilter(*signal.butter(2, 2.0, fs=fs), diff_z) \
            + 0.02 * rng.normal(size=n) + 0.5 * bias * np.sin(2 * np.pi * 0.05 * (t - t0))
        seat = np.column_stack([0.05 * rng.normal(size=n), 0.05 * rng.normal(size=n),
                                seat_z + G0])
        diff = np.column_stack([0.1 * rng.normal(size=n), 0.1 * rng.normal(size=n),
                                diff_z + G0 + bias])
        s.write_samples(SampleBlock(seq0 + np.arange(n, dtype=np.int64), t + 3.0, seat, diff,
                                    np.full(n, 0x03, np.uint8)))
        seq0 += n + int(30 * fs)  # 30 s of frames lost between the stretches
    s.start_lap(20, 1, t=13.0)
    s.end_lap(143.0)
    s.close()
    return s.path


def test_transmissibility_and_lap_peaks_per_stretch(tmp_path, capsys):
    path = _gap_session(tmp_path)
    res = analyze_path(_args([path]))
    prep, ev = res["prepared"], res["evaluation"]
    assert len(res["breaks"]) == 1
    cut = res["breaks"][0]
    x, y = prep.channels["diff"][:, 2], prep.channels["seat"][:, 2]
    kw = dict(fs=prep.fs, window="hann", nperseg=1000, noverlap=500, detrend="constant")
    gxx = gyy = gxy = 0
    for sl in (slice(0, cut), slice(cut, x.size)):
        gxx = gxx + signal.welch(x[sl], **kw)[1] * 29
        gyy = gyy + signal.welch(y[sl], **kw)[1] * 29
        gxy = gxy + signal.csd(x[sl], y[sl], **kw)[1] * 29
    tr = ev.transmissibility
    assert tr.spectrum.n_averages == 58 and [p.n_segments for p in tr.plan.used] == [29, 29]
    assert_allclose(tr.spectrum.h1, gxy / gxx, rtol=1e-10)
    assert_allclose(tr.spectrum.coherence, np.abs(gxy) ** 2 / (gxx * gyy), rtol=1e-10)
    # The per-stretch PSD of the wheel keeps the 10 Hz peak; notes name both stretches.
    assert ev.sensor("diff").peaks.unsprung.frequency_hz == pytest.approx(10.0, abs=0.6)
    assert any(n.startswith("transmissibility: 58 Welch segments of 1000 samples") and
               "within 2 gap-free stretches" in n for n in ev.notes)
    # The lap spans the gap: its peaks come from its two stretches (never across the gap).
    lap = res["laps"][0]
    assert lap["psd_stretches"] == 2 and lap["psd_nperseg"] == 2500
    # the lap's device times 13-143 s count from the first sample (device t = 3 s), as prep.t
    assert (lap["t_start"], lap["t_end"]) == (10.0, 140.0)
    assert lap["psd_segments"] == sum(1 + (n - 2500) // 1250 for n in (cut - int(np.searchsorted(
        prep.t, 10.0)), int(np.searchsorted(prep.t, 140.0)) - cut))
    code, out, err = _run([path], capsys)
    assert code == 0, err
    assert f"lap 1 {lap['psd_segments']} segments in 2 stretches" in out


def _gap_free_reference(res):
    """The old one-record estimate over the prepared rows (what a gap-free file must keep)."""
    prep, ev = res["prepared"], res["evaluation"]
    sel = res["select"] or slice(None)
    for s in ev.sensors:
        ref = spectral_peaks.natural_frequency_peaks(prep.channels[s.name][sel, 2], prep.fs,
                                                     resolution_hz=0.1)
        assert_array_equal(s.peaks.spectrum.psd, ref.spectrum.psd)
        assert s.peaks.sprung == ref.sprung and s.peaks.unsprung == ref.unsprung
        assert s.spectrum_plan.n_segments == ref.spectrum.n_averages
        assert s.spectrum_plan.nperseg == ref.spectrum.nperseg and len(s.spectrum_plan.used) == 1
        assert s.band == spectra.band_rms(prep.channels[s.name][sel, 2], prep.fs)
    if ev.transmissibility is not None:
        ref = spectra.transmissibility(prep.channels["diff"][sel, 2],
                                       prep.channels["seat"][sel, 2], prep.fs)
        assert_array_equal(ev.transmissibility.spectrum.h1, ref.h1)
        assert_array_equal(ev.transmissibility.spectrum.coherence, ref.coherence)


@pytest.mark.parametrize("argv", [[], ["--lap", "3"]])
def test_gap_free_demo_is_exactly_the_one_record_estimate(repo_dir, argv):
    res = analyze_path(_args([repo_dir / "recordings" / "demo-paper-plan", *argv]))
    assert res["breaks"] == ()
    _gap_free_reference(res)
    if not argv:
        prep = res["prepared"]
        for row in res["laps"]:
            sl = slice(int(np.searchsorted(prep.t, row["t_start"])),
                       int(np.searchsorted(prep.t, row["t_end"])))
            ref = spectral_peaks.natural_frequency_peaks(prep.channels["seat"][sl, 2], prep.fs)
            assert row["sprung_hz"] == ref.sprung.frequency_hz
            assert row["psd_stretches"] == 1 and row["psd_segments"] == ref.spectrum.n_averages


def test_gap_free_real_file_is_exactly_the_one_record_estimate(realdata_dir):
    res = analyze_path(_args([realdata_dir / "bus-phone" / "08_L31_SOR_NB18.csv"]))
    assert res["breaks"] == ()
    _gap_free_reference(res)
