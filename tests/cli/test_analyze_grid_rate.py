"""A sample clock with a few lost frames keeps its own rate in ``tuktuk analyze``.

About 80 single lost frames (8 ms intervals) in a 250 Hz recording pull the mean interval up;
the record stays at 250 Hz (not "resampled to 249 Hz"), so its laps match the report's.
"""

from __future__ import annotations

import json
import subprocess
import sys

import numpy as np


def _write_grid_file(path, fs=250.0, seconds=40.0, lost_every=60, gap=(20.0, 21.0)):
    rng = np.random.default_rng(7)
    t = np.arange(int(seconds * fs)) / fs
    keep = np.ones(t.size, bool)
    keep[::lost_every] = False  # single lost frames: one 8 ms interval each (1.7 % of rows)
    keep[(t >= gap[0]) & (t < gap[1])] = False  # a 1 s radio dropout, cut as a gap
    t = t[keep]
    z = 9.81 + 0.5 * np.sin(2 * np.pi * 1.1 * t) + rng.normal(0, 0.2, t.size)
    x = rng.normal(0, 0.1, t.size)
    y = rng.normal(0, 0.1, t.size)
    with open(path, "w") as fh:
        fh.write("t_s,ax,ay,az\n")
        for row in zip(t, x, y, z):
            fh.write("%.6f,%.5f,%.5f,%.5f\n" % row)


def test_lost_frames_do_not_lower_the_rate(tmp_path):
    f = tmp_path / "grid.csv"
    _write_grid_file(f)
    before = f.read_bytes()
    out = subprocess.run([sys.executable, "-m", "tuktuk_tui", "analyze", str(f), "--json"],
                         capture_output=True, text=True, timeout=120)
    assert out.returncode == 0, out.stderr
    rep = json.loads(out.stdout)
    # 250 Hz, not 246 Hz (the mean of intervals with 1.7 % doubled ones, rounded)
    assert rep["preprocessing"]["fs_hz"] == 250.0
    assert f.read_bytes() == before


def test_fs_below_the_records_rate_is_refused(tmp_path):
    """Seen: the bus file (51 Hz) at --fs 20 was spline-resampled without an anti-alias filter:
    a_wx rose from 0.279 to 0.328 m/s² (power above 10 Hz folded into the band), exit 0."""
    f = tmp_path / "grid.csv"
    _write_grid_file(f)
    out = subprocess.run([sys.executable, "-m", "tuktuk_tui", "analyze", str(f), "--fs", "50"],
                         capture_output=True, text=True, timeout=120)
    assert out.returncode == 2, out.stdout
    err = out.stderr.strip().splitlines()
    assert len(err) == 1 and "below the record's own rate" in err[0], out.stderr
    ok = subprocess.run([sys.executable, "-m", "tuktuk_tui", "analyze", str(f), "--fs", "250"],
                        capture_output=True, text=True, timeout=120)
    assert ok.returncode == 0, ok.stderr


def test_a_regular_clock_with_lost_frames_is_not_called_irregular(tmp_path):
    """Seen on a 250 Hz session with a link loss: "WARNING: sampling is irregular (dt median
    4.00 ms, std 18.66 ms, 5-95 % 4.0-4.0 ms ...)" -- the std was the gaps, already cut."""
    f = tmp_path / "grid.csv"
    _write_grid_file(f)
    out = subprocess.run([sys.executable, "-m", "tuktuk_tui", "analyze", str(f), "--json"],
                         capture_output=True, text=True, timeout=120)
    assert out.returncode == 0, out.stderr
    rep = json.loads(out.stdout)
    assert not any("irregular" in w for w in rep["warnings"]), rep["warnings"]
    assert any("gaps longer than" in w for w in rep["warnings"])  # the 1 s gap stays a warning
    # 1 row in 60 lost, minus those inside the 1 s gap: each a short gap, interpolated.
    note = next(n for n in rep["preprocessing"]["notes"] if n.startswith("sample clock regular"))
    assert "short gaps" in note
