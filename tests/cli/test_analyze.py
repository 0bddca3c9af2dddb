"""`tuktuk analyze` and the importer: foreign text formats, tuktuk sessions, bad input (one line,
exit 2), and both real recordings in ../shared/realdata (skipped when absent)."""

from __future__ import annotations

import json
import math
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from analysis.evaluation import evaluate_record
from analysis.preparation import prepare
from analysis.preprocess import G0
from tuktuk_tui.cli import main
from tuktuk_tui.errors import InputError
from tuktuk_tui.recording.importer import load_text
from tuktuk_tui.recording.loader import open_recording

FS = 100.0
SECONDS = 40.0


def _signal(n=int(SECONDS * FS), fs=FS):
    t = np.arange(n) / fs
    rng = np.random.default_rng(11)
    z = 0.8 * np.sin(2 * np.pi * 1.2 * t) + 0.4 * np.sin(2 * np.pi * 9.5 * t) + 0.05 * rng.normal(size=n)
    x = 0.3 * np.sin(2 * np.pi * 1.7 * t) + 0.05 * rng.normal(size=n)
    y = 0.2 * np.sin(2 * np.pi * 0.9 * t) + 0.05 * rng.normal(size=n)
    return t, np.column_stack([x, y, z + G0])


def _reference_aw():
    t, acc = _signal()
    p = prepare({"a": acc}, fs=FS)
    return evaluate_record(p.channels, FS).evaluation.iso


def _run(argv, capsys):
    code = main(["analyze", *argv])
    cap = capsys.readouterr()
    return code, cap.out, cap.err


def _write(path: Path, lines, newline="\n"):
    path.write_bytes(newline.join(lines).encode() + newline.encode())
    return path


def _clock(s):
    h, rem = divmod(s + 14 * 3600 + 39 * 60, 3600)
    m, sec = divmod(rem, 60)
    return f"{int(h):02d}:{int(m):02d}:{int(sec):02d}:{int(round((sec % 1) * 1000)) % 1000:03d}"


def _formats(tmp_path):
    t, acc = _signal()
    g = acc / G0
    counts = np.round(acc / G0 * 16384).astype(int)
    yield "csv_seconds", _write(tmp_path / "a.csv", ["t,ax,ay,az"] + [
        f"{ti:.4f},{a:.5f},{b:.5f},{c:.5f}" for ti, (a, b, c) in zip(t, acc)]), []
    yield "physics_toolbox", _write(tmp_path / "b.csv", ["", "time;gFx;gFy;gFz;Speed (m/s);"] + [
        f"{_clock(ti)};{a:.5f};{b:.5f};{c:.5f};3,2;".replace(".", ",")
        for ti, (a, b, c) in zip(t, g)], newline="\r\n"), []
    yield "tab_ms_counts", _write(tmp_path / "c.txt", ["time (ms)\tx\ty\tz"] + [
        f"{ti * 1000:.0f}\t{a}\t{b}\t{c}" for ti, (a, b, c) in zip(t, counts)]), ["--range-g", "2"]
    yield "space_no_header_fs", _write(tmp_path / "d.txt", [
        f"{a:.5f} {b:.5f} {c:.5f}" for a, b, c in acc]), ["--fs", "100"]
    yield "space_dt_ms", _write(tmp_path / "e.txt", [
        f"{a:.5f} {b:.5f} {c:.5f} {0 if i == 0 else 10}" for i, (a, b, c) in enumerate(acc)],
        newline="\r\n"), []
    yield "semicolon_decimal_comma_no_header", _write(tmp_path / "f.csv", [
        f"{ti:.3f};{a:.5f};{b:.5f};{c:.5f}".replace(".", ",") for ti, (a, b, c) in zip(t, acc)]), []
    yield "phyphox_quoted_header", _write(tmp_path / "g.csv", [
        '"Time (s)","Acceleration x (m/s^2)","Acceleration y (m/s^2)","Acceleration z (m/s^2)",'
        '"Absolute acceleration (m/s^2)"'] + [
        f"{ti:.6E},{a:.6E},{b:.6E},{c:.6E},{math.sqrt(a * a + b * b + c * c):.6E}"
        for ti, (a, b, c) in zip(t, acc)]), []
    yield "epoch_milliseconds", _write(tmp_path / "h.csv", ["timestamp,x,y,z"] + [
        f"{1.7e12 + 1000 * ti:.0f},{a:.5f},{b:.5f},{c:.5f}" for ti, (a, b, c) in zip(t, acc)]), []


