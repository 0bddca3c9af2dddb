"""The report's spectra, transmissibility, identification and tuning run per gap-free stretch.

The old report joined the laps end to end (each lap's mean removed) and ran one Welch estimate
over the result, so segments straddled the junctions. These tests pin the per-stretch numbers
to estimates made lap by lap with scipy directly, and check the bookkeeping the report shows:
which laps and samples, how many segments, the resolution, and what was left out.
"""

from __future__ import annotations

import json
import re
from pathlib import Path

import numpy as np
import pytest
from numpy.testing import assert_allclose
from scipy import signal

from tests.support.synth_report import synth_arrays

from analysis import spectra  # noqa: E402
from analysis.report import G0, Lap, RecordingData, build_report  # noqa: E402
from tuktuk_tui.cli import main  # noqa: E402

FS = 250.0
DEMO = Path(__file__).resolve().parents[2] / "recordings" / "demo-paper-plan"


def _count(n: int, nper: int) -> int:
    """Welch segments of nper (50 % overlap) inside n samples."""
    return 0 if n < nper else 1 + (n - nper) // (nper - nper // 2)


def _per_lap(x_laps, y_laps, nper):
    """Auto- and cross-spectra lap by lap (scipy), averaged weighted by segment count."""
    kw = dict(fs=FS, window="hann", nperseg=nper, noverlap=nper // 2, detrend="constant")
    gxx = gyy = gxy = 0.0
    n = 0
    for x, y in zip(x_laps, y_laps):
        k = _count(x.size, nper)
        if not k:
            continue
        f, pxx = signal.welch(x, **kw)
        _, pyy = signal.welch(y, **kw)
        _, pxy = signal.csd(x, y, **kw)
        gxx, gyy, gxy, n = gxx + k * pxx, gyy + k * pyy, gxy + k * pxy, n + k
    return f, gxx / n, gyy / n, gxy / n


@pytest.fixture(scope="module")
def two_laps():
    t, seat, diff, seq, laps = synth_arrays(lap_s=40.0, speeds=(20,), runs=(1, 2))
    data = RecordingData.from_arrays(t, seat, diff, fs=FS, seq=seq, laps=laps)
    return data, build_report(data)


def test_psd_and_transmissibility_are_the_laps_own_estimates_averaged(two_laps):
    data, report = two_laps
    s = report.spectra.speeds[0]
    # The vertical of the recording's one preparation (gravity projected once).
    rows = data.evaluated
    sls = [rows.index_range(lap.t_start, lap.t_end) for lap in data.laps]
    seat = [rows.seat[sl, 2] for sl in sls]
    dz = [rows.diff[sl, 2] for sl in sls]
    # PSD at 0.1 Hz: 2500-sample segments, 1 + 7500 // 1250 = 7 per 40 s lap.
    f, g_seat, g_diff, _ = _per_lap(seat, dz, 2500)
    keep = f <= 50.0
    assert_allclose(s.frequency_hz, f[keep], rtol=1e-12)
    assert_allclose(s.psd_seat_z, g_seat[keep], rtol=1e-9)
    assert_allclose(s.psd_diff_z, g_diff[keep], rtol=1e-9)
    # H1 at 0.25 Hz: 1000-sample segments, 19 per lap; spectra averaged, then divided.
    ft, gxx, gyy, gxy = _per_lap(dz, seat, 1000)
    kt = ft <= 50.0
    assert_allclose(s.transmissibility, np.abs(gxy / gxx)[kt], rtol=1e-9)
    assert_allclose(s.coherence, (np.abs(gxy) ** 2 / (gxx * gyy))[kt], rtol=1e-9)
    # The old estimate (laps' means removed and joined) is a different number: this test
    # tells the two apart.
    joined = spectra.welch_psd(np.concatenate([x - x.mean() for x in seat]), FS, resolution_hz=0.1)
    assert not np.allclose(joined.psd[keep], s.psd_seat_z, rtol=1e-3)
    # Traceable: the samples are the two laps', the note gives segments and resolution.
    assert s.trace.n_samples == sum(sl.stop - sl.start for sl in sls) == 20000
    assert "14 Welch segments of 2500 samples" in s.sprung_peak_hz.note
    assert "resolution 0.1 Hz" in s.sprung_peak_hz.note
    assert "(lap 1: 7, lap 2: 7)" in s.sprung_peak_hz.note
    assert "38 Welch segments of 1000 samples" in s.transmissibility_at_sprung.note
    assert "never cross a lap junction" in s.trace.clause


def _swell_laps(n_laps=4, lap_s=30.0, pause_s=5.0, seed=1):
    """Laps of separate drives: each its own 0.05 Hz swell and offset; seat = body filter."""
    rng = np.random.default_rng(seed)
    w0, zeta = 2 * np.pi * 1.1, 0.3
    b, a = signal.bilinear([2 * zeta * w0, w0 ** 2], [1, 2 * zeta * w0, w0 ** 2], FS)
    n_lap, warm, n_pause = int(lap_s * FS), int(30 * FS), int(pause_s * FS)
    xs, ys, laps, i = [], [], [], 0
    for k in range(n_laps):
        tt = np.arange(n_lap + warm) / FS
        x = (rng.normal(0, 1, tt.size) + 2 * np.sin(2 * np.pi * 0.05 * tt + rng.uniform(0, 6.3))
             + rng.uniform(-3, 3))
        y = signal.lfilter(b, a, x)
        xs += [rng.normal(0, 0.01, n_pause), x[-n_lap:]]
        ys += [rng.normal(0, 0.01, n_pause), y[-n_lap:]]
        i += n_pause
        laps.append(Lap(k + 1, 30.0, k + 1, 250.0, i / FS, (i + n_lap) / FS))
        i += n_lap
    x, y = np.concatenate(xs), np.concatenate(ys)
    n = x.size
    seat = np.column_stack([np.zeros(n), np.zeros(n), y + G0])
    diff = np.column_stack([np.zeros(n), np.zeros(n), x + G0])
    data = RecordingData.from_arrays(np.arange(n) / FS, seat, diff, fs=FS, seq=np.arange(n),
                                     laps=laps)
    return data, (b, a)


# Not a quarter car (no wheel mode): the tyre-stiffness fit may overflow on its way to failing.
@pytest.mark.filterwarnings("ignore:divide by zero:RuntimeWarning")
def test_junctions_do_not_drop_the_coherence_or_bias_h1():
    data, (b, a) = _swell_laps()
    s = build_report(data).spectra.speeds[0]
    f = np.asarray(s.transmissibility_frequency_hz)
    band = (f >= 2.0) & (f <= 10.0)
    h_true = np.abs(signal.freqz(b, a, worN=f, fs=FS)[1])
    # Reference: per stretch min coherence 0.97 and |H1| within 2.2 % of the filter's; the
    # old report (laps joined) on the same recording: coherence down to 0.38.
    assert np.min(np.asarray(s.coherence)[band]) > 0.95
    assert_allclose(np.asarray(s.transmissibility)[band], h_true[band], rtol=0.05)


def test_a_gap_and_a_short_lap_are_left_out_and_reported():
    t, seat, diff, seq, laps = synth_arrays(lap_s=40.0, speeds=(20,), runs=(1, 2, 3))
    lap2, lap3 = laps[1], laps[2]
    i_end = int(np.searchsorted(t, lap2.t_end))
    keep = np.ones(t.size, bool)
    keep[i_end - 850:i_end - 750] = False  # 100 frames (0.4 s) lost 3 s before lap 2 ends
    laps = (laps[0], lap2, Lap(lap3.id, lap3.speed_kmh, lap3.run, lap3.distance_m,
                               lap3.t_start, lap3.t_start + 6.0))  # a 6 s lap: 1500 samples
    data = RecordingData.from_arrays(t[keep], seat[keep], diff[keep], fs=FS, seq=seq[keep],
                                     laps=laps)
    r = build_report(data)
    s = r.spectra.speeds[0]
    tail = data.index_range(data.t[i_end - 850], lap2.t_end)
    assert tail.stop - tail.start == 750
    t_tail = f"{data.t[tail.start]:.1f}–{data.t[tail.stop - 1]:.1f} s"
    # PSD (2500-sample segments): lap 1 gives 7, lap 2 before the gap (9150 samples) 6; the
    # 750 samples after the gap and the 6 s lap 3 are shorter than one segment.
    note = s.sprung_peak_hz.note
    assert "13 Welch segments of 2500 samples" in note
    assert "lap 1: 7, lap 2 " in note and ": 6)" in note
    assert f"lap 2 {t_tail}, 750 samples" in note and "lap 3, 1500 samples" in note
    assert s.sprung_peak_hz.trace.n_samples == 10000 + 9150
    psd_warn = [w for w in r.warnings if "seat PSD" in w]
    assert len(psd_warn) == 1
    assert "2 stretches shorter than one 2500-sample Welch segment (0.1 Hz) left out" in psd_warn[0]
    assert f"lap 2 {t_tail} (750 samples)" in psd_warn[0] and "lap 3 (1500 samples)" in psd_warn[0]
    # H1 (1000-sample segments): lap 3 holds 1 + 500 // 500 = 2, only the tail is left out.
    assert "38 Welch segments of 1000 samples" in s.transmissibility_at_sprung.note  # 19+17+2
    h1_warn = [w for w in r.warnings if "transmissibility" in w and "left out" in w]
    assert len(h1_warn) == 1 and "1 stretch shorter than one 1000-sample" in h1_warn[0]
    assert "lap 3" not in h1_warn[0]
    # Identification: H1 within the stretches, which the note names.
    ks = {v.name: v for v in r.modal.identified}["k_s"]
    assert "inside the 4 gap-free stretches" in ks.note and f"lap 2 {t_tail}" in ks.note
    # Tuning: a simulation needs one continuous drive, so lap 2 runs on its longest piece.
    row = {row.lap_id: row for row in r.tuning.rows}[2]
    # 9150 samples, the first 0.2 x 36.6 s = 1830 settle.
    assert row.original_a_w.trace.n_samples == 9150 - 1830
    assert any(w.startswith("lap 2: tuning comparison on its longest gap-free stretch") for w in
               r.warnings)
    assert "longest gap-free stretch" in r.tuning.method


def test_the_demo_still_finds_the_body_and_wheel_and_says_how(tmp_path):
    assert main(["report", str(DEMO), "--out", str(tmp_path), "--format", "json"]) == 0
    r = json.loads((tmp_path / "report.json").read_text("utf-8"))["report"]
    n_lap = {row["lap_id"]: row["trace"]["n_samples"] for row in r["comfort"]["rows"]
             if row["scope"] == "lap"}
    for s in r["spectra"]["speeds"]:
        # Body ≈ 1 Hz, wheel ≈ 9 Hz (demo: 1.06-1.13 Hz and 8.2-9.2 Hz over the speeds).
        assert 0.9 < s["sprung_peak_hz"]["value"] < 1.3
        assert 7.5 < s["unsprung_peak_hz"]["value"] < 10.5
        counts = dict(re.findall(r"lap (\d+): (\d+)", s["sprung_peak_hz"]["note"]))
        assert {int(k): int(v) for k, v in counts.items()} == {
            i: _count(n_lap[i], 2500) for i in s["lap_ids"]}
        assert s["trace"]["n_samples"] == sum(n_lap[i] for i in s["lap_ids"])
