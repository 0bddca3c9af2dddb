"""Per-lap clipping marks: ``tuktuk analyze`` (text and JSON) and ``tuktuk report`` say which
laps hold clipped samples, per sensor, with their count and share of the lap's time.

The session has three 20 s laps; only lap 2 holds a seat plateau at the +4 g rail of its ±4 g
seat sensor, so only lap 2's figures are lower bounds.
"""

from __future__ import annotations

import csv
import json

import numpy as np
import pytest

from tests.support import session_with_samples
from tuktuk_tui.cli import main

FS = 250.0
G0 = 9.80665
#: Seat samples held at +4 g inside lap 2 (24-44 s).
PLATEAU = 40
LAPS = ((2.0, 22.0), (24.0, 44.0), (46.0, 66.0))


@pytest.fixture(scope="module")
def session(tmp_path_factory):
    n = int(70 * FS)
    t = np.arange(n) / FS
    rng = np.random.default_rng(3)
    seat = np.column_stack([rng.normal(0, .3, n), rng.normal(0, .3, n),
                            G0 + 1.5 * np.sin(2 * np.pi * 1.3 * t) + rng.normal(0, .4, n)])
    diff = np.column_stack([rng.normal(0, .5, n), rng.normal(0, .5, n),
                            G0 + 2.0 * np.sin(2 * np.pi * 9.0 * t) + rng.normal(0, .5, n)])
    i = int(32 * FS)
    seat[i:i + PLATEAU, 2] = 4 * G0
    s = session_with_samples(tmp_path_factory.mktemp("rec"), "lap-clip", t, seat, diff,
                             range_g=4)
    for run, (a, b) in enumerate(LAPS, start=1):
        s.start_lap(20, run, t=a)
        s.end_lap(b)
    s.close()
    return s.path


def _run(capsys, *args):
    code = main([str(a) for a in args])
    out, err = capsys.readouterr()
    assert code == 0, err
    return out


def _lap_lines(text: str) -> dict[int, str]:
    """The lap table's rows by lap id."""
    lines = text.splitlines()
    head = next(i for i, line in enumerate(lines) if line.startswith("laps (seat;"))
    rows = {}
    for line in lines[head + 2:]:
        cells = line.split()
        if not cells or not cells[0].isdigit():
            break
        rows[int(cells[0])] = line
    return rows


def test_analyze_marks_only_the_clipped_lap(session, capsys):
    out = _run(capsys, "analyze", session)
    header = next(line for line in out.splitlines() if line.lstrip().startswith("lap  km/h"))
    # Cells are right-aligned under their heading (headings and cells may hold spaces).
    end = header.index("clipped") + len("clipped")
    rows = _lap_lines(out)
    assert sorted(rows) == [1, 2, 3]
    cell = {lap: line[end - 9:end].strip() for lap, line in rows.items()}
    assert cell == {1: "-", 2: "seat", 3: "-"}
    notes = [line for line in out.splitlines() if line.startswith("  clipped: lap")]
    assert len(notes) == 1
    assert notes[0] == (f"  clipped: lap 2: seat {PLATEAU} samples (0.8 % of the time) at the "
                        "rail: the seat figures (a_w, MTVV, VDV, a_v, crest factor, peak) are "
                        "lower bounds")


def test_analyze_json_counts_the_clipped_samples_per_lap(session, capsys):
    laps = {r["id"]: r for r in json.loads(_run(capsys, "analyze", session, "--json"))["laps"]}
    assert laps[1]["clipped"] == [] and laps[3]["clipped"] == []
    (seat,) = laps[2]["clipped"]
    assert seat["sensor"] == "seat" and seat["n_samples"] == PLATEAU
    assert seat["time_s"] == pytest.approx(PLATEAU / FS, rel=1e-6)
    assert seat["share"] == pytest.approx(PLATEAU / FS / laps[2]["duration_s"], rel=1e-3)


