"""``tuktuk modal`` and ``tuktuk tune`` end to end: --json, parameter files, recordings, errors."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from analysis.parameters import quarter_car_preset
from analysis.quarter_car import G0, simulate
from analysis.road import iso8608_profile
from tuktuk_tui.cli import main
from tuktuk_tui.device.decoder import SampleBlock
from tuktuk_tui.recording.session import Session


def run_cli(capsys, *argv):
    try:
        code = main(list(argv))
    except SystemExit as exc:  # argparse errors
        code = exc.code
    out = capsys.readouterr()
    return code, out.out, out.err


@pytest.fixture(scope="module")
def field_session(tmp_path_factory):
    """A recorded straight run (simulated field car, class C at 40 km/h, 600 s at 250 Hz)."""
    p = quarter_car_preset("field")
    fs = 250.0
    road = iso8608_profile("C", 40, 600, fs, seed=21)
    r = simulate(p, road.z, fs)
    n = r.t.size
    rng = np.random.default_rng(21)
    seat = np.zeros((n, 3))
    diff = np.zeros((n, 3))
    seat[:, :2] = rng.normal(0, 0.05, (n, 2))
    diff[:, :2] = rng.normal(0, 0.05, (n, 2))
    seat[:, 2] = G0 + r.body_acceleration + rng.normal(0, 0.02, n)
    diff[:, 2] = G0 + r.wheel_acceleration + rng.normal(0, 0.02, n)
    root = tmp_path_factory.mktemp("recordings")
    session = Session.create(root, "straight", folder="straight-run")
    session.write_samples(SampleBlock(np.arange(n, dtype=np.int64), 3.0 + r.t, seat, diff,
                                      np.full(n, 3, np.uint8)))
    lap = session.start_lap(40.0, 1, 3.0 + 100.0)
    session.end_lap(3.0 + 400.0)
    session.close()
    return Path(session.path), p, lap


def test_modal_json_preset(capsys):
    code, out, err = run_cli(capsys, "modal", "normal", "--json")
    assert code == 0 and err == ""
    data = json.loads(out)
    assert data["validation"]["passed"] is False
    assert round(data["bounce_pitch_modes"]["omega"][1], 5) == 1.71824
    assert any(r["quantity"].startswith("ξs") for r in data["comparisons"])


def test_modal_text_and_measured_hz(capsys):
    code, out, _ = run_cli(capsys, "modal", "field", "--measured-hz", "1.1,9.9")
    assert code == 0 and "PASS" in out and "Bounce-pitch" in out
    code, _, err = run_cli(capsys, "modal", "field", "--measured-hz", "1.1")
    assert code == 2 and len(err.strip().splitlines()) == 1


def test_modal_measured_recording_identifies_the_car(capsys, field_session):
    path, p, _ = field_session
    code, out, err = run_cli(capsys, "modal", "field", "--measured", str(path), "--speed", "40",
                             "--json")
    assert code == 0, err
    data = json.loads(out)
    fit = data["identification"]
    assert abs(fit["k_s"] / p.k_s - 1) < 0.05 and abs(fit["C_s"] / p.C_s - 1) < 0.05
    assert abs(fit["k_t"] / p.k_t - 1) < 0.05
    body, wheel = (r[0] for r in data["validation"]["measured_hz"])
    assert abs(body / 1.12 - 1) < 0.1 and abs(wheel / 9.97 - 1) < 0.1
    assert [f["name"] for f in data["figures"]] == ["free_response", "transmissibility"]
    assert data["validation"]["passed"] is True


def test_tune_on_recorded_lap(capsys, field_session, tmp_path):
    path, _, lap = field_session
    code, out, err = run_cli(capsys, "tune", "field", "--recording", str(path), "--lap", str(lap),
                             "--json", "--plots", str(tmp_path / "figs"))
    assert code == 0, err
    data = json.loads(out)
    assert len(data["tables"]) == 2
    assert "recorded" in data["tables"][0]["input_description"]
    assert "class C" in data["tables"][1]["input_description"]
    for name in ("bode", "psd", "surface_peak", "surface_aw"):
        png = tmp_path / "figs" / f"{name}.png"
        assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_tune_text_synthetic(capsys):
    code, out, _ = run_cli(capsys, "tune", "normal", "--speed", "20", "--road", "D")
    assert code == 0
    assert "paper (eq. 38)" in out and "full quadratic" in out and "ω0 = 35.543" in out


@pytest.mark.parametrize("content,suffix,fragment", [
    ('k_s = "-1 N/m"\nbase = "normal"\n', ".toml", "impossible"),
    ('{"quarter_car": {"k_s": "3 kg", "base": "normal"}}', ".json", "stiffness unit"),
    ("not = [toml", ".toml", "not valid TOML"),
    ("k_s = 1", ".yaml", "unknown parameter file type"),
])
def test_bad_parameter_files_exit_2_with_one_line(capsys, tmp_path, content, suffix, fragment):
    f = tmp_path / f"car{suffix}"
    f.write_text(content)
    for command in ("modal", "tune"):
        code, out, err = run_cli(capsys, command, str(f))
        assert code == 2 and out == ""
        lines = err.strip().splitlines()
        assert len(lines) == 1 and fragment in lines[0], lines


def test_good_parameter_file(capsys, tmp_path):
    f = tmp_path / "car.toml"
    f.write_text('[quarter_car]\nname = "mine"\nbase = "field"\nC_s = "1.2 kN*s/m"\n')
    code, out, _ = run_cli(capsys, "modal", str(f), "--json")
    assert code == 0
    data = json.loads(out)
    assert data["quarter_car"]["C_s"] == 1200.0 and data["quarter_car"]["name"] == "mine"


def test_missing_things_exit_2(capsys, tmp_path):
    assert run_cli(capsys, "modal", "no-such-preset")[0] == 2
    assert run_cli(capsys, "modal", "field", "--measured", str(tmp_path / "nothing"))[0] == 2
    assert run_cli(capsys, "tune", "field", "--road", "Z")[0] == 2
    assert run_cli(capsys, "tune", "field", "--band", "8,4")[0] == 2


def test_console_script_json_only_on_stdout(repo_dir):
    out = subprocess.run([sys.executable, "-m", "tuktuk_tui", "modal", "table1", "--json"],
                         capture_output=True, text=True, cwd=repo_dir, timeout=120)
    assert out.returncode == 0
    json.loads(out.stdout)