def test_every_text_format_gives_the_same_numbers(tmp_path, capsys):
    ref = _reference_aw()
    seen = set()
    for name, path, extra in _formats(tmp_path):
        code, out, err = _run([str(path), "--json", *extra], capsys)
        assert code == 0, (name, err)
        doc = json.loads(out)
        seen.add(name)
        z = doc["sensors"]["accelerometer"]["iso"]["axes"][2]
        assert z["weighting"] == "Wk"
        assert z["weighted_rms"] == pytest.approx(ref.axis("z").weighted_rms, rel=0.01), name
        assert doc["preprocessing"]["fs_hz"] == pytest.approx(FS), name
        peaks = doc["sensors"]["accelerometer"]["peaks"]
        assert peaks["sprung"]["frequency_hz"] == pytest.approx(1.2, abs=0.1), name
        assert peaks["unsprung"]["frequency_hz"] == pytest.approx(9.5, abs=0.15), name
        assert doc["settings"]["filter_method"] == "fft"
    assert len(seen) == 8
    # The readers' decisions are reported.
    r = load_text(tmp_path / "b.csv")
    assert (r.separator, r.decimal, r.header, r.units) == (";", ",", True, "g")
    assert "clock" in r.time_source
    r = load_text(tmp_path / "c.txt", range_g=2.0)
    assert r.units == "counts" and "ms" in r.time_source and r.full_scale == pytest.approx(2 * G0)
    r = load_text(tmp_path / "e.txt")
    assert "dt column" in r.time_source and r.header is False


def test_units_are_checked_against_gravity(tmp_path, capsys):
    path = next(p for n, p, _ in _formats(tmp_path) if n == "csv_seconds")
    code, out, err = _run([str(path), "--units", "g"], capsys)
    assert code == 2 and out == ""
    assert len(err.strip().splitlines()) == 1 and "not about 1 g" in err


def test_table_output_is_readable(tmp_path, capsys):
    path = next(p for n, p, _ in _formats(tmp_path) if n == "csv_seconds")
    code, out, err = _run([str(path), "--start", "5", "--end", "35"], capsys)
    assert code == 0 and err == ""
    for text in ("a_w (m/s²)", "MTVV", "VDV", "crest factor", "a_v comfort", "A(8)",
                 "EU 2002/44/EC", "MSDV", "body (sprung)", "seat 5-20 Hz maximum", "4-8 Hz",
                 "trimmed to 5-35 s"):
        assert text in out, text
    # One sensor: its 5-20 Hz maximum is not the wheel mode, and is never called so.
    assert "unsprung" not in out and "wheel mode: not measured" in out
    assert "record: 30.0 s" in out


def _make_session(root: Path, seconds=60.0, fs=250.0):
    from tuktuk_tui.device.decoder import SampleBlock
    from tuktuk_tui.recording.session import Session

    n = int(seconds * fs)
    t = np.arange(n) / fs
    rng = np.random.default_rng(2)
    road = rng.normal(size=n)
    from scipy import signal as sg

    diff_z = sg.lfilter(*sg.iirpeak(10.0, 3, fs=fs), road) * 3.0
    seat_z = sg.lfilter(*sg.butter(2, 2.0, fs=fs), diff_z) + 0.02 * rng.normal(size=n)
    seat = np.column_stack([0.05 * rng.normal(size=n), 0.05 * rng.normal(size=n), seat_z + G0])
    diff = np.column_stack([0.1 * rng.normal(size=n), 0.1 * rng.normal(size=n), diff_z + G0])
    s = Session.create(root, "cli-test", created="2026-01-05T10:00:00Z",
                       device={"rate_hz": 250, "range_g": 4})
    block = SampleBlock(np.arange(n, dtype=np.int64), t + 3.0, seat, diff,
                        np.full(n, 0x03, np.uint8))
    s.write_samples(block)
    s.start_lap(20, 1, t=10.0)
    s.mark_segment("straight", 10.0)
    s.end_lap(40.0)
    s.close()
    return s.path


