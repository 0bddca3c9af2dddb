"""Laps that contradict the manifest's other laps or themselves (overlaps, a repeated id, a
negative speed, an end before the start) are warned about, one line each, and left out."""

from __future__ import annotations

import json

from tests.support.synth_report import write_session
from tuktuk_tui.cli import main
from tuktuk_tui.recording.loader import open_recording
from tuktuk_tui.recording.manifest import read_laps


def _lap(i, t0, t1, speed=20.0):
    return {"id": i, "speed_kmh": speed, "run": 1, "t_start": t0, "t_end": t1, "segments": []}


def test_each_inconsistency_is_one_line_and_the_lap_is_left_out():
    entries = [_lap(1, 2.0, 10.0), _lap(2, 8.0, 14.0), _lap(1, 15.0, 20.0),
               _lap(4, 21.0, 25.0, speed=-20.0), _lap(5, 30.0, 26.0), _lap(6, 31.0, 40.0)]
    laps, problems = read_laps(entries, t_last=50.0)
    assert [lap.id for lap in laps] == [1, 6]
    assert len(problems) == 4
    assert problems[0].startswith("lap 2 (t = 8-14 s) in manifest.json overlaps lap 1 "
                                  "(t = 2-10 s)")
    assert "lap 1 (t = 15-20 s) in manifest.json repeats the id of lap 1 at t = 2 s" in problems[1]
    assert "negative speed (-20 km/h)" in problems[2]
    assert "ends (t = 26 s) before it starts (t = 30 s)" in problems[3]
    assert all(p.endswith("left out of evaluation") for p in problems)
    # Laps that touch end to start are no overlap.
    laps, problems = read_laps([_lap(1, 0.0, 5.0), _lap(2, 5.0, 9.0)], t_last=10.0)
    assert [lap.id for lap in laps] == [1, 2] and problems == []


def test_analyze_lists_only_the_consistent_laps_and_warns(tmp_path, capsys):
    folder = write_session(tmp_path / "laps", lap_s=12.0, speeds=(20, 30), runs=(1, 2))
    manifest = json.loads((folder / "manifest.json").read_text())
    good = manifest["laps"]
    bad = dict(good[1], id=good[0]["id"])                 # lap 2 now repeats lap 1's id
    manifest["laps"] = [good[0], bad, dict(good[2], speed_kmh=-30.0), good[3]]
    (folder / "manifest.json").write_text(json.dumps(manifest))
    rec = open_recording(folder)
    assert [lap.id for lap in rec.laps] == [1, 4]
    assert sum("left out of evaluation" in p for p in rec.problems) == 2
    assert main(["analyze", str(folder), "--json"]) == 0
    doc = json.loads(capsys.readouterr().out)
    assert [r["id"] for r in doc["laps"]] == [1, 4]
    notes = doc["input"]["notes"]
    assert sum("left out of evaluation" in n for n in notes) == 2, notes
