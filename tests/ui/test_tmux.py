"""End to end in a real terminal: ``tuktuk`` in tmux at 80×24 connects to ``tuktuk simulate``,
records one lap with segments through keys sent to the terminal, and leaves a session folder
on disk with that lap."""

from __future__ import annotations

import json
import os
import re
import subprocess
import sys
from pathlib import Path

from tests.support import require_tool, wait_until


def test_tmux_records_a_lap_with_segments(tmp_path):
    require_tool("tmux")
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

        wait_until(lambda: "Detected ports" in screen(), timeout=20,
                   what="the connect screen", shows=screen, poll_s=0.1)
        keys("/")
        # the path field has focus when the footer no longer offers the screen's letter keys
        wait_until(lambda: "v Virtual" not in screen(), timeout=10,
                   what="the path field to take focus", shows=screen, poll_s=0.1)
        keys("-l", port)
        wait_until(lambda: port in screen(), timeout=10,
                   what="the typed port", shows=screen, poll_s=0.1)
        keys("Enter")
        wait_until(lambda: "link streaming" in screen() and re.search(r"\b2\d\d fr/s", screen()),
                   timeout=20, what="the live screen streaming at about 250 frames/s",
                   shows=screen, poll_s=0.1)
        keys("l")
        # The first lap also starts the recording (folder, lock file, manifest, each with an
        # fsync): seconds on a loaded disk before the lap panel is redrawn.
        wait_until(lambda: "LAP 20 km/h run 1" in screen(), timeout=30,
                   what="the lap to start", shows=screen, poll_s=0.1)
        for expected in ("1. straight 1", "2. left curve 1", "3. straight 2"):
            keys("Space")
            wait_until(lambda: expected in screen(), timeout=10,
                       what=f"segment {expected}", shows=screen, poll_s=0.1)
        keys("u")
        wait_until(lambda: "mark straight 2 removed" in screen(), timeout=10,
                   what="undo", shows=screen, poll_s=0.1)
        keys("4")
        wait_until(lambda: "4. uphill turn 1" in screen(), timeout=10,
                   what="digit jump", shows=screen, poll_s=0.1)
        keys("e")
        wait_until(lambda: "ended:" in screen(), timeout=10,
                   what="the lap to end", shows=screen, poll_s=0.1)
        text = screen()
        assert all(len(line) <= 80 for line in text.splitlines())
        keys("d")
        wait_until(lambda: "Detected ports" in screen(), timeout=10,
                   what="back on the connect screen", shows=screen, poll_s=0.1)
        keys("C-q")
        wait_until(lambda: subprocess.run(tmux + ["has-session", "-t", session],
                                          capture_output=True).returncode != 0,
                   timeout=10, what="tuktuk to quit", poll_s=0.1)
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
