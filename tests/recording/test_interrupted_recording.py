"""A recording whose writer was killed: repaired on opening, and every command says so.

Real writers killed with SIGKILL: `tuktuk record` on a `tuktuk simulate` pty, and a writer
process that has a lap open when it dies. Afterwards the manifest says "interrupted", its
frames and times are the rows on disk, no lap ends in None, and analyze, report, export
--list, segments, shocks, compare and the recordings list all say so in one line.
"""

from __future__ import annotations

import json
import os
import random
import shutil
import signal
import socket
import subprocess
import sys
import textwrap
import time
import warnings
from pathlib import Path

import pytest

from tuktuk_tui.cli import main
from tuktuk_tui.recording.lock import LOCK, STALE_S, writer_gone
from tuktuk_tui.recording.repair import count_samples
from tuktuk_tui.recording.session import Session, SessionWarning, list_sessions

from tests.support import wait_until

PY = sys.executable

#: A writer with a lap open: 250 Hz samples in 0.1 s blocks, lap 1 from 0.5 s with a mark.
_WRITER = textwrap.dedent("""
    import sys, time
    import numpy as np
    from tuktuk_tui.device.decoder import SampleBlock
    from tuktuk_tui.recording.session import Session
    rng = np.random.default_rng(int(sys.argv[2]))
    s = Session.create(sys.argv[1], "field", created="2026-01-05T10:00:00Z",
                       device={"rate_hz": 250, "range_g": 4})
    print(s.path, flush=True)
    k = 0
    while True:
        seq = np.arange(k * 25, (k + 1) * 25)
        t = seq * 0.004
        seat = np.column_stack([np.zeros(25), np.zeros(25), 9.81 + rng.normal(0, 0.5, 25)])
        s.write_samples(SampleBlock(seq, t, seat, seat.copy(), np.full(25, 3, np.uint8)))
        s.sync()
        if k == 5:
            s.start_lap(20, 1, t=float(t[0]))
            s.mark_segment("straight 1", float(t[0]))
        k += 1
        time.sleep(0.02)
""")


def _rows_on_disk(folder) -> tuple[int, float]:
    """Complete rows of samples.csv and the last one's time, read plainly."""
    text = (folder / "samples.csv").read_text()
    lines = text.splitlines(keepends=True)[1:]
    complete = [ln for ln in lines if ln.endswith("\n") and ln.strip()]
    return len(complete), float(complete[-1].split(",")[1])


def _commands_say_interrupted(folder, capsys, frames: int, compare: bool = True) -> None:
    """Every command that opens the recording prints the one line, with the frames
    (compare needs laps: `tuktuk record` makes none)."""
    twin = folder.parent / f"{folder.name}-copy"
    shutil.copytree(folder, twin)
    commands = (["analyze", str(folder)], ["report", str(folder), "--out",
                                            str(folder.parent / f"{folder.name}-report")],
                ["export", str(folder), "--list"], ["segments", str(folder)],
                ["shocks", str(folder)], ["compare", str(folder), str(twin), "--boot", "100"])
    for argv in commands if compare else commands[:-1]:
        capsys.readouterr()
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", SessionWarning)
            main(argv)
        out, err = capsys.readouterr()
        said = [ln for ln in (out + err).splitlines() if "recording interrupted" in ln]
        assert said, (argv, out[-800:], err[-800:])
        assert f"{frames} frames" in said[0], (argv, said[0])


def _check_repaired(folder) -> dict:
    rows, t_last = _rows_on_disk(folder)
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always", SessionWarning)
        session = Session.open(folder)
    m = session.manifest
    assert m["status"] == "interrupted"
    assert m["frames"] == rows == len(session.samples())
    assert m["t_last"] == pytest.approx(t_last, abs=1e-6)
    assert all(lap["t_end"] is not None for lap in m["laps"])
    assert not (folder / LOCK).exists()  # the dead writer's lock is gone with the repair
    assert any("recording interrupted" in str(w.message) for w in caught)
    # The repair was saved: the file itself now says so.
    on_disk = json.loads((folder / "manifest.json").read_text())
    assert on_disk["status"] == "interrupted" and on_disk["frames"] == rows
    return m


def test_a_writer_killed_with_a_lap_open(tmp_path, capsys):
    root = tmp_path / "rec"
    for seed in range(5):
        rng = random.Random(seed)
        proc = subprocess.Popen([PY, "-c", _WRITER, str(root), str(seed)],
                                stdout=subprocess.PIPE, text=True)
        folder = Path(proc.stdout.readline().strip())
        wait_until(lambda: json.loads((folder / "manifest.json").read_text())["laps"],
                   timeout=30.0, what="the writer's lap 1")
        if seed == 4:  # the last one long enough for every command (segments needs 7.5 s)
            wait_until(lambda: (folder / "samples.csv").stat().st_size > 400_000,
                       timeout=60.0, what="20 s of samples")
        # While it lives, its recording is left alone.
        assert writer_gone(folder, {"status": "recording"}) is None
        time.sleep(rng.uniform(0.0, 1.5))
        os.kill(proc.pid, signal.SIGKILL)
        proc.wait(10)
        proc.stdout.close()
        assert json.loads((folder / "manifest.json").read_text())["status"] == "recording"
        listed = {info.path: info for info in list_sessions(root)}
        assert listed[folder].status == "interrupted"
        m = _check_repaired(folder)
        lap = m["laps"][0]
        assert lap["t_end"] == pytest.approx(m["t_last"])  # ended at the last sample
        assert m["interrupted"]["laps_closed_at_last_sample"] == [1]
        assert f"pid {proc.pid}" in m["interrupted"]["reason"]
    _commands_say_interrupted(folder, capsys, m["frames"])


