"""`tuktuk segments` and `tuktuk shocks` on real session folders: the virtual tuk-tuk's lap with
a pothole, the shipped demo recording, and bad input (one line, exit 2)."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

from tuktuk_tui.cli import main
from tuktuk_tui.device.protocol import G0, lsb_per_g
from tuktuk_tui.sim.virtual import VirtualTukTuk

SPEED = 30.0
T0 = 12.0          # device clock at the first sample; printed times count from that sample
POTHOLE_S = 45.0   # seconds into the lap: 375 m, in straight 5


@pytest.fixture
def pothole_lap(tmp_path, new_session):
    """A session of one lap at 30 km/h: a pothole the wheel meets 40 ms before the seat (in straight 5), the
    helper's marks 0.3 s late, "left curve 3" never pressed and "straight 7" pressed 1.6 s late."""
    tuk = VirtualTukTuk(speed_kmh=SPEED, seed=9)
    fs = float(tuk.rate_hz)
    v = SPEED / 3.6
    n = int(round(tuk.route_length_m / v * fs))
    counts, _ = tuk.counts(n)
    acc = counts.astype(float) * (G0 / lsb_per_g(tuk.range_g))
    seat, diff = acc[:, :3].copy(), acc[:, 3:].copy()
    i = int(POTHOLE_S * fs)
    diff[i:i + 6, 2] -= 50.0 * np.sin(np.pi * np.arange(6) / 6)
    seat[i + 10:i + 25, 2] -= 25.0 * np.sin(np.pi * np.arange(15) / 15)
    t = T0 + np.arange(n) / fs
    s = new_session(tmp_path, "pothole", t, seat, diff)
    s.start_lap(SPEED, 1, T0, distance_m=tuk.route_length_m)
    for f in tuk.route:
        delay = 0.0 if f.start_m == 0 else (1.6 if f.name == "straight 7" else 0.3)
        if f.name != "left curve 3":
            s.mark_segment(f.name, T0 + f.start_m / v + delay)
    s.end_lap(T0 + n / fs)
    s.close()
    return s.path, tuk.route


def _json(capsys, *argv) -> dict:
    assert main(list(argv)) == 0
    return json.loads(capsys.readouterr().out)


def test_segments_json_shows_the_proposal_and_the_marks_problems(pothole_lap, capsys):
    path, route = pothole_lap
    out = _json(capsys, "segments", str(path), "--lap", "1", "--json")
    v = SPEED / 3.6
    assert out["lap"] == 1 and out["speed_kmh"] == SPEED
    assert len(out["segments"]) == len(route)
    starts = [s["t_start"] for s in out["segments"]]
    assert np.max(np.abs(np.array(starts) - [f.start_m / v for f in route])) < 1.0
    kinds = [s["kind"] for s in out["segments"]]
    assert kinds.count("left curve") == 4 and kinds.count("uphill turn") == 3
    status = {c["mark"]: c["status"] for c in out["checks"]}
    assert status["straight 7"] == "late" and status["straight 1"] == "ok"
    missed = [c for c in out["checks"] if c["status"] == "missed"]
    assert len(missed) == 1 and missed[0]["found"].startswith("left curve")
    assert [a["t"] for a in out["accepted"]] == starts
    assert out["assumptions"] and out["settings"]["late_s"] == 1.0


def test_segments_table_fits_the_terminal_and_names_the_problems(pothole_lap, capsys):
    path, _ = pothole_lap
    assert main(["segments", str(path)]) == 0   # one lap: --lap is not needed
    text = capsys.readouterr().out
    assert "1 late" in text and "1 missed" in text and "0 extra" in text
    rows = [line for line in text.splitlines() if line[:9].strip().replace(".", "").isdigit()]
    assert len(rows) == 16 and all(len(r) <= 80 for r in rows)


def test_shocks_json_finds_the_pothole_in_its_lap_and_segment(pothole_lap, capsys):
    path, _ = pothole_lap
    out = _json(capsys, "shocks", str(path), "--exposure", "6", "--json")
    big = [e for e in out["shocks"] if e["peak_m_s2"] < -15]
    assert len(big) == 1
    e = big[0]
    assert e["t"] == pytest.approx(POTHOLE_S + 0.07, abs=0.05)
    assert e["lap"] == 1 and e["segment"] == "straight 5"
    assert e["road_input"] is True and 0.02 < e["lead_s"] < 0.1
    assert e["vdv4_share"] > 0.3
    lap = out["laps"][0]
    assert out["exposure_h"] == 6.0 and lap["daily_dose_m_s2"] > lap["acceleration_dose_m_s2"]
    # One lap: the recording's row is the lap's.
    assert out["all_laps"]["acceleration_dose_m_s2"] == pytest.approx(
        lap["acceleration_dose_m_s2"], rel=1e-9)
    seg = {s["segment"]: s for s in out["segments"]}
    assert seg["straight 5"]["shocks"] >= 1
    assert seg["straight 5"]["largest_peak_m_s2"] > seg["straight 2"]["largest_peak_m_s2"]
    assert "ISO 2631-5:2018" in out["method"] and out["assumptions"]


