"""The data-quality section of a recording with gaps agrees with itself.

A 3.4 s link loss is reported as lost frames, not as clock jitter: the jitter r.m.s. and the
irregular-sampling check both leave the gap out (a gap counted as jitter gives an interval
std of 18656 µs, 466 % of the interval, beside a jitter of 0.0 µs).
"""

from __future__ import annotations

import json
import subprocess
import sys

import numpy as np

FS = 250.0
G0 = 9.80665


def _session(new_session, root, seconds=40.0, gap=(20.0, 23.4), lap=(2.0, 38.0)):
    rng = np.random.default_rng(4)
    n = int(seconds * FS)
    t = np.arange(n) / FS
    keep = (t < gap[0]) | (t >= gap[1])
    seat = np.column_stack([rng.normal(0, .1, n), rng.normal(0, .1, n),
                            G0 + 0.4 * np.sin(2 * np.pi * 1.1 * t) + rng.normal(0, .2, n)])
    diff = np.column_stack([rng.normal(0, .1, n), rng.normal(0, .1, n),
                            G0 + 2.0 * np.sin(2 * np.pi * 9.5 * t) + rng.normal(0, .5, n)])
    s = new_session(root, "qa-quality", t + 1.0, seat, diff, keep=keep)
    s.add_gap(gap[0] + 1.0, gap[1] + 1.0, int((~keep).sum()), "link lost")
    s.start_lap(20, 1, t=lap[0])
    s.end_lap(lap[1])
    s.close()
    return s.path


def _report_json(rec, out):
    res = subprocess.run([sys.executable, "-m", "tuktuk_tui", "report", str(rec), "--out",
                          str(out), "--format", "json"], capture_output=True, text=True,
                         timeout=300)
    assert res.returncode == 0, res.stderr
    return json.loads((out / "report.json").read_text(encoding="utf-8"))["report"]


def test_a_gap_is_not_reported_as_irregular_sampling(tmp_path, new_session):
    rep = _report_json(_session(new_session, tmp_path / "rec"), tmp_path / "rep")
    warnings = rep["warnings"]
    assert any("frames lost" in w for w in warnings), warnings  # the gap is reported ...
    assert not any("irregular sampling" in w for w in warnings), warnings  # ... not as jitter
    assert rep["data_quality"]["jitter_rms_s"] < 1e-9  # the clock itself is exact


def test_identification_is_not_valid_when_the_fit_did_not_run(tmp_path, new_session):
    # 80 s recorded (more than the 60 s the fit needs), but the one lap holds only 36 s.
    rep = _report_json(_session(new_session, tmp_path / "rec", seconds=80.0, lap=(2.0, 38.0)), tmp_path / "rep")
    assert any(w.startswith("identification not possible") for w in rep["warnings"])
    row = next(v for v in rep["data_quality"]["validity"]
               if v["metric"] == "identification (k_s, C_s, k_t)")
    assert row["valid"] is False, row
    assert "not possible" in row["reason"]


def test_a_gap_across_a_laps_start_is_counted_for_the_lap(tmp_path, new_session):
    """Seen: a lap 42.0-43.5 s starting inside a 1 s dropout (41.87-42.87 s) read 0 lost frames,
    0 gaps in the data-quality table, though 0.87 s of its 1.5 s were missing."""
    rep = _report_json(_session(new_session, tmp_path / "rec", seconds=40.0, gap=(20.0, 23.4),
                                lap=(22.0, 30.0)), tmp_path / "rep")
    lap = next(r for r in rep["data_quality"]["laps"] if r["lap_id"] == 1)
    # Device times are t + 1 s: the gap is 21.0-24.4 s, the lap 22-30 s: 2.4 s of it inside.
    assert lap["gaps"] == 1, lap
    assert abs(lap["lost_frames"] - 2.4 * FS) <= 2, lap
