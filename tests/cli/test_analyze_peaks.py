"""Peaks named by what they are in `tuktuk analyze`, the report and the catalog alike.

The session written here looks like the demo's spectra: the seat's 5-20 Hz maximum near 6 Hz,
the wheel hop at 9.4 Hz on the differential; in lap 3 the seat holds a pure 4 Hz sine only, so
its 0.5-3 Hz band has no power (about 1e-21 (m/s²)²/Hz) and no peak.
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest
from scipy import signal

from tuktuk_tui.cli import main

G0 = 9.80665
FS = 250.0


def _noise_through(f0, q, n, rng):
    return signal.lfilter(*signal.iirpeak(f0, q, fs=FS), rng.normal(size=n))


def _demo_like_session(root: Path) -> Path:
    from tuktuk_tui.device.decoder import SampleBlock
    from tuktuk_tui.recording.session import Session

    n = int(180 * FS)
    t = np.arange(n) / FS
    rng = np.random.default_rng(21)
    seat_z = _noise_through(1.1, 3.0, n, rng) + 0.3 * _noise_through(6.0, 3.0, n, rng)
    lap3 = t >= 120.0
    seat_z[lap3] = 0.5 * np.sin(2 * np.pi * 4.0 * t[lap3])
    seat = np.column_stack([np.zeros(n), np.zeros(n), seat_z + G0])
    diff_z = 3.0 * _noise_through(9.4, 6.0, n, rng)
    diff = np.column_stack([0.1 * rng.normal(size=n), 0.1 * rng.normal(size=n), diff_z + G0])
    s = Session.create(root, "peaks", created="2026-01-05T10:00:00Z",
                       device={"rate_hz": 250, "range_g": 4})
    s.write_samples(SampleBlock(np.arange(n, dtype=np.int64), t, seat, diff,
                                np.full(n, 0x03, np.uint8)))
    for lap_id, (t0, t1) in enumerate(((0.0, 60.0), (60.0, 120.0), (120.0, 180.0)), start=1):
        s.start_lap(20 + 10 * (lap_id - 1), 1, t=t0)
        s.end_lap(t1 - 1.0 / FS)
    s.close()
    return s.path


@pytest.fixture(scope="module")
def session(tmp_path_factory):
    return _demo_like_session(tmp_path_factory.mktemp("peaks"))


def _run(capsys, *argv):
    code = main(list(argv))
    cap = capsys.readouterr()
    assert code == 0, cap.err
    return cap.out


def test_the_lap_table_takes_the_wheel_mode_from_the_differential(session, capsys):
    doc = json.loads(_run(capsys, "analyze", str(session), "--json"))
    laps = doc["laps"]
    for lap in laps[:2]:
        assert lap["unsprung_hz"] == pytest.approx(9.4, abs=0.4)  # not the seat's ~6 Hz
        assert 5.5 < lap["seat_band_max_hz"] < 7.0 and lap["unsprung_reason"] is None
        assert lap["sprung_hz"] == pytest.approx(1.1, abs=0.15)
    assert doc["modes"]["wheel"]["sensor"] == "diff"
    assert doc["modes"]["wheel"]["name"] == "wheel (unsprung)"
    out = _run(capsys, "analyze", str(session))
    assert "wheel from the differential" in out
    row = next(line for line in out.splitlines() if line.strip().startswith("1  20.0"))
    assert f"{laps[0]['unsprung_hz']:.2f}" in row and f"{laps[0]['seat_band_max_hz']:.2f}" not in row


def test_a_band_without_power_is_no_peak_in_json_text_and_tables(session, capsys):
    doc = json.loads(_run(capsys, "analyze", str(session), "--json"))
    lap3 = doc["laps"][2]
    assert lap3["sprung_hz"] is None
    assert lap3["sprung_reason"].startswith("no peak in band") and "noise floor" in \
        lap3["sprung_reason"]
    one = json.loads(_run(capsys, "analyze", str(session), "--lap", "3", "--json"))
    assert one["sensors"]["seat"]["peaks"]["sprung"] is None
    assert one["modes"]["body"]["frequency_hz"] is None
    assert one["modes"]["body"]["reason"].startswith("no peak in band")
    out = _run(capsys, "analyze", str(session))
    row = next(line for line in out.splitlines() if line.strip().startswith("3  40.0"))
    assert "no peak" in row
    assert "lap 3 body: no peak in band" in out
    text = _run(capsys, "analyze", str(session), "--lap", "3")
    assert "body (sprung): no peak in band" in text


def test_the_report_gives_null_and_the_reason(session, tmp_path, capsys):
    out = tmp_path / "bundle"
    _run(capsys, "report", str(session), "--out", str(out), "--format", "json")
    speeds = json.loads((out / "report.json").read_text())["report"]["spectra"]["speeds"]
    by = {s["speed_kmh"]: s for s in speeds}
    assert by[40.0]["sprung_peak_hz"]["value"] is None
    assert "no peak in band" in by[40.0]["sprung_peak_hz"]["note"]
    assert by[20.0]["unsprung_peak_hz"]["value"] == pytest.approx(9.4, abs=0.4)
    assert by[20.0]["unsprung_peak_hz"]["trace"]["sensor"] == "diff"


def test_a_seat_only_file_never_calls_its_peak_unsprung(tmp_path, capsys):
    rng = np.random.default_rng(3)
    n = int(120 * FS)
    t = np.arange(n) / FS
    z = _noise_through(1.2, 3.0, n, rng) + 0.3 * _noise_through(6.5, 3.0, n, rng)
    path = tmp_path / "phone.csv"
    rows = np.column_stack([t, 0.05 * rng.normal(size=n), 0.05 * rng.normal(size=n), z + G0])
    path.write_text("time,ax,ay,az\n" + "\n".join(f"{a:.4f},{b:.5f},{c:.5f},{d:.5f}"
                                                  for a, b, c, d in rows) + "\n")
    out = _run(capsys, "analyze", str(path))
    assert "unsprung" not in out
    assert "seat 5-20 Hz maximum 6." in out and "wheel mode: not measured" in out
    doc = json.loads(_run(capsys, "analyze", str(path), "--json"))
    assert doc["modes"]["wheel"]["frequency_hz"] is None
    assert doc["modes"]["wheel"]["reason"] == "differential z not recorded"
    assert doc["modes"]["seat_band_max"]["name"] == "seat 5-20 Hz maximum"
