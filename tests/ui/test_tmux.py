"""End to end in a real terminal: ``tuktuk`` in tmux at 80×24 connects to ``tuktuk simulate``,
records one lap with segments through keys sent to the terminal, and leaves a session folder
on disk with that lap."""

from __future__ import annotations

import json
import os
import re
import shutil
import subprocess
import sys
import time
from pathlib import Path

import pytest

IN_CI = os.environ.get("CI", "").lower() in {"1", "true", "yes"}


def _require_tmux() -> None:
    # tests/conftest.py's require_tool, copied (importlib mode): skip locally, fail in CI.
    if shutil.which("tmux") is None:
        if IN_CI:
            pytest.fail("missing tool: tmux")
        pytest.skip("missing tool: tmux")


def _poll(condition, timeout: float, what: str, screen=None):
    deadline = time.monotonic() + timeout
    while True:
        value = condition()
        if value:
            return value
        if time.monotonic() > deadline:
            shown = f"; the terminal shows:\n{screen()}" if screen else ""
            raise AssertionError(f"timed out after {timeout:.0f} s waiting for {what}{shown}")
        time.sleep(0.1)


def test_tmux_records_a_lap_with_segments(tmp_path):
    _require_tmux()
    tuktuk = Path(sys.executable).with_name("tuktuk")
    recordings = tmp_path / "recordings"
    session = f"tuktuk-test-{os.getpid()}"
    sim = subprocess.Popen([str(tuktuk), "simulate", "--seed", "3"], stdout=subprocess.PIPE,
                           stderr=subprocess.DEVNULL, text=True)
    tmux = ["tmux", "-L", session]
    try:
        port = sim.stdout.readline().strip()
        assert port.startswith("/dev/"), port
        env = f"TERM=xterm-256color COLUMNS=80 LINES=24"
        subprocess.run(tmux + ["new-session", "-d", "-s", session, "-x", "80", "-y", "24",
                               f"env {env} {tuktuk} --recordings {recordings}"], check=True)

        def screen() -> str:
            out = subprocess.run(tmux + ["capture-pane", "-p", "-t", session],
                                 capture_output=True, text=True)
            return out.stdout

        def keys(*k: str) -> None:
            subprocess.run(tmux + ["send-keys", "-t", session, *k], check=True)

        _poll(lambda: "Detected ports" in screen(), 20, "the connect screen", screen)
        keys("/")
        # the path field has focus when the footer no longer offers the screen's letter keys
        _poll(lambda: "v Virtual" not in screen(), 10, "the path field to take focus", screen)
        keys("-l", port)
        _poll(lambda: port in screen(), 10, "the typed port", screen)
        keys("Enter")
        _poll(lambda: "link streaming" in screen() and re.search(r"\b2\d\d fr/s", screen()), 20,
              "the live screen streaming at about 250 frames/s", screen)
        keys("l")
        _poll(lambda: "LAP 20 km/h run 1" in screen(), 10, "the lap to start", screen)
        for expected in ("1. straight 1", "2. left curve 1", "3. straight 2"):
            keys("Space")
            _poll(lambda: expected in screen(), 10, f"segment {expected}", screen)
        keys("u")
        _poll(lambda: "mark straight 2 removed" in screen(), 10, "undo", screen)
        keys("4")
        _poll(lambda: "4. uphill turn 1" in screen(), 10, "digit jump", screen)
        keys("e")
        _poll(lambda: "ended:" in screen(), 10, "the lap to end", screen)
        text = screen()
        assert all(len(line) <= 80 for line in text.splitlines())
        keys("d")
        _poll(lambda: "Detected ports" in screen(), 10, "back on the connect screen", screen)
        keys("C-q")
        _poll(lambda: subprocess.run(tmux + ["has-session", "-t", session],
                                     capture_output=True).returncode != 0, 10, "tuktuk to quit")
    finally:
        subprocess.run(tmux + ["kill-server"], capture_output=True)
        sim.terminate()
        sim.wait(5)

    folders = [p for p in recordings.iterdir() if p.is_dir()]
    assert len(folders) == 1
    manifest = json.loads((folders[0] / "manifest.json").read_text())
    assert manifest["status"] == "closed"
    (lap,) = manifest["laps"]
    assert (lap["speed_kmh"], lap["run"], lap["distance_m"]) == (20.0, 1, 700.0)
    assert [m["name"] for m in lap["segments"]] == ["straight 1", "left curve 1", "uphill turn 1"]
    times = [lap["t_start"]] + [m["t"] for m in lap["segments"]] + [lap["t_end"]]
    assert times == sorted(times) and lap["t_end"] > lap["t_start"]
    rows = (folders[0] / "samples.csv").read_text().splitlines()
    assert rows[0].startswith("seq,t_s,seat_x") and len(rows) - 1 == manifest["frames"] > 100
    assert (folders[0] / "raw.bin").stat().st_size >= 24 * manifest["frames"]
