"""The apps people record with: a specimen file per app, written here to its documented layout
from a known signal, read back by name (format, units, gravity, rate) and value by value."""

from __future__ import annotations

import json
import math
from datetime import datetime, timedelta

import numpy as np
import pytest

from analysis.preprocess import G0
from tuktuk_tui.cli import main
from tuktuk_tui.errors import InputError
from tuktuk_tui.recording.importer import load_text
from tuktuk_tui.recording.loader import open_recording

SECONDS = 20.0


def _truth(fs=100.0, seconds=SECONDS):
    """Time and (n, 3) m/s² of a phone lying flat (z up) on a vibrating floor."""
    n = int(seconds * fs)
    t = np.arange(n) / fs
    rng = np.random.default_rng(5)
    x = 0.3 * np.sin(2 * np.pi * 1.7 * t) + 0.05 * rng.normal(size=n)
    y = 0.2 * np.sin(2 * np.pi * 0.9 * t) + 0.05 * rng.normal(size=n)
    z = 0.8 * np.sin(2 * np.pi * 1.2 * t) + 0.4 * np.sin(2 * np.pi * 9.5 * t) + G0
    return t, np.column_stack([x, y, z])


def _clock(start: datetime, s: float, digits: int, sep=":") -> str:
    when = start + timedelta(seconds=s)
    frac = f"{when.microsecond / 1e6:.{digits}f}"[2:]
    return f"{when:%H:%M:%S}{sep}{frac}"


def _write(path, lines, newline="\n"):
    path.write_bytes((newline.join(lines) + newline).encode("utf-8"))
    return path


def _check(rec, fmt, units, fs, acc, tol):
    assert rec.source_format == fmt
    assert rec.units == units and rec.gravity == "included"
    assert rec.rate_hz == pytest.approx(fs, rel=0.01)
    got = rec.channels["accelerometer"]
    assert got.shape == acc.shape
    np.testing.assert_allclose(got, acc, atol=tol)


START = datetime(2026, 3, 1, 14, 39, 29, 264000)


@pytest.mark.parametrize("digits, fs", [(3, 100.0), (4, 200.0)])
def test_physics_toolbox_g_force_meter(tmp_path, digits, fs):
    # The g-force meter: a leading empty line, ';' with a trailing ';', decimal commas, the
    # wall clock with the fraction after a colon (3 digits, or 4 on newer versions), in g.
    t, acc = _truth(fs)
    g = acc / G0
    rows = [f"{_clock(START, ti, digits)};{a:.4f};{b:.4f};{c:.4f};0,0;".replace(".", ",")
            for ti, (a, b, c) in zip(t, g)]
    path = _write(tmp_path / "pt.csv", ["", "time;gFx;gFy;gFz;TgF;"] + rows, "\r\n")
    rec = load_text(path)
    _check(rec, "Physics Toolbox (g-force meter)", "g", fs, acc, 1e-4 * G0)
    assert (rec.separator, rec.decimal) == (";", ",") and "clock" in rec.time_source


def test_physics_toolbox_linear_accelerometer_is_refused_for_want_of_gravity(tmp_path):
    t, acc = _truth()
    lin = acc - [0, 0, G0]
    rows = [f"{_clock(START, ti, 3)};{a:.4f};{b:.4f};{c:.4f};".replace(".", ",")
            for ti, (a, b, c) in zip(t, lin)]
    path = _write(tmp_path / "lin.csv", ["time;ax;ay;az;"] + rows)
    with pytest.raises(InputError, match="Physics Toolbox .linear accelerometer. at 100 Hz: gravity was "
                                         "removed") as err:
        load_text(path)
    assert "g-force meter" in str(err.value)


def _phyphox(path, t, acc, sep, decimal, prefix="Acceleration"):
    names = ["Time (s)"] + [f"{prefix} {a} (m/s^2)" for a in "xyz"] + [
        "Absolute acceleration (m/s^2)"]
    lines = [sep.join(f'"{n}"' for n in names)]
    for ti, (a, b, c) in zip(t, acc):
        row = sep.join(f"{v:.9E}" for v in (ti, a, b, c, math.sqrt(a * a + b * b + c * c)))
        lines.append(row.replace(".", ",") if decimal == "," else row)
    return _write(path, lines)