def test_two_sensor_session_with_lap(tmp_path, capsys):
    path = _make_session(tmp_path)
    code, out, err = _run([str(path), "--json"], capsys)
    assert code == 0, err
    doc = json.loads(out)
    assert doc["input"]["format"] == "tuktuk-session"
    assert set(doc["sensors"]) == {"seat", "diff"} and doc["evaluation_sensor"] == "seat"
    assert doc["input"]["full_scale_m_s2"] == pytest.approx(4 * G0)
    tr = doc["transmissibility"]
    # Seat = 2 Hz low-pass of diff: |H| ≈ 1 near 1 Hz, small at the 10 Hz wheel peak.
    assert tr["at_unsprung"]["magnitude"] < 0.2 and tr["at_unsprung"]["coherence"] > 0.8
    assert tr["at_unsprung"]["frequency_hz"] == pytest.approx(10.0, abs=0.5)
    # a broad (Q = 3) peak estimated from 11 averages: ± 0.6 Hz
    assert doc["sensors"]["diff"]["peaks"]["unsprung"]["frequency_hz"] == pytest.approx(10.0, abs=0.6)
    code, out, err = _run([str(path), "--json", "--lap", "1"], capsys)
    assert code == 0, err
    doc = json.loads(out)
    assert doc["preprocessing"]["n_samples"] == pytest.approx(30 * 250, abs=2)
    code, out, _ = _run([str(path)], capsys)
    assert "transmissibility seat z / diff z" in out and "for comparison" in out
    assert "laps (seat" in out
    code, out, _ = _run([str(path), "--json"], capsys)
    laps = json.loads(out)["laps"]
    assert len(laps) == 1 and laps[0]["speed_kmh"] == 20 and laps[0]["n_samples"] == 30 * 250
    # The lap row is the same evaluation as analysing the lap alone.
    code, out, _ = _run([str(path), "--json", "--lap", "1"], capsys)
    alone = json.loads(out)["sensors"]["seat"]["iso"]["axes"][2]["weighted_rms"]
    assert laps[0]["a_w_z"] == alone


def _short_id(v):
    return v if isinstance(v, str) and len(v) < 30 else "-"


@pytest.mark.parametrize(
    "name, content, extra, message",
    [
        ("missing", None, [], "no such file"),
        ("empty.csv", b"", [], "empty"),
        ("blank.csv", b"\n\n  \n", [], "empty"),
        ("binary.dat", bytes(range(256)) * 4, [], "binary"),
        ("words.txt", b"hello world\nthis is not data\n", [], "no row of numbers"),
        ("short.csv", ("t,x,y,z\n" + "".join(f"{i / 100},0.1,0.2,{9.8 + 0.01 * (i % 3)}\n"
                                             for i in range(50))).encode(), [], "at least 1 s"),
        ("nan.csv", ("t,x,y,z\n" + "".join(f"{i / 100},0.1,{'nan' if i == 7 else 0.2},"
                                           f"{9.8 + 0.01 * (i % 3)}\n" for i in range(500))).encode(),
         [], "NaN"),
        ("emptycol.csv", ("t;x;y;z\n" + "".join(f"{i / 100};0,1;;9,8\n" for i in range(500))).encode(),
         [], "empty"),
        ("notime.txt", "".join(f"0.1 0.2 {9.8 + 0.01 * (i % 3)}\n" for i in range(500)).encode(), [],
         "--fs"),
        ("slow.csv", ("time (s),x,y,z\n" + "".join(f"{i * 10},0.1,0.2,{9.8 + 0.01 * (i % 3)}\n"
                                                for i in range(500))).encode(), [], "far too slow"),
        ("ragged.csv", ("t,x,y,z\n" + "".join(f"{i / 100},0.1,0.2,9.8\n" for i in range(300))
                        + "1,2\n" + "".join(f"{i / 100},0.1,0.2,9.8\n" for i in range(300))).encode(),
         [], "ragged"),
    ],
    ids=_short_id,
)
def test_bad_input_is_one_line_and_exit_2(tmp_path, capsys, name, content, extra, message):
    path = tmp_path / name
    if content is not None:
        path.write_bytes(content)
    code, out, err = _run([str(path), *extra], capsys)
    assert code == 2, err
    lines = err.strip().splitlines()
    assert len(lines) == 1 and "Traceback" not in err, err
    assert message in lines[0], lines[0]
    assert out == ""


