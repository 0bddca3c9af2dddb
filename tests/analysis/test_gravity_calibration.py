"""A sensor whose static gravity is more than 2 % from 1 g is a warning with the factor, per
sensor; --calibrate-gravity scales each sensor to 1 g, and says so in the output and the JSON."""

from __future__ import annotations

import json

import numpy as np
import pytest

from analysis.iso2631 import evaluate_triaxial
from analysis.preparation import prepare
from analysis.preprocess import G0
from tuktuk_tui.cli import main

FS = 250.0


def _ride(seconds: float = 80.0, seed: int = 3, wheel_hz: float = 11.0):
    rng = np.random.default_rng(seed)
    t = np.arange(int(seconds * FS)) / FS
    z = 0.6 * np.sin(2 * np.pi * 1.4 * t) + 0.3 * np.sin(2 * np.pi * wheel_hz * t)
    acc = np.column_stack([rng.normal(scale=0.2, size=t.size), rng.normal(scale=0.2, size=t.size),
                           G0 + z + rng.normal(scale=0.05, size=t.size)])
    return t, acc


def test_a_gain_3_7_percent_high_is_a_warning_and_calibration_removes_it():
    t, acc = _ride()
    truth = evaluate_triaxial(prepare({"seat": acc}, t=t).channels["seat"], FS)
    high = prepare({"seat": acc * 1.037}, t=t)
    line = next(w for w in high.warnings if w.startswith("seat: static gravity"))
    assert "+3.7 % from 1 g" in line and "--calibrate-gravity scales it by 0.9643" in line
    assert high.calibration["seat"].off and not high.calibration["seat"].applied
    got = evaluate_triaxial(high.channels["seat"], FS)
    assert got.comfort.value == pytest.approx(1.037 * truth.comfort.value, rel=1e-3)
    fixed = prepare({"seat": acc * 1.037}, t=t, calibrate_gravity=True)
    assert not any("static gravity" in w for w in fixed.warnings)
    assert fixed.calibration["seat"].applied
    assert fixed.calibration["seat"].factor == pytest.approx(1 / 1.037, rel=1e-4)
    assert any("scaled by 0.9643" in n and "--calibrate-gravity" in n for n in fixed.notes)
    again = evaluate_triaxial(fixed.channels["seat"], FS)
    assert again.comfort.value == pytest.approx(truth.comfort.value, rel=2e-3)
    assert again.axis("z").weighted_rms == pytest.approx(truth.axis("z").weighted_rms, rel=2e-3)


def test_a_gain_within_2_percent_is_only_a_note():
    t, acc = _ride()
    p = prepare({"seat": acc * 1.015}, t=t)
    assert not any("static gravity" in w for w in p.warnings)
    assert any(n.startswith("seat: gravity") for n in p.notes)


@pytest.fixture
def session_diff_high(tmp_path, new_session):
    """A session whose differential reads 4 % high and whose seat is right."""
    t, seat = _ride(seed=4)
    _, diff = _ride(seed=5, wheel_hz=11.0)
    s = new_session(tmp_path, "gains", t, seat, diff * 1.04)
    s.start_lap(30, 1, t=2.0)
    s.end_lap(78.0)
    s.close()
    return s.path


def test_each_sensor_of_a_session_is_checked_and_calibrated_on_its_own(session_diff_high,
                                                                       capsys):
    assert main(["analyze", str(session_diff_high), "--json"]) == 0
    doc = json.loads(capsys.readouterr().out)
    warned = [w for w in doc["warnings"] if "static gravity" in w]
    assert len(warned) == 1 and warned[0].startswith("diff: ") and "+4.0 %" in warned[0]
    cal = doc["preprocessing"]["calibration"]
    assert cal["diff"]["factor"] == pytest.approx(1 / 1.04, rel=2e-3)
    assert cal["seat"]["factor"] == pytest.approx(1.0, abs=2e-3)
    assert not cal["diff"]["applied"]
    assert main(["analyze", str(session_diff_high), "--json", "--calibrate-gravity"]) == 0
    doc = json.loads(capsys.readouterr().out)
    assert not any("static gravity" in w for w in doc["warnings"])
    assert doc["settings"]["calibrate_gravity"] is True
    cal = doc["preprocessing"]["calibration"]
    assert cal["diff"]["applied"] and cal["seat"]["applied"]
    assert any(n.startswith("diff: scaled by 0.96") for n in doc["preprocessing"]["notes"])
    assert main(["analyze", str(session_diff_high), "--calibrate-gravity"]) == 0
    assert "note: diff: scaled by 0.96" in capsys.readouterr().out


def test_report_modal_and_tune_take_the_calibration(session_diff_high, tmp_path, capsys):
    out = tmp_path / "rep"
    assert main(["report", str(session_diff_high), "--out", str(out), "--format", "json",
                 "--calibrate-gravity", "--json"]) == 0
    summary = json.loads(capsys.readouterr().out)
    assert summary["calibration"]["diff"] == pytest.approx(1 / 1.04, rel=2e-3)
    assert not any("static gravity" in w for w in summary["warnings"])
    report = json.loads((out / "report.json").read_text())
    assert "recording.gravity_calibration_diff" in json.dumps(report)
    assert main(["report", str(session_diff_high), "--out", str(tmp_path / "plain"),
                 "--format", "json", "--json"]) == 0
    summary = json.loads(capsys.readouterr().out)
    assert summary["calibration"] == {}
    assert any(w.startswith("diff: static gravity") for w in summary["warnings"])
    assert main(["modal", "--measured", str(session_diff_high), "--calibrate-gravity",
                 "--json"]) == 0
    modal = json.loads(capsys.readouterr().out)
    text = json.dumps(modal, ensure_ascii=False)
    assert "diff ×0.96" in text and "static gravity scaled to 1 g" in text
    assert main(["tune", "--recording", str(session_diff_high), "--calibrate-gravity"]) == 0
    tuned = capsys.readouterr().out
    assert "diff ×0.96" in tuned, tuned[:600]