@pytest.mark.parametrize("sep, decimal", [(",", "."), ("\t", "."), ("\t", ","), (";", ",")])
def test_phyphox_exports(tmp_path, sep, decimal):
    # phyphox's "Acceleration with g", each of its CSV export choices.
    t, acc = _truth(fs=203.0)  # phones run their own rates
    rec = load_text(_phyphox(tmp_path / "Raw Data.csv", t, acc, sep, decimal))
    _check(rec, "phyphox (acceleration with g)", "m/s^2", 203.0, acc, 1e-6)
    assert rec.decimal == decimal


def test_phyphox_linear_acceleration_is_refused(tmp_path):
    t, acc = _truth()
    path = _phyphox(tmp_path / "lin.csv", t, acc - [0, 0, G0], ",", ".", "Linear Acceleration")
    with pytest.raises(InputError, match="phyphox .linear acceleration, without g. at 100 Hz: gravity was "
                                         "removed.*no vertical"):
        load_text(path)


def _sensor_logger(path, t, acc, t0_ns=1707663721334068000):
    lines = ["time,seconds_elapsed,z,y,x"]
    for ti, (a, b, c) in zip(t, acc):
        lines.append(",".join(repr(float(v)) for v in (0.046 + ti, c, b, a)).join(
            [f"{t0_ns + round(ti * 1e9)},", ""]))
    return _write(path, lines)


def test_sensor_logger_file_folder_and_companion(tmp_path):
    t, acc = _truth(fs=59.36)
    folder = tmp_path / "2026-03-01_10-00-00"
    folder.mkdir()
    _sensor_logger(folder / "TotalAcceleration.csv", t, acc)
    t2, acc2 = _truth(fs=100.0)
    _sensor_logger(folder / "Accelerometer.csv", t2, acc2 - [0, 0, G0])
    (folder / "Metadata.csv").write_text("version,device name,recording time,platform\n"
                                         "3,Pixel,2026-03-01_10-00-00,android")
    rec = load_text(folder / "TotalAcceleration.csv")
    # The columns come z, y, x: read by name, never by position.
    _check(rec, "Sensor Logger", "m/s^2", 59.36, acc, 1e-12)
    assert rec.columns["accelerometer"] == ["x", "y", "z"]
    for path in (folder, folder / "Accelerometer.csv"):
        rec = load_text(path)
        _check(rec, "Sensor Logger", "m/s^2", 59.36, acc, 1e-12)
        assert rec.path.endswith("TotalAcceleration.csv")
    assert any("gravity removed" in n and "TotalAcceleration.csv" in n
               for n in load_text(folder / "Accelerometer.csv").notes)
    (folder / "TotalAcceleration.csv").unlink()
    with pytest.raises(InputError, match="Sensor Logger at 100 Hz: gravity was removed"):
        load_text(folder)
    # The epoch-ns column alone gives the same time axis as seconds_elapsed.
    alone = _write(tmp_path / "ns.csv", ["time,x,y,z"] + [
        f"{1707663721334068000 + round(ti * 1e9)}," + ",".join(repr(float(v)) for v in (a, b, c))
        for ti, (a, b, c) in zip(t, acc)])
    rec = load_text(alone)
    assert "ns since the epoch" in rec.time_source
    np.testing.assert_allclose(rec.t, t, atol=1e-6)


def test_sensorlog_ios_82_columns(tmp_path):
    # SensorLog writes 82 columns; text, empty and null cells sit in columns not used; its
    # accelerometer is in G with Core Motion's sign (z = -1 G face up).
    t, acc = _truth(fs=30.0)
    names = ["loggingTime(txt)", "loggingSample(N)", "locationTimestamp_since1970(s)",
             "locationLatitude(WGS84)", "locationLongitude(WGS84)", "locationSpeed(m/s)",
             "locationHeadingX(µT)", "locationHeadingY(µT)", "locationHeadingZ(µT)",
             "accelerometerTimestamp_sinceReboot(s)", "accelerometerAccelerationX(G)",
             "accelerometerAccelerationY(G)", "accelerometerAccelerationZ(G)",
             "motionUserAccelerationX(G)", "motionUserAccelerationY(G)",
             "motionUserAccelerationZ(G)", "motionGravityX(G)", "motionGravityY(G)",
             "motionGravityZ(G)", "IP_en0(txt)", "activity(txt)"]
    names += [f"extra{i}(N)" for i in range(82 - len(names))]
    lines = [",".join(names)]
    for i, (ti, (a, b, c)) in enumerate(zip(t, -acc / G0)):
        stamp = (START + timedelta(seconds=ti)).isoformat(timespec="milliseconds") + "-04:00"
        row = [stamp, str(i + 1), "1745158931.99985", "40.3164", "-74.7584", "0.02",
               "12.5", "-3.1", "40.2", f"{112249.5 + ti:.5f}", f"{a:.6f}", f"{b:.6f}",
               f"{c:.6f}", "0.01", "0.02", "0.03", "0", "0", "-1", "" if i < 5 else "10.0.0.2",
               "unknown"] + ["null" if i % 7 == 0 else "-1"] * (82 - 21)
        lines.append(",".join(row))
    rec = load_text(_write(tmp_path / "2026-03-01_my_iOS_device.csv", lines))
    _check(rec, "SensorLog (iOS)", "g", 30.0, acc, 1e-6 * G0)
    assert rec.channels["accelerometer"][:, 2].mean() == pytest.approx(G0, rel=1e-3)  # z up


