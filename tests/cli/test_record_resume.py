"""`tuktuk record --resume`: a recording killed mid-way is continued in the same folder."""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import warnings

import numpy as np

from tuktuk_tui.cli import main
from tuktuk_tui.recording.laps import RESUMED
from tuktuk_tui.recording.session import Session, SessionWarning

from tests.support import wait_until

PY = sys.executable


def test_record_resume_continues_the_killed_recording(tmp_path):
    link = tmp_path / "ttyVIRT"
    sim = subprocess.Popen([PY, "-m", "tuktuk_tui", "simulate", "--link", str(link),
                            "--duration", "40", "--seed", "4"], stdout=subprocess.PIPE,
                           stderr=subprocess.DEVNULL, text=True)
    root = tmp_path / "rec"
    try:
        assert sim.stdout.readline().strip() == str(link)
        rec = subprocess.Popen([PY, "-m", "tuktuk_tui", "record", "--port", str(link),
                                "--root", str(root), "--session", "day"],
                               stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
        folder = wait_until(lambda: next((p for p in root.glob("*_day")
                                          if (p / "samples.csv").is_file() and
                                          (p / "samples.csv").stat().st_size > 100_000), None),
                            timeout=30.0, what="samples from the first recorder")
        os.kill(rec.pid, signal.SIGKILL)
        rec.wait(10)
        again = subprocess.run([PY, "-m", "tuktuk_tui", "record", "--port", str(link), "--root",
                                str(root), "--resume", "--duration", "3", "--json"],
                               capture_output=True, text=True, timeout=120)
    finally:
        sim.send_signal(signal.SIGTERM)
        sim.communicate(timeout=30)
    assert again.returncode == 0, again.stderr
    assert json.loads(again.stdout)["session"] == str(folder)
    assert [p for p in root.iterdir()] == [folder]
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", SessionWarning)
        session = Session.open(folder)
        block = session.samples()
    m = session.manifest
    assert m["status"] == "closed" and len(m["resumes"]) == 1
    assert m["frames"] == len(block)
    assert np.all(np.diff(block.t) > 0)  # one time axis across the junction
    resumed = [g for g in m["gaps"] if g["reason"].startswith(RESUMED)]
    assert len(resumed) == 1 and resumed[0]["t_end"] > resumed[0]["t_start"]
    # The device ran on meanwhile: the frames it sent while nobody listened are counted lost.
    assert resumed[0]["lost_frames"] > 0


def test_record_resume_with_nothing_to_continue_is_one_line(tmp_path, capsys):
    code = main(["record", "--port", "loop://", "--root", str(tmp_path), "--resume"])
    err = capsys.readouterr().err.strip()
    assert code == 2 and "no interrupted recording" in err and "\n" not in err