def test_shocks_table_on_the_demo_recording(repo_dir, capsys):
    demo = Path(repo_dir) / "recordings" / "demo-paper-plan"
    assert main(["shocks", str(demo), "--lap", "5"]) == 0
    text = capsys.readouterr().out
    assert "lap 5 40 km/h" in text and "all laps" in text and "note: " in text
    assert "daily values for 8 h a day" in text


@pytest.mark.parametrize("argv, message", [
    (["segments", "{demo}"], "choose one with --lap"),
    (["segments", "{demo}", "--lap", "9"], "no lap 9"),
    (["segments", "{demo}", "--lap", "1", "--speed", "-3"], "--speed"),
    (["shocks", "{demo}", "--exposure", "0"], "--exposure"),
    (["shocks", "{missing}"], "no such file"),
])
def test_bad_input_is_one_line_and_exit_2(repo_dir, tmp_path, capsys, argv, message):
    demo = Path(repo_dir) / "recordings" / "demo-paper-plan"
    argv = [a.format(demo=demo, missing=tmp_path / "nothing") for a in argv]
    assert main(argv) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and message in err[0]


def test_a_phone_recording_is_read_and_its_doubts_are_shown(realdata_dir, capsys):
    bus = realdata_dir / "bus-phone" / "08_L31_SOR_NB18.csv"
    out = _json(capsys, "shocks", str(bus), "--json")
    # 51 Hz of distinct samples: below twice the transfer function's 67 Hz pole.
    assert any("may read low" in w for w in out["warnings"])
    assert any("repeated the previous one" in n for n in out["notes"])
    assert any("taken as the seat" in n for n in out["notes"])
    lap = out["laps"][0]
    assert lap["lap"] is None and 500 < lap["measured_s"] < 600
    assert 0 < lap["acceleration_dose_m_s2"] < 100 and lap["shocks"] > 0
    assert main(["segments", str(bus), "--speed", "30"]) == 0
    assert "warning: sensor tilted" in capsys.readouterr().out


def test_a_time_base_too_slow_for_shocks_is_refused(tmp_path, capsys):
    # Times 16.8 s apart: what an epoch-ns column read as microseconds looks like.
    rng = np.random.default_rng(4)
    rows = [f"{16.8 * k:.3f},{x:.4f},{y:.4f},{9.81 + z:.4f}"
            for k, (x, y, z) in enumerate(rng.normal(0.0, 0.3, (200, 3)))]
    path = tmp_path / "slow.csv"
    path.write_text("t_s,x,y,z\n" + "\n".join(rows) + "\n")
    assert main(["shocks", str(path)]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "time column" in err[0]


def test_an_upside_down_seat_sensor_is_turned_and_said(tmp_path, new_session, capsys):
    tuk = VirtualTukTuk(speed_kmh=SPEED, seed=2)
    fs = float(tuk.rate_hz)
    counts, _ = tuk.counts(int(30 * fs))
    acc = counts.astype(float) * (G0 / lsb_per_g(tuk.range_g))
    seat = acc[:, :3].copy()
    seat[2000:2015, 2] += 30.0 * np.sin(np.pi * np.arange(15) / 15)   # a compressive jolt
    t = np.arange(seat.shape[0]) / fs
    upright = new_session(tmp_path / "a", "upright", t, seat, acc[:, 3:])
    upright.close()
    flipped = seat * [1.0, -1.0, -1.0]   # turned over about x
    down = new_session(tmp_path / "b", "down", t, flipped, acc[:, 3:])
    down.close()
    a = _json(capsys, "shocks", str(upright.path), "--json")
    b = _json(capsys, "shocks", str(down.path), "--json")
    assert not any("z-up" in n for n in a["notes"])
    assert any(n.startswith("seat sensor 1") and "from z-up" in n for n in b["notes"])
    assert b["all_laps"]["acceleration_dose_m_s2"] == pytest.approx(
        a["all_laps"]["acceleration_dose_m_s2"], rel=1e-3)
    # Left upside down, the jolt would be a tension peak, which the dose does not count.
    from analysis.shocks import multiple_shocks

    wrong = multiple_shocks(flipped[:, 2], fs).acceleration_dose
    assert wrong < 0.7 * a["all_laps"]["acceleration_dose_m_s2"]