def _androsensor_rows(t, acc, sep):
    """Rows of an AndroSensor recording: GPS cells (one blank), the satellites as text, the ms
    since the start, the date with a colon before the milliseconds, then the accelerometer."""
    rows = []
    for i, (ti, (a, b, c)) in enumerate(zip(t, acc)):
        when = START + timedelta(seconds=ti)
        stamp = f"{when:%Y-%m-%d %H:%M:%S}:{when.microsecond // 1000:03d}"
        rows.append(sep.join(["52.1875", "-1.9012", "12.5", "" if i % 3 else "120.5", "18 / 19",
                              f"{ti * 1000 + 5:.0f}", stamp, f"{a:.4f}", f"{b:.4f}", f"{c:.4f}",
                              "0.0123", "0.0457", "9.8066"]))
    return rows


def test_androsensor_newer_export(tmp_path):
    """AndroSensor's newer layout, as in the IO-VNBD phone recordings: ", " separated, a header
    of ``GPS LATITUDE (degrees), ... GPS SATELLITES IN RANGE, TIME SINCE START (ms), DATE
    (YYYY-MO-DD HH-MI-SS_SSS), ACCELEROMETER X (m/s²) , ... GRAVITY Z (m/s²)`` with leading and
    trailing spaces in the names, Windows-1252 ``²``, satellites as text (``18 / 19``), blank
    GPS cells, the date as ``2019-09-07 09:13:29:506``; time from the ms column, m/s² with
    gravity."""
    t, acc = _truth(fs=50.0)
    names = ["GPS LATITUDE (degrees)", " GPS LONGITUDE (degrees)", " GPS SPEED (Kmh)",
             " GPS ORIENTATION (°)", "GPS SATELLITES IN RANGE", " TIME SINCE START (ms)",
             " DATE (YYYY-MO-DD HH-MI-SS_SSS)", " ACCELEROMETER X (m/s²) ",
             " ACCELEROMETER Y (m/s²)", " ACCELEROMETER Z (m/s²)", " GRAVITY X (m/s²)",
             " GRAVITY Y (m/s²)", " GRAVITY Z (m/s²)"]
    lines = [",".join(names)] + _androsensor_rows(t, acc, ", ")
    path = tmp_path / "S-M.csv"
    path.write_bytes(("\r\n".join(lines) + "\r\n").encode("cp1252"))
    rec = load_text(path)
    _check(rec, "AndroSensor", "m/s^2", 50.0, acc, 1e-4)
    assert "TIME SINCE START (ms)" in rec.time_source


def test_androsensor_older_export(tmp_path):
    """AndroSensor's older layout, as read by scripts of real 2015 and 2018 recordings: ";"
    separated, one line before the header (those scripts skip it; its content is not known
    here, so the specimen has a title line), the accelerometer first (``ACCELEROMETER X
    (m/s²);...``), then ``Time since start in ms ;YYYY-MO-DD HH-MI-SS_SSS`` at the end, the
    date written ``2018-04-04 20:50:12:345``; decimal points."""
    t, acc = _truth(fs=50.0)
    names = ["ACCELEROMETER X (m/s²)", "ACCELEROMETER Y (m/s²)", "ACCELEROMETER Z (m/s²)",
             "LOCATION Latitude : ", "LOCATION Longitude : ", "LOCATION Speed ( Kmh)",
             "LOCATION ORIENTATION (°)", "Satellites in range", "Time since start in ms ",
             "YYYY-MO-DD HH-MI-SS_SSS"]
    lines = ["AndroSensor recording", ";".join(names)]
    for row in _androsensor_rows(t, acc, ";"):
        cells = row.split(";")
        lines.append(";".join(cells[7:10] + cells[0:5] + cells[5:7]))
    rec = load_text(_write(tmp_path / "Sensor_record_20180404_213936_AndroSensor.csv", lines))
    _check(rec, "AndroSensor", "m/s^2", 50.0, acc, 1e-4)


