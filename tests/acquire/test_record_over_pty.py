"""End to end through real pseudo-terminals: `tuktuk simulate` → pty → record → session folder.

Also the crash test: `tuktuk record` killed with SIGKILL at random moments, repeatedly.
"""

from __future__ import annotations

import json
import os
import random
import signal
import subprocess
import sys
import time
import warnings
from pathlib import Path

import numpy as np
import pytest

from tuktuk_tui.acquire import events as ev
from tuktuk_tui.acquire.reader import Acquisition
from tuktuk_tui.device.link import Backoff
from tuktuk_tui.recording.session import Session, SessionWarning, list_sessions
from tuktuk_tui.sim.virtual import FirmwareStream, VirtualTukTuk, parse_faults

from tests.support import wait_until

PY = sys.executable


def _simulate(tmp_path, *args):
    link = tmp_path / "ttyVIRT"
    proc = subprocess.Popen(
        [PY, "-m", "tuktuk_tui", "simulate", "--link", str(link), "--json", *args],
        stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
        env=dict(os.environ, PYTHONUNBUFFERED="1"))
    first = proc.stdout.readline().strip()  # the port comes first
    assert first == str(link), (first, proc.stderr.read() if proc.poll() is not None else "")
    return proc, link


def _summary(proc):
    out, err = proc.communicate(timeout=30)
    assert proc.returncode == 0, err
    return json.loads(err.strip().splitlines()[-1])


def test_every_frame_sent_is_recorded_minus_the_dropped_ones(tmp_path):
    args = ["--duration", "6", "--seed", "11", "--speed", "40", "--dropout", "0.4@2.5",
            "--dropout", "0.2@4.4"]
    proc, link = _simulate(tmp_path, *args)
    events = []
    acq = Acquisition(str(link), on_event=events.append)
    session = Session.create(tmp_path / "rec", "e2e")
    acq.start_recording(session)
    acq.start()
    summary = _summary(proc)
    # The simulator closed its pty.
    assert wait_until(lambda: any(isinstance(e, ev.LinkLost) for e in events), timeout=20.0)
    acq.stop()
    acq.stop_recording()
    block = Session.open(session.path).samples()
    first, last = int(block.seq[0]), int(block.seq[-1])
    # Exactly the frames the simulator dropped on purpose are missing between first and last.
    # (Besides the dropouts, the simulator may drop frames nobody read before the port was
    # opened, or — on a very loaded machine — frames its TX buffer could not take; each is
    # in its list with the cause.)
    dropped = {s for a, b, cause in summary["dropped_ranges"] for s in range(a, b + 1)}
    expected = [s for s in range(first, last + 1) if s not in dropped]
    assert block.seq.tolist() == expected
    deliberate = sum(b - a + 1 for a, b, cause in summary["dropped_ranges"] if cause == "dropout")
    assert deliberate == 150  # 0.4 s + 0.2 s at 250 Hz
    assert acq.stats().lost_frames == sum(1 for s in dropped if first <= s <= last)
    assert last == summary["last_seq"]  # nothing lost at the end either
    assert acq.stats().crc_errors == 0
    # The samples are the simulator's, value for value (same seed, same model).
    stream = FirmwareStream(VirtualTukTuk(40, "C", 11), dropouts=parse_faults(["0.4@2.5", "0.2@4.4"], "d"))
    from tuktuk_tui.device.decoder import decode_bytes

    ref, _ = decode_bytes(stream.next_bytes(summary["generated"]))
    idx = np.searchsorted(ref.seq, block.seq)
    # Chunked and one-shot model runs can differ by float rounding, which may move a value
    # across a quantisation edge: at most one count (1.2e-3 m/s² at ±4 g), and rarely.
    lsb = 9.80665 / 8192
    err = np.abs(np.hstack([block.seat, block.diff]) - np.hstack([ref.seat, ref.diff])[idx])
    assert err.max() < lsb + 1e-5 and np.mean(err < 1e-5) > 0.999
    np.testing.assert_allclose(block.t, ref.t[idx], atol=1e-6)
    gaps = Session.open(session.path).gaps
    assert [g["lost_frames"] for g in gaps] == [100, 50]


