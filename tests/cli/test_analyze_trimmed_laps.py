"""``tuktuk analyze SESSION --start/--end`` never shows a trimmed lap as the lap.

A lap that is only partly inside the window is not given the numbers of its part inside (they
differ from ``--lap N``), and the laps outside it are said to be outside the window, not
blamed on the manifest's times.
"""

from __future__ import annotations

import json
import subprocess
import sys

import numpy as np

FS = 250.0


def _session(new_session, root):
    n = int(60 * FS)
    t = np.arange(n) / FS
    rng = np.random.default_rng(8)
    seat = np.column_stack([rng.normal(0, .1, n), rng.normal(0, .1, n),
                            9.81 + 0.4 * np.sin(2 * np.pi * 1.1 * t) + rng.normal(0, .2, n)])
    s = new_session(root, "qa-trim", t, seat)
    for run, (a, b) in enumerate([(2.0, 28.0), (30.0, 58.0)], start=1):
        s.start_lap(20, run, t=a)
        s.end_lap(b)
    s.close()
    return s.path


def test_laps_cut_by_the_trim_are_not_evaluated(tmp_path, new_session):
    rec = _session(new_session, tmp_path)
    res = subprocess.run([sys.executable, "-m", "tuktuk_tui", "analyze", str(rec), "--start",
                          "0", "--end", "40", "--json"], capture_output=True, text=True,
                         timeout=120)
    assert res.returncode == 0, res.stderr
    laps = {r["id"]: r for r in json.loads(res.stdout)["laps"]}
    assert "error" not in laps[1]  # 2-28 s: wholly inside 0-40 s
    assert abs(laps[1]["duration_s"] - 26.0) < 0.01
    assert "--start/--end" in laps[2]["error"]  # 30-58 s: cut at 40 s
    assert "manifest" not in laps[2]["error"]