def test_bad_input_through_a_real_process(tmp_path):
    proc = subprocess.run([sys.executable, "-m", "tuktuk_tui", "analyze", str(tmp_path / "nope.csv")],
                          capture_output=True, text=True, timeout=60)
    assert proc.returncode == 2 and proc.stdout == ""
    assert proc.stderr.count("\n") == 1 and "no such file" in proc.stderr


def test_loader_raises_input_error_directly(tmp_path):
    with pytest.raises(InputError, match="units"):
        open_recording(tmp_path / "x.csv", units="furlongs")


# --- the two real recordings (../shared/realdata; skipped when absent) -----------------------

@pytest.mark.realdata
def test_bus_phone_real_file(realdata_dir, capsys):
    path = realdata_dir / "bus-phone" / "08_L31_SOR_NB18.csv"
    code, out, err = _run([str(path), "--json"], capsys)
    assert code == 0, err
    doc = json.loads(out)
    pre = doc["preprocessing"]
    assert pre["held"]["fraction"] == pytest.approx(0.744, abs=0.002)  # SOURCE.md: 74.4 %
    assert pre["held"]["true_rate_hz"] == pytest.approx(51, abs=1.0)  # "about 51 Hz"
    assert pre["fs_hz"] == pytest.approx(51.0)
    assert pre["gravity"]["accelerometer"]["gravity_magnitude"] == pytest.approx(9.59, abs=0.01)
    assert doc["input"]["separator"] == "whitespace" and "dt column" in doc["input"]["time_source"]
    w = " ".join(doc["warnings"])
    assert "sample and hold" in w and "Nyquist (25.5 Hz)" in w and "possible clipping" in w
    z = doc["sensors"]["accelerometer"]["iso"]["axes"][2]
    assert 0.3 < z["weighted_rms"] < 0.6  # a city bus: 0.3-0.6 m/s² is typical
    pk = doc["sensors"]["accelerometer"]["peaks"]
    assert 0.8 < pk["sprung"]["frequency_hz"] < 2.0  # bus body bounce
    # The first seconds are the phone being put down: --start 10 removes the jolt.
    code, out, err = _run([str(path), "--json", "--start", "10", "--end", "555"], capsys)
    trimmed = json.loads(out)["sensors"]["accelerometer"]["iso"]["axes"][2]
    assert trimmed["peak"] < z["peak"] and trimmed["mtvv"] < z["mtvv"]