def test_arduino_serial_monitor_with_timestamps(tmp_path):
    # Copied from the IDE's serial monitor with "Show timestamp": the host's arrival time.
    t, acc = _truth(fs=100.0)
    lines = ["14:39:29.100 -> MPU-6050 ready", "14:39:29.150 -> ax,ay,az"]
    lines += [f"{_clock(START, ti, 3, '.')} -> {a:.4f},{b:.4f},{c:.4f}"
              for ti, (a, b, c) in zip(t, acc)]
    rec = load_text(_write(tmp_path / "serial.txt", lines))
    _check(rec, "Arduino serial monitor", "m/s^2", 100.0, acc, 1e-4)
    assert "clock" in rec.time_source


def _serial_studio(path, header, rows):
    # Serial Studio writes UTF-8 with a byte-order mark and "\n" line ends.
    path.write_bytes(b"\xef\xbb\xbf" + ("\n".join([header] + rows) + "\n").encode("utf-8"))
    return path


def test_arduino_serial_monitor_lines_received_in_batches_are_refused(tmp_path, capsys):
    """The serial monitor's timestamp is the host's receive time as well: lines that came in
    one USB transfer share it, and are refused the same way as Serial Studio's."""
    t, acc = _truth(fs=100.0)
    rx = np.floor(t / 0.016) * 0.016 + 0.016
    lines = [f"{_clock(START, ti, 3, '.')} -> {a:.4f},{b:.4f},{c:.4f}"
             for ti, (a, b, c) in zip(rx, acc)]
    path = _write(tmp_path / "serial.txt", lines)
    assert main(["analyze", str(path)]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "is the host's receive time" in err[0], err


def test_serial_studio_1x_export(tmp_path):
    """Serial Studio 1.x: ``RX Date/Time,(Group) Dataset [units],...``, the host's receive time
    as ``yyyy/MM/dd/ HH:mm:ss::zzz`` (a slash after the day, milliseconds after ``::``), the
    values as the device sent them; the units in the brackets (here g)."""
    t, acc = _truth(fs=100.0)
    rows = []
    for ti, (a, b, c) in zip(t, acc / G0):
        when = START + timedelta(seconds=ti)
        rows.append(f"{when:%Y/%m/%d/ %H:%M:%S}::{when.microsecond // 1000:03d},"
                    f"{a:.6f},{b:.6f},{c:.6f},1.5,-0.25")
    header = ("RX Date/Time,(MPU6050) Accel X [g],(MPU6050) Accel Y [g],(MPU6050) Accel Z [g],"
              "(MPU6050) Gyro X [°/s],(MPU6050) Temperature [°C]")
    rec = load_text(_serial_studio(tmp_path / "14-39-29.csv", header, rows))
    _check(rec, "Serial Studio", "g", 100.0, acc, 1e-5 * G0)
    assert rec.units_source == "Serial Studio writes g"
    assert rec.columns["accelerometer"][0] == "(MPU6050) Accel X [g]"


def test_serial_studio_2x_export(tmp_path):
    """Serial Studio 2.x/3.x: ``RX Date/Time,Group/Dataset,...`` (no units in the names), the
    receive time as ``yyyy/MM/dd HH:mm:ss::zzz``; units decided from gravity."""
    t, acc = _truth(fs=100.0)
    rows = []
    for ti, (a, b, c) in zip(t, acc):
        when = START + timedelta(seconds=ti)
        rows.append(f"{when:%Y/%m/%d %H:%M:%S}::{when.microsecond // 1000:03d},0.1,0.2,0.3,"
                    f"{a:.5f},{b:.5f},{c:.5f}")
    names = ["RX Date/Time", "Gyroscope/Gyro X", "Gyroscope/Gyro Y", "Gyroscope/Gyro Z",
             "Accelerometer/Accelerometer X", "Accelerometer/Accelerometer Y",
             "Accelerometer/Accelerometer Z"]
    rec = load_text(_serial_studio(tmp_path / "2026_Mar_01 14_39_29.csv", ",".join(names), rows))
    _check(rec, "Serial Studio", "m/s^2", 100.0, acc, 1e-5)
    assert rec.columns["accelerometer"] == names[4:]


def _batched_receive_times(tmp_path, t, acc):
    # 100 Hz frames handed to the host every 16 ms: each batch shares one receive time.
    rx = np.floor(t / 0.016) * 0.016 + 0.016
    rows = []
    for ti, (a, b, c) in zip(rx, acc):
        when = START + timedelta(seconds=float(ti))
        rows.append(f"{when:%Y/%m/%d %H:%M:%S}::{when.microsecond // 1000:03d},"
                    f"{a:.5f},{b:.5f},{c:.5f}")
    header = "RX Date/Time,Accelerometer/X,Accelerometer/Y,Accelerometer/Z"
    return _serial_studio(tmp_path / "batched.csv", header, rows)


def test_serial_studio_receive_times_in_batches_are_refused(tmp_path, capsys):
    """RX Date/Time is when the host received a frame: frames that arrived together share it,
    so it is not the sample time (read as such, a 100 Hz stream became 62.5 Hz): one line,
    exit 2, asking for the device's rate."""
    t, acc = _truth(fs=100.0)
    path = _batched_receive_times(tmp_path, t, acc)
    assert main(["analyze", str(path)]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "'RX Date/Time' is the host's receive time" in err[0], err
    assert "--fs" in err[0]


def test_serial_studio_elapsed_receive_times_in_batches_are_refused(tmp_path, capsys):
    """The current export stamps each frame on receipt too, a nanosecond or a few µs after
    the one before when they came together: the same batches, refused the same way."""
    t, acc = _truth(fs=100.0)
    rx = np.floor(t / 0.016) * 0.016 + 0.016  # the batch's receive time
    rx = rx + 2e-6 * (np.arange(t.size) - np.searchsorted(rx, rx))  # 2 µs apart inside it
    rows = [f"{ti:.9f},{a:.10g},{b:.10g},{c:.10g}" for ti, (a, b, c) in zip(rx, acc)]
    header = "Elapsed (s),Accelerometer/X,Accelerometer/Y,Accelerometer/Z"
    path = _serial_studio(tmp_path / "elapsed_batched.csv", header, rows)
    assert main(["analyze", str(path)]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "'Elapsed (s)' is the host's receive time" in err[0], err


def test_serial_studio_receive_times_in_batches_with_the_rate_given(tmp_path):
    """With --fs the rows are taken as uniform at the device's rate, nothing resampled."""
    t, acc = _truth(fs=100.0)
    rec = load_text(_batched_receive_times(tmp_path, t, acc), fs=100.0)
    assert rec.t is None and rec.fs == 100.0 and "come in batches" in rec.time_source
    assert not any("resampled" in n for n in rec.notes), rec.notes
    np.testing.assert_allclose(rec.channels["accelerometer"], acc, atol=1e-5)


def test_serial_studio_elapsed_sparse_export(tmp_path):
    """Serial Studio's current export: ``Elapsed (s),Group/Dataset,...`` with the seconds from
    the first frame (9 decimals), values to 10 significant digits, and sparse rows: a dataset
    not sampled at an instant is an empty cell (here a battery voltage between the frames)."""
    t, acc = _truth(fs=100.0)
    rows = []
    for i, (ti, (a, b, c)) in enumerate(zip(t, acc)):
        rows.append(f"{ti:.9f},{a:.10g},{b:.10g},{c:.10g},")
        if i % 25 == 0:
            rows.append(f"{ti + 0.004:.9f},,,,3.71")
    header = "Elapsed (s),Accelerometer/X,Accelerometer/Y,Accelerometer/Z,Battery/Voltage"
    rec = load_text(_serial_studio(tmp_path / "2026-03-01_14-39-29.csv", header, rows))
    _check(rec, "Serial Studio", "m/s^2", 100.0, acc, 1e-9)
    assert any("80 rows without acceleration" in n for n in rec.notes), rec.notes


def test_serial_studio_row_with_some_axes_empty_is_refused(tmp_path, capsys):
    """A sparse row with only some axes filled cannot be evaluated: one line, exit 2."""
    t, acc = _truth(fs=100.0)
    rows = [f"{ti:.9f},{a:.10g},{b:.10g},{c:.10g}" for ti, (a, b, c) in zip(t, acc)]
    rows[40] = f"{t[40]:.9f},{acc[40, 0]:.10g},,"
    header = "Elapsed (s),Accelerometer/X,Accelerometer/Y,Accelerometer/Z"
    path = _serial_studio(tmp_path / "partial.csv", header, rows)
    assert main(["analyze", str(path)]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "empty or NaN acceleration" in err[0], err


def _endaq_lines(t, acc_g, time_scale):
    """idelib's CSV writer: quoted names, ", " between cells, "%.6f" everywhere."""
    return ['"Time", "X (40g)", "Y (40g)", "Z (40g)"'] + [
        f"{ti * time_scale:.6f}, {a:.6f}, {b:.6f}, {c:.6f}" for ti, (a, b, c) in zip(t, acc_g)]


def test_endaq_export_time_in_microseconds(tmp_path):
    """idelib's CSV export with headers (``ide2csv``): ``"Time", "X (40g)", "Y (40g)", "Z
    (40g)"``, ", " separated, ``Time`` in µs from the recording's start (idelib's native time
    unit; no unit in the name), acceleration in g, the range in the names."""
    t, acc = _truth(fs=200.0)
    rec = load_text(_write(tmp_path / "SSX70065_Ch80.csv", _endaq_lines(t, acc / G0, 1e6)))
    _check(rec, "enDAQ CSV", "g", 200.0, acc, 1e-6 * G0)
    assert "in µs" in rec.time_source
    assert rec.full_scale == pytest.approx(40 * G0)


def test_endaq_export_time_in_seconds(tmp_path):
    """The same layout with ``Time`` in s, enDAQ Lab's default time format."""
    t, acc = _truth(fs=200.0)
    rec = load_text(_write(tmp_path / "enDAQ_S3_0001_Ch80.csv", _endaq_lines(t, acc / G0, 1.0)))
    _check(rec, "enDAQ CSV", "g", 200.0, acc, 1e-6 * G0)
    assert "in s" in rec.time_source


def test_endaq_ide2csv_export_without_header(tmp_path):
    """``ide2csv`` without headers: ``<recording>_Ch80.csv``, rows ``time, X, Y, Z`` with ", "
    between cells and "%.6f", time in µs from the start; at 4 kHz the step (250 µs) would be
    taken for ms by a file without a name to say otherwise."""
    t, acc = _truth(fs=4000.0, seconds=5.0)
    lines = _endaq_lines(t, acc / G0, 1e6)[1:]
    rec = load_text(_write(tmp_path / "SSX70065_Ch80.csv", lines))
    _check(rec, "enDAQ CSV (ide2csv, no header)", "g", 4000.0, acc, 1e-6 * G0)
    assert "in µs" in rec.time_source


def test_endaq_export_with_the_mean_removed_is_refused(tmp_path, capsys):
    """An export with mean removal has no gravity, so no vertical: one line, exit 2."""
    t, acc = _truth(fs=200.0)
    lines = _endaq_lines(t, (acc - acc.mean(axis=0)) / G0, 1e6)
    path = _write(tmp_path / "mean_removed_Ch80.csv", lines)
    assert main(["analyze", str(path)]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "mean was removed" in err[0], err


def test_analyze_names_format_units_gravity_and_rate(tmp_path, capsys):
    t, acc = _truth(fs=203.0)
    path = _phyphox(tmp_path / "Raw Data.csv", t, acc, "\t", ",")
    assert main(["analyze", str(path)]) == 0
    line = next(ln for ln in capsys.readouterr().out.splitlines() if "input:" in ln)
    for text in ("phyphox (acceleration with g)", "units m/s^2", "gravity included",
                 "file rate 203 Hz"):
        assert text in line, line
    assert main(["analyze", str(path), "--json"]) == 0
    doc = json.loads(capsys.readouterr().out)["input"]
    assert doc["format"] == "phyphox (acceleration with g)" and doc["gravity"] == "included"
    assert doc["file_rate_hz"] == pytest.approx(203.0)
    rec = open_recording(path)
    assert rec.fs == pytest.approx(203.0)


def test_wrong_units_given_are_not_taken_for_a_file_without_gravity(tmp_path):
    t, acc = _truth()
    lines = ["t,x,y,z"] + [f"{ti:.3f},{a:.6f},{b:.6f},{c:.6f}" for ti, (a, b, c) in zip(t, acc / G0)]
    path = _write(tmp_path / "in_g.csv", lines)
    with pytest.raises(InputError, match="units m/s\\^2 \\(--units\\).*not about 1 g") as err:
        load_text(path, units="m/s^2")
    assert "removed by the app" not in str(err.value)
    assert load_text(path).units == "g"
