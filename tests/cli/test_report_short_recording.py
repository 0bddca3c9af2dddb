"""``tuktuk report`` of a recording shorter than 1 s is refused in one line, exit 2.

A samples.csv cut to 3 rows (a truncated file) is refused like an empty one, rather than giving
a bundle in which every table says "not evaluated: record is 0.012 s long".
"""

from __future__ import annotations

import subprocess
import sys

import numpy as np

FS = 250.0


def _short(new_session, root, n):
    t = np.arange(n) / FS
    rng = np.random.default_rng(1)
    acc = np.column_stack([rng.normal(0, .1, n), rng.normal(0, .1, n), 9.81 + rng.normal(0, .3, n)])
    s = new_session(root, "qa-short", t, acc)
    s.close()
    return s.path


def test_report_of_a_fraction_of_a_second_is_refused(tmp_path, new_session):
    rec = _short(new_session, tmp_path / "rec", 100)  # 0.4 s
    before = {p.name: p.read_bytes() for p in rec.iterdir()}
    out = tmp_path / "rep"
    res = subprocess.run([sys.executable, "-m", "tuktuk_tui", "report", str(rec), "--out",
                          str(out)], capture_output=True, text=True, timeout=120)
    assert res.returncode == 2, res.stdout
    lines = res.stderr.strip().splitlines()
    assert len(lines) == 1 and "at least 1 s" in lines[0], res.stderr
    assert not out.exists()
    assert {p.name: p.read_bytes() for p in rec.iterdir()} == before


def test_report_of_two_seconds_still_works(tmp_path, new_session):
    rec = _short(new_session, tmp_path / "rec", 500)
    res = subprocess.run([sys.executable, "-m", "tuktuk_tui", "report", str(rec), "--out",
                          str(tmp_path / "rep"), "--format", "json"], capture_output=True,
                         text=True, timeout=300)
    assert res.returncode == 0, res.stderr


def test_report_of_rows_out_of_order_is_not_taken_for_short(tmp_path, new_session):
    """The 1 s check looks at the time span, not at the first and last row of the file."""
    rec = _short(new_session, tmp_path / "rec", 500)
    csv = rec / "samples.csv"
    head, *rows = csv.read_text(encoding="utf-8").splitlines()
    csv.write_text("\n".join([head] + rows[250:] + rows[:250]) + "\n", encoding="utf-8")
    res = subprocess.run([sys.executable, "-m", "tuktuk_tui", "report", str(rec), "--out",
                          str(tmp_path / "rep"), "--format", "json"], capture_output=True,
                         text=True, timeout=300)
    assert res.returncode == 0, res.stderr
