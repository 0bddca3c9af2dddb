"""``--lap N`` on a recording whose manifest is damaged says so, in one line, exit 2.

"no lap 1 in REC; laps: none" would hide that the manifest is the problem: the line names the
damaged manifest.
"""

from __future__ import annotations

import subprocess
import sys

import numpy as np
import pytest

FS = 250.0


def _damaged(new_session, root):
    n = int(10 * FS)
    t = np.arange(n) / FS
    rng = np.random.default_rng(2)
    acc = np.column_stack([rng.normal(0, .1, n), rng.normal(0, .1, n), 9.81 + rng.normal(0, .3, n)])
    s = new_session(root, "qa-damaged", t, acc)
    s.start_lap(20, 1, t=1.0)
    s.end_lap(9.0)
    s.close()
    (s.path / "manifest.json").write_text('{"format": "tuktuk-session", garb', encoding="utf-8")
    return s.path


@pytest.mark.parametrize("argv", [["analyze"], ["export", "--out", "-"]])
def test_lap_of_a_damaged_manifest_names_the_manifest(tmp_path, argv, new_session):
    rec = _damaged(new_session, tmp_path)
    before = {p.name: p.read_bytes() for p in rec.iterdir()}
    res = subprocess.run([sys.executable, "-m", "tuktuk_tui", argv[0], str(rec), "--lap", "1",
                          *argv[1:]], capture_output=True, text=True, timeout=120)
    assert res.returncode == 2
    err = [line for line in res.stderr.splitlines() if "error" in line]
    assert len(err) == 1 and "Traceback" not in res.stderr, res.stderr
    assert "manifest.json is damaged" in err[0], err[0]
    assert "laps: none" not in err[0]
    assert {p.name: p.read_bytes() for p in rec.iterdir()} == before


def test_export_of_an_empty_recording_is_refused(tmp_path):
    """Seen: an empty samples.csv exported as '0 samples written', exit 0, a header-only CSV."""
    from tuktuk_tui.recording.session import Session

    s = Session.create(tmp_path / "rec", "qa-empty", created="2026-01-05T10:00:00Z",
                       device={"rate_hz": 250, "range_g": 4})
    s.close()
    before = {p.name: p.read_bytes() for p in s.path.iterdir()}
    out = tmp_path / "out.csv"
    res = subprocess.run([sys.executable, "-m", "tuktuk_tui", "export", str(s.path), "--out",
                          str(out)], capture_output=True, text=True, timeout=120)
    assert res.returncode == 2, res.stdout
    err = res.stderr.strip().splitlines()
    assert len(err) == 1 and "no samples" in err[0], res.stderr
    assert not out.exists()
    assert {p.name: p.read_bytes() for p in s.path.iterdir()} == before


def test_export_of_a_lap_inside_a_gap_is_refused(tmp_path, new_session):
    """Seen: a lap marked inside a 3.4 s link loss exported as '0 samples written', exit 0."""
    n = int(20 * FS)
    t = np.arange(n) / FS
    keep = (t < 5.0) | (t >= 9.0)
    acc = np.column_stack([np.zeros(n), np.zeros(n), np.full(n, 9.81)])
    s = new_session(tmp_path / "rec", "qa-gap-lap", t, acc, keep=keep)
    s.add_gap(5.0, 9.0, int((~keep).sum()), "link lost")
    s.start_lap(20, 1, t=6.0)
    s.end_lap(8.0)
    s.close()
    out = tmp_path / "lap1.csv"
    res = subprocess.run([sys.executable, "-m", "tuktuk_tui", "export", str(s.path), "--lap", "1",
                          "--out", str(out)], capture_output=True, text=True, timeout=120)
    assert res.returncode == 2, res.stdout
    err = res.stderr.strip().splitlines()
    assert len(err) == 1 and "holds no samples" in err[0], res.stderr
    assert not out.exists() and not list(tmp_path.glob(".lap1.csv*"))


@pytest.mark.parametrize("laps", ["x", [{"id": 1, "speed_kmh": 20, "run": 1, "t_start": None,
                                         "t_end": None, "segments": [{"name": "s", "t": "q"}]}],
                                  [{"id": 1, "speed_kmh": "abc", "t_start": 1, "t_end": 2}]])
@pytest.mark.parametrize("argv", [["analyze", "--lap", "1"], ["export", "--list"],
                                  ["export", "--out", "OUT"]])
def test_malformed_lap_entries_are_one_line_not_an_internal_error(tmp_path, laps, argv, new_session):
    """Seen: valid JSON with "laps": "x", a lap whose t_start is null or a lap without
    segments gave 'internal error: TypeError/KeyError' (exit 1) in analyze, export and tune."""
    import json

    rec = _damaged(new_session, tmp_path)
    (rec / "manifest.json").write_text(json.dumps({
        "format": "tuktuk-session", "version": 1, "name": "qa", "laps": laps, "gaps": [],
        "device": {"rate_hz": 250, "range_g": 4}}), encoding="utf-8")
    before = {p.name: p.read_bytes() for p in rec.iterdir()}
    argv = [str(tmp_path / "out.csv") if a == "OUT" else a for a in argv]
    res = subprocess.run([sys.executable, "-m", "tuktuk_tui", argv[0], str(rec), *argv[1:]],
                         capture_output=True, text=True, timeout=120)
    assert "internal error" not in res.stderr and "Traceback" not in res.stderr, res.stderr
    assert res.returncode in (0, 2), res.stderr
    assert "malformed" in res.stderr or "not a list" in res.stderr, res.stderr
    assert {p.name: p.read_bytes() for p in rec.iterdir()} == before
