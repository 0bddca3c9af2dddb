"""A file timed by the clock: every note and stretch is printed in seconds from the record's
start, the base of --start/--end; the clock time is kept only as a label."""

from __future__ import annotations

import json

import numpy as np
import pytest

from tuktuk_tui.cli import main

G0 = 9.80665
FS = 100.0
START = 14 * 3600 + 3 * 60 + 21.25  # 14:03:21.250


@pytest.fixture
def clock_file(tmp_path):
    """40 s at 100 Hz, clock HH:MM:SS.fff from 14:03:21.250, nothing logged from 15 s to 17 s."""
    rng = np.random.default_rng(0)
    t = np.arange(int(40 * FS)) / FS
    t = t[(t < 15.0) | (t >= 17.0)]
    rows = ["time,ax,ay,az"]
    for ti in t:
        s = START + ti
        rows.append(f"{int(s // 3600):02d}:{int(s % 3600 // 60):02d}:{s % 60:06.3f},"
                    f"{rng.normal(0, 0.3):.4f},{rng.normal(0, 0.3):.4f},"
                    f"{G0 + rng.normal(0, 0.5):.4f}")
    path = tmp_path / "clock.csv"
    path.write_text("\n".join(rows) + "\n")
    return path


def test_stretches_and_gaps_are_seconds_from_the_start_with_the_clock_as_label(clock_file,
                                                                               capsys):
    assert main(["analyze", str(clock_file), "--json"]) == 0
    doc = json.loads(capsys.readouterr().out)
    assert "clock 14:03:21.250" in doc["input"]["time_source"]
    text = json.dumps(doc, ensure_ascii=False)
    assert "50601" not in text and "50618" not in text  # seconds of the day
    gap = next(w for w in doc["warnings"] if "cut out" in w)
    assert "at 15.0 s from the record's start" in gap
    notes = " ".join(doc["spectra"]["notes"])
    assert "0.0–15.0 s" in notes and "17.0–40.0 s" in notes, notes


def test_start_and_end_use_the_same_base_as_the_printed_stretches(clock_file, capsys):
    assert main(["analyze", str(clock_file), "--start", "5", "--end", "30"]) == 0
    out = capsys.readouterr().out
    assert "5.0–15.0 s" in out and "17.0–30.0 s" in out, out
    assert "record: 23.0 s" in out or "record: 24.0 s" in out


# A session folder: the device clock reads 1.873 s at the first sample (as the demo's). Laps,
# segment marks and gaps are written in device seconds, as the recorder writes them.
DEVICE_T0 = 1.873
SESSION_FS = 250.0


@pytest.fixture
def device_clock_session(tmp_path, new_session):
    """60 s at 250 Hz from device t = 1.873 s; lap 1 5-25 s (a mark at 12 s), lap 2 30-55 s,
    1 s of frames lost at 40 s (from the first sample), listed as a gap in the manifest."""
    rng = np.random.default_rng(3)
    n = int(60 * SESSION_FS)
    rel = np.arange(n) / SESSION_FS
    seat = np.column_stack([rng.normal(0, 0.3, n), rng.normal(0, 0.3, n),
                            G0 + rng.normal(0, 0.5, n)])
    diff = np.column_stack([rng.normal(0, 0.5, n), rng.normal(0, 0.5, n),
                            G0 + rng.normal(0, 1.5, n)])
    keep = ~((rel >= 40.0) & (rel < 41.0))
    s = new_session(tmp_path, "device-clock", DEVICE_T0 + rel, seat, diff, keep=keep)
    s.start_lap(20.0, 1, DEVICE_T0 + 5.0)
    s.mark_segment("bump", DEVICE_T0 + 12.0)
    s.end_lap(DEVICE_T0 + 25.0)
    s.start_lap(30.0, 1, DEVICE_T0 + 30.0)
    s.end_lap(DEVICE_T0 + 55.0)
    s.add_gap(DEVICE_T0 + 40.0 - 1 / SESSION_FS, DEVICE_T0 + 41.0, 250, "frames missing")
    s.close()
    return s.path