def test_link_loss_and_return_same_session_gap_recorded(tmp_path):
    proc, link = _simulate(tmp_path, "--duration", "6", "--seed", "3", "--link-loss", "1@2")
    events = []
    acq = Acquisition(str(link), on_event=events.append, backoff=Backoff(0.05, 0.2))
    session = Session.create(tmp_path / "rec", "loss")
    acq.start_recording(session)
    acq.start()
    summary = _summary(proc)
    assert wait_until(lambda: sum(isinstance(e, ev.LinkLost) for e in events) >= 2, timeout=20.0,
                      what="the link loss and the end", shows=lambda: repr(events[-6:]))
    acq.stop()
    acq.stop_recording()
    kinds = [type(e).__name__ for e in events]
    assert "LinkReconnected" in kinds
    r = Session.open(session.path)
    block = r.samples()
    link_gaps = [g for g in r.gaps if g["reason"].startswith("link lost")]
    assert len(link_gaps) == 1
    gap = link_gaps[0]
    # The gap covers the link-loss window (250 frames) plus what queued before the reopen
    # (pyserial's open() flushes the input; how long the reopen takes depends on the load).
    assert summary["dropped_link"] == 250
    assert 250 <= gap["lost_frames"] <= 250 + 750
    assert gap["t_end"] - gap["t_start"] == pytest.approx((gap["lost_frames"] + 1) * 0.004, abs=1e-6)
    # Every sample not received lies inside a recorded gap: nothing unexplained.
    seq = block.seq
    missing = np.setdiff1d(np.arange(seq[0], seq[-1] + 1), seq)
    t_missing = 1.873 + missing * 0.004
    inside = np.zeros(missing.size, bool)
    for g in r.gaps:
        inside |= (t_missing > g["t_start"] - 1e-6) & (t_missing < g["t_end"] + 1e-6)
    assert inside.all()
    assert len(list_sessions(tmp_path / "rec")) == 1  # one session across the loss


def test_kill_9_while_recording_loses_at_most_a_second(tmp_path):
    proc, link = _simulate(tmp_path, "--duration", "40", "--seed", "5")
    rng = random.Random(1234)
    root = tmp_path / "rec"
    try:
        for k in range(4):
            rec = subprocess.Popen(
                [PY, "-m", "tuktuk_tui", "record", "--port", str(link), "--root", str(root),
                 "--session", f"kill{k}"],
                stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)
            # The folder exists before the port opens: wait for the first rows.
            found = wait_until(
                lambda: [p for p in root.glob(f"*_kill{k}") if (p / "samples.csv").exists()
                         and (p / "samples.csv").stat().st_size > 200],
                timeout=20.0, what="the first rows in samples.csv",
                shows=lambda: rec.stderr.read() if rec.poll() is not None else "no folder")
            folder = found[0]
            t_created = time.monotonic()
            time.sleep(rng.uniform(0.3, 2.5))
            t_kill = time.monotonic()
            os.kill(rec.pid, signal.SIGKILL)
            rec.wait(10)
            with warnings.catch_warnings():
                warnings.simplefilter("ignore", SessionWarning)  # a cut last line is allowed
                s = Session.open(folder)
                block = s.samples()
            assert s.manifest["status"] == "interrupted"  # it never got to close: repaired
            # At 250 Hz, the seconds recorded vs the seconds it ran: at most 1 s missing.
            ran = t_kill - t_created
            assert len(block) >= (ran - 1.0) * 250, (len(block), ran)
            assert np.all(np.diff(block.seq) == 1)
            # raw.bin holds the same frames (± the chunk in flight).
            raw = s.redecode()
            assert abs(len(raw) - len(block)) <= 250
    finally:
        proc.send_signal(signal.SIGTERM)
        proc.communicate(timeout=20)
