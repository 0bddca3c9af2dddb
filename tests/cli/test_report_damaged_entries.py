"""Damaged manifest entries that a report can live with give a warning that says where,
never an internal error; and ``tuktuk analyze``'s lap table says why an empty lap is empty."""

from __future__ import annotations

import json
import sys
from pathlib import Path

import pytest

from tests.support.synth_report import write_session

from tuktuk_tui.cli import main  # noqa: E402
from tuktuk_tui.bundle.writer import make_report  # noqa: E402


@pytest.fixture
def session(tmp_path):
    return write_session(tmp_path / "2026-01-05_tuk-tuk_qa", lap_s=12.0, speeds=(20,), runs=(1, 2))


def _edit(folder: Path, change) -> None:
    path = folder / "manifest.json"
    manifest = json.loads(path.read_text("utf-8"))
    change(manifest)
    path.write_text(json.dumps(manifest), encoding="utf-8")


@pytest.mark.parametrize("key, value", [("rate_hz", "abc"), ("rate_hz", -250), ("range_g", "x")])
def test_report_with_a_bad_device_number_warns_instead_of_crashing(session, tmp_path, capsys,
                                                                  key, value):
    _edit(session, lambda m: m["device"].update({key: value}))
    code = main(["report", str(session), "--out", str(tmp_path / "out"), "--format", "json"])
    cap = capsys.readouterr()
    assert code == 0, cap.err
    assert "internal error" not in cap.err
    report = json.loads((tmp_path / "out" / "report.json").read_text("utf-8"))["report"]
    assert any(f"device {key}" in w and "not a positive number" in w for w in report["warnings"])


def test_report_warning_names_the_lap_that_could_not_be_evaluated(session):
    def shorten(m):
        lap = m["laps"][0]
        lap["t_end"] = lap["t_start"] + 0.5
    _edit(session, shorten)
    report = make_report(session, generated_at="2026-01-01T00:00:00Z")
    lap_id = report.comfort.rows[1].lap_id
    assert any(w.startswith(f"lap {lap_id}: not evaluated:") and "1 s" in w
               for w in report.warnings), report.warnings
    assert not any(w.startswith("no samples") or w.startswith("record is") for w in report.warnings)


def test_analyze_lap_table_says_a_lap_without_samples_is_empty(session, capsys):
    def after_the_end(m):
        lap = m["laps"][-1]
        lap["t_start"], lap["t_end"] = lap["t_end"] + 100.0, lap["t_end"] + 130.0
    _edit(session, after_the_end)
    assert main(["analyze", str(session), "--json"]) == 0
    laps = json.loads(capsys.readouterr().out)["laps"]
    assert "no samples between" in laps[-1]["error"] and "--start" not in laps[-1]["error"]
    assert "error" not in laps[0] and laps[0]["a_w_z"] > 0


def test_analyze_leaves_out_a_lap_that_ends_before_it_starts(session, capsys):
    def backwards(m):
        lap = m["laps"][0]
        lap["t_end"] = lap["t_start"] - 5.0
    _edit(session, backwards)
    assert main(["analyze", str(session), "--json"]) == 0
    doc = json.loads(capsys.readouterr().out)
    assert 1 not in [r["id"] for r in doc["laps"]] and doc["laps"][0]["a_w_z"] > 0
    assert any(n.startswith("lap 1 (") and "before it starts" in n
               and n.endswith("left out of evaluation") for n in doc["input"]["notes"])


def _seat_only(folder: Path) -> Path:
    """Clear the diff_ok flag (protocol bit1) in every sample: the differential was not there."""
    path = folder / "samples.csv"
    lines = path.read_text("utf-8").splitlines()
    lines = lines[:1] + [row.rsplit(",", 1)[0] + ",1" for row in lines[1:]]
    path.write_text("\n".join(lines) + "\n", encoding="utf-8")
    return folder


def test_report_of_a_seat_only_recording_is_quiet_and_says_so(session, tmp_path, capsys, recwarn):
    _seat_only(session)
    code = main(["report", str(session), "--out", str(tmp_path / "out"), "--format", "md,png"])
    cap = capsys.readouterr()
    assert code == 0, cap.err
    assert "Warning" not in cap.err and cap.err.count("\n") == 0, cap.err
    assert not [w for w in recwarn.list if "legend" in str(w.message)]
    assert (tmp_path / "out" / "figures" / "psd.png").is_file()


@pytest.mark.parametrize("argv", [["tune", "field", "--recording"], ["modal", "field", "--measured"]])
def test_model_commands_refuse_a_recording_without_the_differential(session, capsys, argv):
    _seat_only(session)
    code = main([*argv, str(session)])
    cap = capsys.readouterr()
    assert code == 2, cap.err
    lines = cap.err.strip().splitlines()
    assert len(lines) == 1 and "differential sensor was not recorded" in lines[0], cap.err


@pytest.mark.parametrize("value", ["abc", -250])
def test_shocks_with_a_bad_device_rate_take_the_samples_rate_and_say_so(session, capsys, value):
    _edit(session, lambda m: m["device"].update({"rate_hz": value}))
    assert main(["shocks", str(session), "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert any("rate_hz" in n and "from the samples' time steps" in n for n in out["notes"])