def test_a_sessions_lap_prints_on_the_base_of_start_and_end(device_clock_session, capsys):
    path = str(device_clock_session)
    assert main(["analyze", path, "--lap", "2"]) == 0
    lap = capsys.readouterr().out
    assert "sliced to the lap (t = 30.0-55.0 s)" in lap, lap
    assert "lap 2 30.0–40.0 s" in lap and "lap 2 41.0–55.0 s" in lap, lap
    assert "at 40.0 s from the record's start" in lap, lap
    # the device clock is stated once, as a label of the time base
    assert "seconds from the first sample (device clock 1.873 s there)" in lap, lap
    assert "31.9" not in lap and "56.9" not in lap and "41.9" not in lap, lap
    assert main(["analyze", path, "--start", "30", "--end", "55"]) == 0
    window = capsys.readouterr().out
    assert "the record 30.0–40.0 s" in window and "the record 41.0–55.0 s" in window, window


def test_a_sessions_json_lap_table_counts_from_the_first_sample(device_clock_session, capsys):
    assert main(["analyze", str(device_clock_session), "--json"]) == 0
    doc = json.loads(capsys.readouterr().out)
    assert "device clock 1.873 s" in doc["input"]["time_source"]
    spans = [(round(x["t_start"], 3), round(x["t_end"], 3)) for x in doc["laps"]]
    assert spans == [(5.0, 25.0), (30.0, 55.0)], spans


def test_the_report_lap_times_agree_with_analyze_and_name_the_device_clock(
        device_clock_session, tmp_path, capsys):
    import csv

    out = tmp_path / "bundle"
    assert main(["report", str(device_clock_session), "--out", str(out)]) == 0
    capsys.readouterr()
    with (out / "tables" / "comfort.csv").open(encoding="utf-8", newline="") as fh:
        rows = list(csv.DictReader(fh))
    laps = {r["lap"]: (float(r["t_start_s"]), float(r["t_end_s"])) for r in rows
            if r["scope"] == "lap"}
    step = 1 / SESSION_FS
    assert laps["1"] == pytest.approx((5.0, 25.0 - step), abs=1e-6)
    assert laps["2"] == pytest.approx((30.0, 55.0 - step), abs=1e-6)
    bump = next(r for r in rows if r["scope"] == "segment")
    assert float(bump["t_start_s"]) == pytest.approx(12.0, abs=1e-6)
    assert "seconds from the first sample (device clock 1.873 s there)" in (
        out / "report.md").read_text(encoding="utf-8")


def test_the_road_commands_count_from_the_first_sample_and_accept_writes_device_time(
        device_clock_session, capsys):
    from tuktuk_tui.recording.road_events import accept_segments, road_events
    from tuktuk_tui.recording.session import Session

    assert main(["segments", str(device_clock_session), "--lap", "1", "--json"]) == 0
    doc = json.loads(capsys.readouterr().out)
    assert doc["t_start"] == pytest.approx(5.0, abs=1e-6)
    assert any("device clock 1.873 s" in n for n in doc["notes"])
    extra = next(c for c in doc["checks"] if c["mark"] == "bump")
    assert extra["mark_t"] == pytest.approx(12.0, abs=1e-6)
    events = road_events(device_clock_session, 1, propose=True)
    lap = events.laps[0]
    assert lap.lap.record_t0 == pytest.approx(DEVICE_T0)
    written = accept_segments(Session.open(device_clock_session), 1, lap)
    starts = [m["t"] for m in written]
    assert starts[0] == pytest.approx(DEVICE_T0 + 5.0, abs=1e-6)  # the manifest's device time
    manifest = json.loads((device_clock_session / "manifest.json").read_text("utf-8"))
    assert [m["t"] for m in manifest["laps"][0]["segments"]] == pytest.approx(starts)
    assert manifest["laps"][1]["t_start"] == pytest.approx(DEVICE_T0 + 30.0)
