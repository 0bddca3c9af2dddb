"""``tuktuk report``: bad inputs give one clear line and exit 2; good input writes the bundle."""

from __future__ import annotations

import json
import shutil
import sys

import pytest

from tests.support.synth_report import write_session

from tuktuk_tui.cli import main  # noqa: E402


@pytest.fixture(scope="module")
def session(tmp_path_factory):
    return write_session(tmp_path_factory.mktemp("rec") / "cli-synth", lap_s=22.0,
                         speeds=(20,), runs=(1, 2))


def _run(capsys, *args):
    try:
        code = main(["report", *map(str, args)])
    except SystemExit as exc:  # argparse errors
        code = exc.code
    out, err = capsys.readouterr()
    return code, out, err


def _bad(tmp_path, session, kind):
    if kind == "missing folder":
        return tmp_path / "nope"
    if kind == "a file":
        return session / "samples.csv"
    if kind == "empty folder":
        (tmp_path / "empty").mkdir()
        return tmp_path / "empty"
    folder = tmp_path / kind.replace(" ", "-")
    shutil.copytree(session, folder)
    if kind == "corrupt manifest":
        (folder / "manifest.json").write_text('{"format": "tuktuk-session", "laps": [', "utf-8")
    elif kind == "foreign manifest":
        (folder / "manifest.json").write_text('{"hello": 1}', "utf-8")
    elif kind == "missing manifest":
        (folder / "manifest.json").unlink()
    elif kind == "no samples":
        (folder / "samples.csv").write_text(
            "seq,t_s,seat_x,seat_y,seat_z,diff_x,diff_y,diff_z,flags\n", "utf-8")
    elif kind == "malformed lap":
        m = json.loads((folder / "manifest.json").read_text("utf-8"))
        m["laps"][0]["t_start"] = "soon"
        (folder / "manifest.json").write_text(json.dumps(m), "utf-8")
    return folder


@pytest.mark.parametrize("kind, words", [
    ("missing folder", "no recording at"),
    ("a file", "is a file, not a recording"),
    ("empty folder", "is not a recording"),
    ("corrupt manifest", "manifest.json is damaged"),
    ("foreign manifest", "not a tuktuk session manifest"),
    ("missing manifest", "manifest.json is missing"),
    ("no samples", "holds 0 samples"),
    ("malformed lap", "is malformed"),
])
def test_bad_recording_is_one_line_and_exit_2(capsys, tmp_path, session, kind, words):
    code, out, err = _run(capsys, _bad(tmp_path, session, kind), "--out", tmp_path / "out")
    assert code == 2
    lines = err.strip().splitlines()
    assert len(lines) == 1, err
    assert lines[0].startswith("tuktuk report: error:") and words in lines[0]
    assert "Traceback" not in err and out == ""
    assert not (tmp_path / "out").exists()


def test_unknown_format_is_rejected_before_any_work(capsys, tmp_path):
    code, out, err = _run(capsys, tmp_path / "does-not-matter", "--format", "md,docx")
    assert code == 2 and "unknown --format docx" in err and len(err.strip().splitlines()) == 1


def test_missing_argument_is_exit_2(capsys):
    code, _, err = _run(capsys)
    assert code == 2 and "RECORDING" in err


def test_json_summary_is_the_only_stdout(capsys, tmp_path, session):
    code, out, err = _run(capsys, session, "--out", tmp_path / "b", "--format", "json", "--json")
    assert code == 0, err
    summary = json.loads(out)
    assert summary["laps"] == 2 and summary["out"] == str(tmp_path / "b")
    assert str(tmp_path / "b" / "report.json") in summary["files"]
    assert not (tmp_path / "b" / "report.md").exists()  # only the formats asked for
    assert (tmp_path / "b" / "tables" / "comfort.csv").is_file()
    assert not (tmp_path / "b" / "figures").exists()


def test_default_out_is_named_after_the_recording(capsys, tmp_path, session, monkeypatch):
    monkeypatch.chdir(tmp_path)
    code, out, err = _run(capsys, session, "--format", "md")
    assert code == 0, err
    assert (tmp_path / "cli-synth-report" / "report.md").is_file()
    assert (tmp_path / "cli-synth-report" / "figures" / "comfort.png").is_file()
    assert "report of cli-synth" in out


def test_out_that_is_a_file_is_one_line_and_exit_2(capsys, tmp_path, session):
    target = tmp_path / "taken"
    target.write_text("x", "utf-8")
    code, out, err = _run(capsys, session, "--out", target, "--format", "json")
    assert code == 2 and "choose another --out" in err and len(err.strip().splitlines()) == 1


def test_help_is_the_module_docstring(capsys):
    code, out, _ = _run(capsys, "--help")
    assert code == 0
    assert "publishable report bundle" in out.lower() or "report bundle" in out
    assert "--format" in out and "SOURCE_DATE_EPOCH" in out


def test_a_sensor_never_flagged_ok_is_not_recorded(tmp_path):
    from tuktuk_tui.bundle.writer import make_report

    folder = write_session(tmp_path / "seat-only", lap_s=22.0, speeds=(20,), runs=(1,))
    lines = (folder / "samples.csv").read_text("utf-8").splitlines()
    # flags = 1: seat_ok only (protocol bit0); the differential never answered.
    rows = [lines[0]] + [line.rsplit(",", 1)[0] + ",1" for line in lines[1:]]
    (folder / "samples.csv").write_text("\n".join(rows) + "\n", "utf-8")
    report = make_report(folder, generated_at="x")
    assert report.data_quality.diff_axes == ()
    assert not report.tuning.available
    assert not report.spectra.speeds[0].unsprung_peak_hz.valid
    assert report.comfort.laps()[0].a_v.valid