def _simulate(tmp_path):
    link = tmp_path / "ttyVIRT"
    proc = subprocess.Popen(
        [PY, "-m", "tuktuk_tui", "simulate", "--link", str(link), "--duration", "60",
         "--seed", "3"], stdout=subprocess.PIPE, stderr=subprocess.DEVNULL, text=True,
        env=dict(os.environ, PYTHONUNBUFFERED="1"))
    assert proc.stdout.readline().strip() == str(link)
    return proc, link


def test_tuktuk_record_killed_at_random_moments(tmp_path, capsys):
    sim, link = _simulate(tmp_path)
    root = tmp_path / "rec"
    try:
        for seed in range(5):
            rng = random.Random(100 + seed)
            rec = subprocess.Popen([PY, "-m", "tuktuk_tui", "record", "--port", str(link),
                                    "--root", str(root), "--session", f"kill{seed}"],
                                   stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
            folder = wait_until(
                lambda: next((p for p in root.glob(f"*_kill{seed}")
                              if (p / "samples.csv").is_file()
                              and (p / "samples.csv").stat().st_size > 200), None),
                timeout=30.0, what="the first rows in samples.csv")
            if seed == 4:  # the last one long enough for every command (segments needs 7.5 s)
                wait_until(lambda: (folder / "samples.csv").stat().st_size > 300_000,
                           timeout=60.0, what="15 s of samples")
            # Some kills before the first progress save (frames 0 in the manifest), some after.
            time.sleep(rng.uniform(0.2, 7.0))
            os.kill(rec.pid, signal.SIGKILL)
            rec.wait(10)
            m = _check_repaired(folder)
            assert m["frames"] > 0 and m["t_first"] is not None
    finally:
        sim.send_signal(signal.SIGTERM)
        sim.communicate(timeout=30)
    _commands_say_interrupted(folder, capsys, m["frames"], compare=False)


def test_a_closed_or_live_recording_is_left_alone(tmp_path):
    from tests.support import session_with_samples
    import numpy as np

    t = np.arange(500) * 0.004
    seat = np.column_stack([np.zeros(500), np.zeros(500), np.full(500, 9.81)])
    live = session_with_samples(tmp_path, "live", t, seat)
    assert (live.path / LOCK).is_file()
    before = (live.path / "manifest.json").read_text()
    assert Session.open(live.path).manifest["status"] == "recording"  # this process writes it
    assert (live.path / "manifest.json").read_text() == before
    live.close()
    assert not (live.path / LOCK).exists()
    assert Session.open(live.path).manifest["status"] == "closed"


def test_another_hosts_lock_is_stale_after_ten_minutes_of_silence(tmp_path):
    folder = tmp_path / "copied"
    folder.mkdir()
    (folder / "samples.csv").write_text("seq,t_s,seat_x,seat_y,seat_z,diff_x,diff_y,diff_z,flags\n"
                                        "0,0.000000,0,0,9.81,0,0,9.81,3\n"
                                        "1,0.004000,0,0,9.81,0,0,9.81,3\n0,0.0")
    other = "not-" + socket.gethostname()
    (folder / LOCK).write_text(json.dumps({"pid": 1, "host": other, "started": "x"}))
    assert writer_gone(folder, {"status": "recording"}) is None  # fresh: may be writing
    old = time.time() - STALE_S - 60
    for name in (LOCK, "samples.csv"):
        os.utime(folder / name, (old, old))
    why = writer_gone(folder, {"status": "recording"})
    assert why is not None and other in why and "10 min" in why
    assert count_samples(folder / "samples.csv") == (2, 0.0, 0.004)  # the cut line is no row


async def test_the_recordings_view_says_interrupted(tmp_path):
    from tuktuk_tui.ui.app import AppOptions, TuktukApp
    from tuktuk_tui.ui.screens.recordings import RecordingsScreen

    from tests.support import wait_for

    root = tmp_path / "recordings"
    proc = subprocess.Popen([PY, "-c", _WRITER, str(root), "7"], stdout=subprocess.PIPE,
                            text=True)
    folder = Path(proc.stdout.readline().strip())
    wait_until(lambda: json.loads((folder / "manifest.json").read_text())["laps"],
               timeout=30.0, what="the writer's lap 1")
    os.kill(proc.pid, signal.SIGKILL)
    proc.wait(10)
    proc.stdout.close()
    rows, _ = _rows_on_disk(folder)
    app = TuktukApp(AppOptions(recordings_dir=root, disk_free=lambda _p: 12_345_678_901))
    async with app.run_test(size=(80, 24)) as pilot:
        await pilot.press("o")
        screen = app.screen
        assert isinstance(screen, RecordingsScreen)
        sessions = screen.query_one("#sessions")
        await wait_for(pilot, lambda: sessions.row_count == 1, 10, "the session list")
        assert str(sessions.get_row_at(0)[0]).endswith("(interrupted)")
        message = screen.query_one("#recordings-message")
        said = str(message.render())
        assert "recording interrupted" in said and f"{rows} frames" in said
        laps = screen.query_one("#laps")
        assert laps.get_row_at(0)[5] != ""  # the lap has an end now