def test_analyze_one_lap_warns_only_on_the_clipped_lap(session, capsys):
    out = _run(capsys, "analyze", session, "--lap", "2")
    assert (f"  WARNING: lap 2: clipped: seat {PLATEAU} samples (0.8 % of the time) at the rail: "
            "the seat figures (a_w, MTVV, VDV, a_v, crest factor, peak) are lower bounds"
            ) in out.splitlines()
    assert "lap 1: clipped" not in _run(capsys, "analyze", session, "--lap", "1")
    data = json.loads(_run(capsys, "analyze", session, "--lap", "2", "--json"))
    (seat,) = data["lap_clipped"]
    assert (seat["sensor"], seat["n_samples"]) == ("seat", PLATEAU)
    assert json.loads(_run(capsys, "analyze", session, "--lap", "3", "--json"))[
        "lap_clipped"] == []
    # Trimmed to the lap's first 5 s (24-29 s), the plateau at 32 s is outside.
    data = json.loads(_run(capsys, "analyze", session, "--lap", "2", "--end", "5", "--json"))
    assert data["lap_clipped"] == []


def test_report_lap_table_says_which_lap_is_clipped(session, capsys, tmp_path):
    out_dir = tmp_path / "bundle"
    _run(capsys, "report", session, "--out", out_dir, "--format", "md,json,csv")
    report = json.loads((out_dir / "report.json").read_text(encoding="utf-8"))["report"]
    laps = {r["lap_id"]: r for r in report["comfort"]["rows"] if r["scope"] == "lap"}
    assert laps[1]["clipping"] == [] and laps[3]["clipping"] == []
    (seat,) = laps[2]["clipping"]
    assert (seat["sensor"], seat["n_samples"]) == ("seat", PLATEAU)
    assert seat["share"] == pytest.approx(PLATEAU / 20.0 / FS, rel=1e-2)
    assert any(w.startswith(f"lap 2: clipped: seat {PLATEAU} samples") and "lower bounds" in w
               for w in report["warnings"])
    assert not any(w.startswith(("lap 1: clipped", "lap 3: clipped")) for w in report["warnings"])
    with open(out_dir / "tables" / "comfort.csv", newline="", encoding="utf-8") as fh:
        table = [r for r in csv.DictReader(fh) if r["scope"] == "lap"]
    cells = {int(r["lap"]): r["clipped_lower_bound"] for r in table}
    assert cells == {1: "no", 2: f"seat {PLATEAU} samples (0.8 % of the time)", 3: "no"}
    md = (out_dir / "report.md").read_text(encoding="utf-8")
    assert "clipped (figures are lower bounds)" in md
    row2 = next(line for line in md.splitlines() if line.startswith("| lap | 2 |"))
    assert f"seat {PLATEAU} samples" in row2
    row1 = next(line for line in md.splitlines() if line.startswith("| lap | 1 |"))
    assert "samples (" not in row1
    quality = {q["lap_id"]: q for q in report["data_quality"]["laps"]}
    assert {k: q["clipped_samples"] for k, q in quality.items()} == {None: PLATEAU, 1: 0,
                                                                     2: PLATEAU, 3: 0}
    assert quality[2]["clipping"] == laps[2]["clipping"]


def test_report_checks_each_sensor_against_its_own_range(tmp_path):
    """The ±16 g differential's 6.4 g wheel peaks are not clipping at the seat's ±4 g."""
    from analysis.report.build import build_report
    from tests.support.synth_report import write_session
    from tuktuk_tui.recording.loader import report_data

    folder = write_session(tmp_path / "ranges", lap_s=25.0, speeds=(20,), runs=(1, 2))
    data = report_data(folder)
    assert abs(data.diff[:, 2] - G0).max() > 4 * G0  # beyond the seat's range, inside its own
    report = build_report(data)
    assert [q.clipped_samples for q in report.data_quality.laps] == [0, 0, 0]
    assert all(r.clipping == () for r in report.comfort.rows)
    assert not any("clipped" in w for w in report.warnings)