@pytest.mark.realdata
def test_bike_phone_real_file(realdata_dir, capsys):
    path = realdata_dir / "bike-phone" / "citytrack2.csv"
    code, out, err = _run([str(path), "--json"], capsys)
    assert code == 0, err
    doc = json.loads(out)
    inp, pre = doc["input"], doc["preprocessing"]
    assert (inp["separator"], inp["decimal"], inp["header"], inp["units"]) == (";", ",", True, "g")
    assert inp["columns"]["accelerometer"] == ["gFx", "gFy", "gFz"]
    assert pre["held"]["fraction"] == pytest.approx(0.133, abs=0.002)  # SOURCE.md: 13.3 %
    assert pre["jitter"]["irregular"] and pre["fs_hz"] == pytest.approx(100.0)
    assert pre["gravity"]["accelerometer"]["tilt_deg"] == pytest.approx(1.2, abs=0.3)
    assert any("irregular" in w for w in doc["warnings"])
    z = doc["sensors"]["accelerometer"]["iso"]["axes"][2]
    # SOURCE.md: vertical r.m.s. about 4.9 m/s² unweighted, a hump at 10-13 Hz (Wk ≈ 0.8-0.9).
    assert 3.0 < z["weighted_rms"] < 5.5
    assert 9.5 < doc["sensors"]["accelerometer"]["peaks"]["unsprung"]["frequency_hz"] < 14.0
    assert doc["sensors"]["accelerometer"]["iso"]["comfort"]["label"] == "extremely uncomfortable"


def test_fast_and_token_parsers_agree(tmp_path):
    t, acc = _signal(n=600)
    lines = ["t;x;y;z"] + [f"{ti:.3f};{a:.5f};{b:.5f};{c:.5f}".replace(".", ",")
                           for ti, (a, b, c) in zip(t, acc)]
    fast = load_text(_write(tmp_path / "fast.csv", lines))
    slow = load_text(_write(tmp_path / "slow.csv", lines + ["6,000;0,1"]))  # a truncated last row
    assert fast.metadata["parser"] == "numpy.loadtxt" and slow.metadata["parser"] == "tokens"
    assert "incomplete" in slow.notes[0]
    np.testing.assert_array_equal(fast.channels["accelerometer"], slow.channels["accelerometer"])
    np.testing.assert_array_equal(fast.t, slow.t)


def test_demo_recording_end_to_end(repo_dir, capsys):
    # The shipped demo (virtual tuk-tuk, the paper's test plan): a real session folder end to end.
    path = repo_dir / "recordings" / "demo-paper-plan"
    code, out, err = _run([str(path), "--json"], capsys)
    assert code == 0, err
    doc = json.loads(out)
    assert doc["input"]["format"] == "tuktuk-session" and set(doc["sensors"]) == {"seat", "diff"}
    seat_z = doc["sensors"]["seat"]["iso"]["axes"][2]
    assert 0.1 < seat_z["weighted_rms"] < 2.0
    assert 0.8 < doc["sensors"]["seat"]["peaks"]["sprung"]["frequency_hz"] < 1.6  # body ≈ 1 Hz
    assert doc["laps"] and all("a_w_z" in lap for lap in doc["laps"])
    speeds = [lap["speed_kmh"] for lap in doc["laps"]]
    by_speed = {v: [lap["a_w_z"] for lap in doc["laps"] if lap["speed_kmh"] == v] for v in speeds}
    means = [sum(v) / len(v) for _, v in sorted(by_speed.items())]
    assert means == sorted(means)  # rougher ride at higher speed on the same road


def test_held_rows_and_keep_held(tmp_path, capsys):
    # A phone logging at 200 Hz whose sensor updates every 4th row (the bus-phone situation).
    t, acc = _signal(n=int(40 * 200), fs=200.0)
    held = acc[(np.arange(t.size) // 4) * 4]
    path = _write(tmp_path / "held.txt", [f"{a:.4f} {b:.4f} {c:.4f} {0 if i == 0 else 5}"
                                          for i, (a, b, c) in enumerate(held)])
    code, out, err = _run([str(path), "--json"], capsys)
    doc = json.loads(out)
    assert doc["preprocessing"]["held"]["fraction"] == pytest.approx(0.75, abs=0.001)
    assert doc["preprocessing"]["fs_hz"] == pytest.approx(50.0)
    assert any("sample and hold" in w for w in doc["warnings"])
    code, out, err = _run([str(path), "--json", "--keep-held"], capsys)
    doc = json.loads(out)
    assert doc["preprocessing"]["fs_hz"] == pytest.approx(200.0)
    assert doc["settings"]["keep_held"] is True
    assert not any("sample and hold" in w for w in doc["warnings"])
