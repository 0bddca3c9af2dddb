"""A file timed by the clock: every note and stretch is printed in seconds from the record's
start, the base of --start/--end; the clock time is kept only as a label."""

from __future__ import annotations

import json

import numpy as np
import pytest

from tuktuk_tui.cli import main

G0 = 9.80665
FS = 100.0
START = 14 * 3600 + 3 * 60 + 21.25  # 14:03:21.250


@pytest.fixture
def clock_file(tmp_path):
    """40 s at 100 Hz, clock HH:MM:SS.fff from 14:03:21.250, nothing logged from 15 s to 17 s."""
    rng = np.random.default_rng(0)
    t = np.arange(int(40 * FS)) / FS
    t = t[(t < 15.0) | (t >= 17.0)]
    rows = ["time,ax,ay,az"]
    for ti in t:
        s = START + ti
        rows.append(f"{int(s // 3600):02d}:{int(s % 3600 // 60):02d}:{s % 60:06.3f},"
                    f"{rng.normal(0, 0.3):.4f},{rng.normal(0, 0.3):.4f},"
                    f"{G0 + rng.normal(0, 0.5):.4f}")
    path = tmp_path / "clock.csv"
    path.write_text("\n".join(rows) + "\n")
    return path


def test_stretches_and_gaps_are_seconds_from_the_start_with_the_clock_as_label(clock_file,
                                                                               capsys):
    assert main(["analyze", str(clock_file), "--json"]) == 0
    doc = json.loads(capsys.readouterr().out)
    assert "clock 14:03:21.250" in doc["input"]["time_source"]
    text = json.dumps(doc, ensure_ascii=False)
    assert "50601" not in text and "50618" not in text  # seconds of the day
    gap = next(w for w in doc["warnings"] if "cut out" in w)
    assert "at 15.0 s from the record's start" in gap
    notes = " ".join(doc["spectra"]["notes"])
    assert "0.0–15.0 s" in notes and "17.0–40.0 s" in notes, notes


def test_start_and_end_use_the_same_base_as_the_printed_stretches(clock_file, capsys):
    assert main(["analyze", str(clock_file), "--start", "5", "--end", "30"]) == 0
    out = capsys.readouterr().out
    assert "5.0–15.0 s" in out and "17.0–30.0 s" in out, out
    assert "record: 23.0 s" in out or "record: 24.0 s" in out
