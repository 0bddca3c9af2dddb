"""The comfort table's caption agrees with its method text and docs/method.md.

Both say how gravity was removed (projected out once for the whole recording), so a reviewer
can tell which pipeline the numbers came from.
"""

from __future__ import annotations

import subprocess
import sys

import numpy as np

FS = 250.0
G0 = 9.80665


def _session(new_session, root):
    n = int(40 * FS)
    t = np.arange(n) / FS
    rng = np.random.default_rng(3)
    seat = np.column_stack([rng.normal(0, .1, n), rng.normal(0, .1, n),
                            G0 + 0.4 * np.sin(2 * np.pi * 1.1 * t) + rng.normal(0, .2, n)])
    diff = np.column_stack([rng.normal(0, .1, n), rng.normal(0, .1, n),
                            G0 + 2.0 * np.sin(2 * np.pi * 9.5 * t) + rng.normal(0, .5, n)])
    s = new_session(root, "qa-caption", t + 1.0, seat, diff)
    s.start_lap(20, 1, t=2.0)
    s.end_lap(38.0)
    s.close()
    return s.path


def test_comfort_caption_says_gravity_is_projected_once(tmp_path, new_session, repo_dir):
    rec = _session(new_session, tmp_path / "rec")
    out = tmp_path / "rep"
    res = subprocess.run([sys.executable, "-m", "tuktuk_tui", "report", str(rec), "--out",
                          str(out), "--format", "md"], capture_output=True, text=True, timeout=300)
    assert res.returncode == 0, res.stderr
    md = (out / "report.md").read_text(encoding="utf-8")
    caption = next(line for line in md.splitlines()
                   if line.startswith("*Comfort of the whole recording and per lap"))
    assert "each stretch on its own measured vertical" not in caption
    assert "once" in caption and "whole recording" in caption
    method = " ".join((repo_dir / "docs" / "method.md").read_text(encoding="utf-8").split())
    assert "gravity is removed once for the whole recording" in method
