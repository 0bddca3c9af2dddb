"""A NaN in a session's samples.csv is named as such by ``tuktuk analyze``.

The line says which value is not a number, rather than a mean acceleration of "nan g" that
sends the user to check --units/--range-g.
"""

from __future__ import annotations

import subprocess
import sys

import numpy as np

FS = 250.0


def test_nan_in_session_samples_is_reported_as_nan(tmp_path, new_session):
    n = int(5 * FS)
    t = np.arange(n) / FS
    rng = np.random.default_rng(6)
    acc = np.column_stack([rng.normal(0, .1, n), rng.normal(0, .1, n), 9.81 + rng.normal(0, .3, n)])
    s = new_session(tmp_path, "qa-nan", t, acc)
    s.close()
    csv = s.path / "samples.csv"
    lines = csv.read_text(encoding="utf-8").splitlines()
    cells = lines[100].split(",")
    cells[4] = "nan"  # seat_z of one row
    lines[100] = ",".join(cells)
    csv.write_text("\n".join(lines) + "\n", encoding="utf-8")
    before = csv.read_bytes()
    res = subprocess.run([sys.executable, "-m", "tuktuk_tui", "analyze", str(s.path)],
                         capture_output=True, text=True, timeout=120)
    assert res.returncode == 2, res.stdout
    err = res.stderr.strip().splitlines()
    assert len(err) == 1 and "NaN" in err[0] and "--units" not in err[0], res.stderr
    assert csv.read_bytes() == before
