"""The report and ``tuktuk analyze`` give the same a_w for the same lap.

Same samples, same gravity projection (the stretch's measured vertical), same weighting: the
seat a_w of a lap in the report bundle equals ``tuktuk analyze --lap N --json`` and the lap row
of ``tuktuk analyze``. The session is recorded with the sensor tilted 8 degrees so that a
pipeline that skips the projection shows up on every axis.
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

from tuktuk_tui.cli import main
from tuktuk_tui.bundle.writer import make_report

G0 = 9.80665
FS = 250.0
DEMO = Path(__file__).resolve().parents[2] / "recordings" / "demo-paper-plan"


def _tilted_session(root: Path) -> Path:
    from scipy import signal as sg

    from tuktuk_tui.device.decoder import SampleBlock
    from tuktuk_tui.recording.session import Session

    n = int(70 * FS)
    t = np.arange(n) / FS
    rng = np.random.default_rng(5)
    diff_z = sg.lfilter(*sg.iirpeak(10.0, 3, fs=FS), rng.normal(size=n)) * 3.0
    seat_z = sg.lfilter(*sg.butter(2, 2.0, fs=FS), diff_z) + 0.05 * rng.normal(size=n)
    body = np.column_stack([0.08 * rng.normal(size=n), 0.08 * rng.normal(size=n), seat_z + G0])
    tilt = np.radians(8.0)  # sensor pitched 8° about y: gravity leaks into its x axis
    rot = np.array([[np.cos(tilt), 0, -np.sin(tilt)], [0, 1, 0], [np.sin(tilt), 0, np.cos(tilt)]])
    seat = body @ rot.T
    diff = np.column_stack([0.1 * rng.normal(size=n), 0.1 * rng.normal(size=n), diff_z + G0])
    s = Session.create(root, "qa-tilt", created="2026-01-05T10:00:00Z",
                       device={"rate_hz": 250, "range_g": 4})
    s.write_samples(SampleBlock(np.arange(n, dtype=np.int64), t + 2.0, seat, diff,
                                np.full(n, 0x03, np.uint8)))
    s.start_lap(20, 1, t=5.0)
    s.mark_segment("straight", 5.0)
    s.end_lap(35.0)
    s.start_lap(20, 2, t=35.0)
    s.mark_segment("straight", 35.0)
    s.end_lap(65.0)
    s.close()
    return s.path


def _analyze_json(capsys, *argv):
    code = main(["analyze", *argv, "--json"])
    cap = capsys.readouterr()
    assert code == 0, cap.err
    return json.loads(cap.out)


def _report_laps(path, report=None):
    report = report or make_report(path, generated_at="2026-01-01T00:00:00Z")
    return {row.lap_id: row for row in report.comfort.rows if row.scope == "lap"}


@pytest.fixture(scope="module")
def demo_report():
    assert (DEMO / "manifest.json").is_file(), "recordings/demo-paper-plan is missing"
    return make_report(DEMO, generated_at="2026-01-01T00:00:00Z")


def test_lap_a_w_of_analyze_equals_the_report_tilted_sensor(tmp_path, capsys):
    path = _tilted_session(tmp_path)
    laps = _report_laps(path)
    table = {r["id"]: r for r in _analyze_json(capsys, str(path))["laps"]}
    for lap_id in (1, 2):
        alone = _analyze_json(capsys, str(path), "--lap", str(lap_id))["sensors"]["seat"]["iso"]
        axes = {a["axis"]: a["weighted_rms"] for a in alone["axes"]}
        row = {a.axis: a.a_w.value for a in laps[lap_id].axes}
        for axis in "xyz":
            assert row[axis] == pytest.approx(axes[axis], rel=1e-9), (lap_id, axis)
        assert laps[lap_id].a_v.value == pytest.approx(alone["comfort"]["value"], rel=1e-9)
        assert table[lap_id]["a_w_z"] == pytest.approx(axes["z"], rel=1e-9)
        assert table[lap_id]["n_samples"] == laps[lap_id].trace.n_samples


def test_lap_a_w_z_of_analyze_equals_the_report_demo(capsys, demo_report):
    laps = _report_laps(DEMO, demo_report)
    for lap_id in (3, 6):
        alone = _analyze_json(capsys, str(DEMO), "--lap", str(lap_id))["sensors"]["seat"]["iso"]
        z = next(a for a in alone["axes"] if a["axis"] == "z")
        report_z = next(a for a in laps[lap_id].axes if a.axis == "z")
        assert report_z.a_w.value == pytest.approx(z["weighted_rms"], rel=1e-9)
        assert report_z.a_w.trace.n_samples == z["n_samples"]
        assert report_z.a_w.trace.weighting == z["weighting"] == "Wk"


def test_transmissibility_figure_leaves_out_incoherent_bins(demo_report):
    from tuktuk_tui.bundle.spectra_figures import coherent_transmissibility

    speed = next(s for s in demo_report.spectra.speeds if s.speed_kmh == 20.0)
    f = np.asarray(speed.transmissibility_frequency_hz)
    coh = np.asarray(speed.coherence)
    mag = coherent_transmissibility(speed)
    # 20 km/h: the road gives no input above ~16 Hz, coherence ~0 there: nothing drawn.
    assert np.all(np.isnan(mag[(f > 17) & (f < 30)]))
    keep = coh >= 0.5
    assert keep[(f > 2) & (f < 15)].all()
    np.testing.assert_array_equal(mag[keep], np.asarray(speed.transmissibility)[keep])
