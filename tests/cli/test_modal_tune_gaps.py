"""``tuktuk modal --measured`` and ``tuktuk tune --recording`` never run across a gap.

On a recording with a 3.4 s link loss and a 1 s dropout inside lap 1, one Welch estimate over
the joined rows gives 1.070 / 8.710 Hz (FAIL) where per gap-free stretch gives 1.043 / 11.0 Hz
(PASS); tune drives the quarter car per stretch too, as analyze and report do.
"""

from __future__ import annotations

import json
import subprocess
import sys

import numpy as np

FS = 250.0
G0 = 9.80665


def _gap_session(new_session, root):
    """A 250 Hz session, one lap 1-45 s, a 2 s gap at 21 s; the sensors' bias steps at the gap
    (as after a device restart), so a segment straddling the junction sees a step."""
    from scipy import signal as sg

    rng = np.random.default_rng(11)
    n = int(46 * FS)
    t = np.arange(n) / FS
    diff_z = sg.lfilter(*sg.iirpeak(9.5, 3, fs=FS), rng.normal(size=n)) * 3.0
    seat_z = sg.lfilter(*sg.iirpeak(1.1, 2, fs=FS), rng.normal(size=n)) * 0.6 \
        + 0.05 * rng.normal(size=n)
    keep = (t < 21.0) | (t >= 23.0)
    step = np.where(t >= 23.0, 4.0, 0.0)
    seat = np.column_stack([0.05 * rng.normal(size=n), 0.05 * rng.normal(size=n),
                            G0 + seat_z + step])
    diff = np.column_stack([0.1 * rng.normal(size=n), 0.1 * rng.normal(size=n),
                            G0 + diff_z + step])
    s = new_session(root, "qa-gap", t, seat, diff, keep=keep)
    s.add_gap(21.0, 23.0, int((~keep).sum()), "link lost")
    s.start_lap(20, 1, t=1.0)
    s.end_lap(45.0)
    s.close()
    return s.path


def _files(path):
    return {p.name: p.read_bytes() for p in sorted(path.iterdir()) if p.is_file()}


def _run(*argv):
    return subprocess.run([sys.executable, "-m", "tuktuk_tui", *argv], capture_output=True,
                          text=True, timeout=300)


def test_modal_measured_peaks_per_gap_free_stretch(tmp_path, new_session):
    rec = _gap_session(new_session, tmp_path)
    before = _files(rec)
    out = _run("modal", "field", "--measured", str(rec), "--lap", "1", "--json")
    assert out.returncode == 0, out.stderr
    rep = json.loads(out.stdout)
    body = rep["validation"]["measured_hz"][0][0]
    # Joined across the gap, the step at the junction puts the body peak at the 0.5 Hz edge.
    assert abs(body - 1.1) < 0.15, body
    assert "2 gap-free stretches" in rep["measured_source"]
    assert _files(rec) == before


def test_tune_recording_drives_the_model_on_one_gap_free_stretch(tmp_path, new_session):
    rec = _gap_session(new_session, tmp_path)
    before = _files(rec)
    out = _run("tune", "field", "--recording", str(rec), "--lap", "1")
    assert out.returncode == 0, out.stderr
    # The longer stretch is 23-45 s (22 s); the whole lap joined would be 42 s.
    assert "longest gap-free stretch" in out.stdout
    assert "2 stretches" in out.stdout
    assert _files(rec) == before


def test_tune_on_a_short_lap_says_what_length_it_needs(tmp_path, new_session):
    """Seen: a 7.7 s lap gave "input is 7.7 s; need at least 10.7688 s (the first 0.7688 s
    settle)" -- a limit that moves with the input (10 % of it settles), never reachable so."""
    rec = _gap_session(new_session, tmp_path)
    from tuktuk_tui.recording.session import Session

    import json

    s = Session.open(rec)
    s.start_lap(30, 1, t=30.0)
    s.end_lap(38.0)
    s.close()
    # Lap 1 ends where lap 2 starts: overlapping laps are left out of evaluation.
    manifest = json.loads((rec / "manifest.json").read_text())
    manifest["laps"][0]["t_end"] = 30.0
    (rec / "manifest.json").write_text(json.dumps(manifest))
    out = _run("tune", "field", "--recording", str(rec), "--lap", "2")
    assert out.returncode == 2, out.stdout
    err = out.stderr.strip().splitlines()
    assert len(err) == 1 and "11.2 s" in err[0] and "lap 2" in err[0], out.stderr
