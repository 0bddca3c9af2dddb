"""Continuing an interrupted recording: one folder per field day across a crash.

A real writer (acquisition thread on a pty, a session with the plan and route, lap 1 done)
is killed with SIGKILL; the app offers ``c`` on the connect screen, continues the same
folder with the saved plan and route, the new connection joins as a "resumed" gap, and the
next lap lands in the same folder.
"""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import textwrap
from pathlib import Path

import numpy as np
import pytest
from textual.widgets import Input

from tuktuk_tui.recording.laps import RESUMED
from tuktuk_tui.recording.session import Session
from tuktuk_tui.ui.app import TuktukApp
from tuktuk_tui.ui.screens.live import LiveScreen

from tests.support import wait_for, wait_until

_WRITER = textwrap.dedent("""
    import sys, time
    from tuktuk_tui.acquire.reader import Acquisition
    from tuktuk_tui.recording.session import Session
    port, root = sys.argv[1], sys.argv[2]
    s = Session.create(root, "field", vehicle="tuktuk", port=port)
    s.update(field_plan={"plan": "20 30 x1 700m", "route": ["gate", "hill", "market"],
                         "route_name": "short"})
    acq = Acquisition(port)
    acq.start_recording(s)
    acq.start()
    while acq.latest_t() is None:
        time.sleep(0.05)
    t0 = acq.latest_t()
    s.start_lap(20, 1, t=t0)
    s.mark_segment("gate", t0)
    while acq.latest_t() < t0 + 2.0:
        time.sleep(0.05)
    s.end_lap(acq.latest_t())
    print(s.path, flush=True)
    time.sleep(600)
""")


def _crashed_session(root: Path, port: str) -> Path:
    proc = subprocess.Popen([sys.executable, "-c", _WRITER, port, str(root)],
                            stdout=subprocess.PIPE, text=True)
    try:
        folder = Path(proc.stdout.readline().strip())
        assert folder.is_dir(), folder
        wait_until(lambda: (folder / "samples.csv").stat().st_size > 40_000, timeout=30.0,
                   what="samples after lap 1")
    finally:
        os.kill(proc.pid, signal.SIGKILL)
        proc.wait(10)
        proc.stdout.close()
    return folder


@pytest.mark.filterwarnings("ignore::tuktuk_tui.recording.session.SessionWarning")
async def test_resume_after_a_crash_continues_the_same_folder(options, pty_tuktuk):
    sim = pty_tuktuk()
    root = options.recordings_dir
    folder = _crashed_session(root, sim.port)
    rows_before = len(Session.open(folder).samples())
    options.list_ports = lambda: []
    app = TuktukApp(options)
    async with app.run_test(size=(80, 24)) as pilot:
        await pilot.pause()
        offer = app.screen.query_one("#connect-resume")
        assert offer.display and folder.name in str(offer.render())
        app.screen.query_one("#path", Input).value = sim.port
        await pilot.press("c")
        await wait_for(pilot, lambda: isinstance(app.screen, LiveScreen), 10, "the live screen")
        live = app.screen
        feed = live.feed
        await wait_for(pilot, lambda: feed.ring is not None and feed.ring.total > 250, 20,
                       "a second of samples")
        assert feed.session.path == folder
        # The plan and route came back with it, and lap 1 counts as recorded.
        assert app.plan.describe() == "20, 30 km/h × 1 run × 700 m"
        assert app.route.segments == ("gate", "hill", "market")
        assert [lap["id"] for lap in feed.laps()] == [1]
        await wait_for(pilot, lambda: any(g["reason"].startswith(RESUMED) for g in json.loads(
            (folder / "manifest.json").read_text())["gaps"]), 20, "the resumed gap")
        await pilot.press("l")
        await pilot.press("space")
        total = feed.ring.total
        await wait_for(pilot, lambda: feed.ring.total > total + 500, 20, "two seconds of lap 2")
        await pilot.press("e")
        await pilot.press("d")
        await pilot.pause()
        await wait_for(pilot, lambda: not isinstance(app.screen, LiveScreen), 10, "disconnected")
        # The closed recording is no longer offered.
        assert not app.screen.query_one("#connect-resume").display
    assert [p for p in root.iterdir() if p.is_dir()] == [folder]  # one folder for the day
    session = Session.open(folder)
    m = session.manifest
    assert m["status"] == "closed" and len(m["resumes"]) == 1
    assert "is gone" in m["resumes"][0]["after"]["reason"]
    laps = m["laps"]
    assert [lap["id"] for lap in laps] == [1, 2]
    assert all(lap["t_end"] is not None for lap in laps)
    resumed = [g for g in m["gaps"] if g["reason"].startswith(RESUMED)]
    assert len(resumed) == 1
    gap = resumed[0]
    assert laps[0]["t_end"] <= gap["t_start"] < gap["t_end"] <= laps[1]["t_start"]
    block = session.samples()
    assert len(block) > rows_before
    assert np.all(np.diff(block.t) > 0)  # one time axis, never running back
    # The junction is where the samples jump: the gap's ends are the samples either side.
    k = int(np.searchsorted(block.t, gap["t_end"]))
    assert block.t[k - 1] == gap["t_start"] and block.t[k] == gap["t_end"]


async def test_tuktuk_resume_arms_the_newest_interrupted_recording(options):
    from tuktuk_tui.cli import build_parser
    from tuktuk_tui.cli.app import options_from_args

    args = build_parser(None).parse_args(["--resume", "--recordings",
                                          str(options.recordings_dir)])
    assert options_from_args(args).resume
    older = Session.create(options.recordings_dir, "a", created="2026-01-05T09:00:00Z")
    older.close("interrupted")
    newer = Session.create(options.recordings_dir, "b", created="2026-01-05T10:00:00Z")
    newer.update(field_plan={"plan": "25 x3 500m", "route": ["gate", "hill"],
                             "route_name": "short"})
    newer.close("interrupted")
    done = Session.create(options.recordings_dir, "c", created="2026-01-05T11:00:00Z")
    done.close()  # closed normally: never offered
    options.resume = True
    options.list_ports = lambda: []
    app = TuktukApp(options)
    async with app.run_test(size=(80, 24)) as pilot:
        await pilot.pause()
        offer = app.screen.query_one("#connect-resume")
        assert f"continuing {newer.path.name}: 0/3 laps done" in str(offer.render())
        assert len(str(offer.render())) <= 80
        assert app.field_test.resume_folder == newer.path
        assert app.plan.describe() == "25 km/h × 3 runs × 500 m"
        assert app.route.segments == ("gate", "hill")
