"""Real recordings from other people's phones and loggers, each read as its SOURCE.md describes
(rate, duration, units, gravity, z up, holds, clipping). The recordings are not part of this
repository: each test skips when ../shared/realdata is absent."""

from __future__ import annotations

import json

import numpy as np
import pytest

from analysis.preprocess import G0
from tuktuk_tui.cli import main
from tuktuk_tui.recording.loader import open_recording

pytestmark = pytest.mark.realdata


def _folder(realdata_dir, name):
    path = realdata_dir / name
    if not path.is_dir():
        pytest.skip(f"{name} is absent from the real recordings")
    return path


def _vertical_share(vector):
    """cos of the angle between the measured gravity and the device's z axis."""
    v = np.asarray(vector, float)
    return v[2] / np.linalg.norm(v)


def test_bike_phone_physics_toolbox(realdata_dir):
    rec = open_recording(_folder(realdata_dir, "bike-phone") / "citytrack2.csv")
    src, prep = rec.source, rec.prepared
    assert src.source_format == "Physics Toolbox (g-force meter)"
    assert (src.units, src.gravity, src.separator, src.decimal) == ("g", "included", ";", ",")
    assert src.metadata["rows"] == 34076                       # 34 076 rows
    assert src.t[-1] - src.t[0] == pytest.approx(296.7, abs=0.05)  # over 296.7 s
    assert src.rate_hz == pytest.approx(100.0, rel=0.01)       # median dt 10 ms
    assert prep.held.nominal_rate_hz == pytest.approx(114.8, abs=0.1)  # mean 114.8 Hz
    assert prep.held.fraction == pytest.approx(0.133, abs=0.001)  # 13.3 % repeat the previous
    assert prep.jitter.irregular
    g = prep.gravity["accelerometer"]
    assert g.gravity_magnitude / G0 == pytest.approx(1.00, abs=0.01)  # z up, +1.00 g
    assert g.tilt_deg == pytest.approx(1.2, abs=0.2)
    assert not prep.clipping["accelerometer"].clipped[2]         # peaks +4.06 g, no clipping
    assert src.channels["accelerometer"][:, 2].max() / G0 == pytest.approx(4.06, abs=0.01)


def test_bus_phone_hold_clipping_and_low_scale(realdata_dir, capsys):
    path = _folder(realdata_dir, "bus-phone") / "08_L31_SOR_NB18.csv"
    rec = open_recording(path)
    src, prep = rec.source, rec.prepared
    assert (src.units, src.gravity, src.header) == ("m/s^2", "included", False)
    assert "dt column" in src.time_source
    assert src.rate_hz == pytest.approx(200.0)                 # nominally 5 ms = 200 Hz
    assert src.t[-1] - src.t[0] == pytest.approx(565.0, abs=0.05)  # 565.0 s in all, no gaps
    assert prep.jitter.n_gaps == 0
    assert prep.held.fraction == pytest.approx(0.744, abs=0.001)  # 74.4 % sample and hold
    assert prep.held.true_rate_hz == pytest.approx(51, abs=0.5)  # updates about every 20 ms
    assert prep.fs == pytest.approx(51.0)
    g = prep.gravity["accelerometer"]
    assert _vertical_share(g.gravity_vector) > 0.99            # z points up
    # The scale is low: mean |a| 9.59 m/s² (0.975-0.978 g) where a calibrated sensor gives 1 g.
    assert g.gravity_magnitude == pytest.approx(9.59, abs=0.01)
    assert 0.97 < g.gravity_magnitude / G0 < 0.98
    clip = prep.clipping["accelerometer"]
    assert clip.maximum[2] == pytest.approx(19.447) and clip.near_range_g[2] == 2.0
    assert main(["analyze", str(path), "--json"]) == 0
    warnings = " ".join(json.loads(capsys.readouterr().out)["warnings"])
    assert "74.4 % of rows repeat the previous row exactly (sample and hold)" in warnings
    assert "possible clipping: the peak 19.447 m/s² is just under a ±2 g range" in warnings


def test_bus_phone_low_scale_is_a_calibration_warning_with_the_factor(realdata_dir, capsys):
    path = _folder(realdata_dir, "bus-phone") / "08_L31_SOR_NB18.csv"
    assert main(["analyze", str(path)]) == 0
    out = capsys.readouterr().out
    # |g| = 9.591 m/s² is 2.2 % below 1 g (more than the 2 % tolerance): a WARNING line that
    # gives the gain error and the factor 9.80665 / 9.591 that --calibrate-gravity applies.
    (line,) = [w for w in out.splitlines() if "static gravity" in w]
    assert line.startswith("  WARNING: accelerometer: static gravity 9.591 m/s² is -2.2 % from "
                           "1 g (9.80665 m/s²)")
    assert "a_w, a_v, VDV and peaks are 2.2 % low" in line
    assert line.endswith("--calibrate-gravity scales it by 1.0225")
    assert main(["analyze", str(path), "--calibrate-gravity"]) == 0
    out = capsys.readouterr().out
    assert "static gravity 9.591 m/s² is" not in out
    assert ("accelerometer: scaled by 1.0225 so that its static gravity 9.591 m/s² (0.978 g) "
            "is 1 g") in out


def test_sensorlogger_car_reads_the_file_with_gravity(realdata_dir):
    folder = _folder(realdata_dir, "sensorlogger-car")
    for path in (folder, folder / "Accelerometer.csv", folder / "TotalAcceleration.csv"):
        rec = open_recording(path)
        src, prep = rec.source, rec.prepared
        assert src.source_format == "Sensor Logger" and src.path.endswith("TotalAcceleration.csv")
        assert (src.units, src.gravity) == ("m/s^2", "included")
        assert src.metadata["rows"] == 12048                   # 12048 samples
        assert src.t[-1] - src.t[0] == pytest.approx(202.95, abs=0.01)  # 202.95 s
        assert src.rate_hz == pytest.approx(59.36, abs=0.01)   # median dt 16.846 ms
        assert prep.fs == pytest.approx(59.36, abs=0.01) and not prep.resampled
        # Mean (z, y, x) = (4.10, 8.71, -0.19) m/s²: columns read by name, not by position.
        g = prep.gravity["accelerometer"].gravity_vector
        np.testing.assert_allclose(g, [-0.19, 8.71, 4.10], atol=0.01)
    notes = open_recording(folder / "Accelerometer.csv").source.notes
    assert any("Accelerometer.csv has gravity removed" in n for n in notes)


def test_sensorlogger_metro_without_gravity_is_refused_in_one_line(realdata_dir, capsys):
    folder = _folder(realdata_dir, "sensorlogger-metro")
    for path in (folder, folder / "Accelerometer.csv"):
        assert main(["analyze", str(path)]) == 2
        cap = capsys.readouterr()
        lines = cap.err.strip().splitlines()
        assert cap.out == "" and len(lines) == 1, cap.err
        # 51.16 Hz, gravity removed: nothing to find the vertical from, and no companion.
        assert "Sensor Logger at 51.16 Hz: gravity was removed by the app" in lines[0]
        assert "no vertical to project on" in lines[0]


def test_sensorlog_ios_ride(realdata_dir):
    folder = _folder(realdata_dir, "sensorlog-ios-ride")
    rec = open_recording(folder / "2025-04-20_10_22_12_my_iOS_device_SAMPLE.csv")
    src, prep = rec.source, rec.prepared
    assert src.source_format == "SensorLog (iOS)" and len(src.metadata["columns"]) == 82
    assert (src.units, src.gravity) == ("g", "included")
    assert src.metadata["rows"] == 999
    assert src.t[-1] - src.t[0] == pytest.approx(32.4, abs=0.05)  # 32.4 s
    assert src.rate_hz == pytest.approx(29.6, abs=0.05)        # median dt 33.81 ms
    assert prep.held.nominal_rate_hz == pytest.approx(30.8, abs=0.05)  # mean rate 30.8 Hz
    assert prep.jitter.irregular and prep.held.fraction == 0.0  # no repeats
    # First row: 0.13498, -0.30067, -0.82451 G, in Core Motion's sign (turned to specific force).
    np.testing.assert_allclose(src.channels["accelerometer"][0] / G0,
                               [-0.13498, 0.30067, 0.82451], atol=1e-5)
    mags = np.linalg.norm(src.channels["accelerometer"], axis=1) / G0
    assert mags.mean() == pytest.approx(1.02, abs=0.01)        # mean |a| 1.02 g
