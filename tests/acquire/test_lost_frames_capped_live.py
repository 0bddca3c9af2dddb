"""A sequence counter that steps back while recording: the live count, the recorded gaps,
``tuktuk record``'s summary and the manifest's stats hold what the device time allows, and
one warning per place says what the counter claimed."""

from __future__ import annotations

import json
import os
import subprocess
import sys
import threading
import tty

import numpy as np

from tuktuk_tui.acquire import events as ev
from tuktuk_tui.acquire.reader import Acquisition
from tuktuk_tui.device import protocol as P
from tuktuk_tui.device.link import Backoff, SerialLink
from tuktuk_tui.recording.session import Session

from tests.support import wait_until

FS = 250
PERIOD_US = 4000


def _frames(idx: np.ndarray, seq16: np.ndarray) -> bytes:
    counts = np.zeros((idx.size, 6), np.int16)
    counts[:, 2] = counts[:, 5] = 16384
    return P.encode_sample_frames(seq16 & 0xFFFF, idx * PERIOD_US, counts, 3)


def _write(link: SerialLink, data: bytes) -> None:
    for i in range(0, len(data), 2048):  # pyserial's loop:// times out on a larger write
        link.write(data[i:i + 2048])


def _stepped_back(seconds: float = 15.0) -> tuple[bytes, int]:
    """A config frame and ``seconds`` of samples: 10 frames lost at 3 s, the u16 counter
    stepping back by 300 at 7 s. Returns the bytes and the number of samples sent."""
    idx = np.arange(int(seconds * FS))
    seq16 = idx + np.where(idx >= 7 * FS, 65536 - 300, 0)
    keep = (idx < 3 * FS) | (idx >= 3 * FS + 10)
    return P.encode_config_frame(0, 0) + _frames(idx[keep], seq16[keep]), int(keep.sum())


def test_the_reader_counts_the_clock_and_warns_once(tmp_path):
    link = SerialLink("loop://", silence_s=5.0)
    events: list = []
    acq = Acquisition("loop://", link=link, on_event=events.append)
    session = Session.create(tmp_path, "stepped")
    acq.start_recording(session)
    acq.start()
    data, n = _stepped_back()
    try:
        assert wait_until(lambda: link.is_open, timeout=15.0)
        _write(link, data)
        assert wait_until(lambda: acq.ring.total == n, timeout=30.0)
    finally:
        acq.stop()
        acq.stop_recording()
    assert acq.stats().lost_frames == 10
    capped = [e for e in events if isinstance(e, ev.LostFramesCapped)]
    assert [(e.claimed, e.counted) for e in capped] == [(65236, 0)]
    assert abs(capped[0].t_before - 6.996) < 1e-9 and "65236" in capped[0].detail
    assert not any(isinstance(e, ev.GapRecorded) for e in events)  # 4 ms is no gap
    stats = Session.open(session.path).manifest["stats"]
    assert stats["lost_frames"] == 10 and stats["seq_jumps_capped"] == 1


def test_a_counter_reset_across_a_link_loss_is_a_gap_of_the_device_time(tmp_path):
    link = SerialLink("loop://", silence_s=0.3)
    events: list = []
    acq = Acquisition("loop://", link=link, on_event=events.append,
                      backoff=Backoff(0.05, 0.1))
    session = Session.create(tmp_path, "reset")
    acq.start_recording(session)
    acq.start()
    idx = np.arange(500)
    try:
        assert wait_until(lambda: link.is_open, timeout=15.0)
        _write(link, P.encode_config_frame(0, 0) + _frames(idx, idx))
        assert wait_until(lambda: acq.ring.total == 500, timeout=15.0)
        assert wait_until(lambda: any(isinstance(e, ev.LinkReconnected) for e in events),
                          timeout=15.0)
        # Back 501 periods of device time later, the counter 299 below where it was.
        after = np.arange(1000, 1500)
        _write(link, _frames(after, after - 800))
        assert wait_until(lambda: acq.ring.total == 1000, timeout=15.0)
    finally:
        acq.stop()
        acq.stop_recording()
    gaps = Session.open(session.path).gaps
    assert len(gaps) == 1 and gaps[0]["reason"].startswith("link lost")
    assert gaps[0]["lost_frames"] == 500  # 501 periods by the clock, not the counter's 65,236
    assert [(e.claimed, e.counted) for e in events if isinstance(e, ev.LostFramesCapped)] == [
        (65236, 500)]
    assert acq.stats().lost_frames == 500


def test_record_summary_and_manifest_over_a_pty(tmp_path):
    master, slave = os.openpty()
    tty.setraw(slave)
    port = tmp_path / "ttySTEP"
    port.symlink_to(os.ttyname(slave))
    data, n = _stepped_back()
    rec = subprocess.Popen(
        [sys.executable, "-m", "tuktuk_tui", "record", "--port", str(port), "--root",
         str(tmp_path / "rec"), "--session", "stepped", "--json"],
        stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
        env=dict(os.environ, PYTHONUNBUFFERED="1"))
    lines: list[str] = []
    try:
        # The status line comes once the port is open (opening flushes its input).
        while not lines or not lines[-1].startswith("● REC"):
            line = rec.stderr.readline()
            assert line, rec.stderr.read()
            lines.append(line)
        writer = threading.Thread(target=lambda: [os.write(master, data[i:i + 230])
                                                  for i in range(0, len(data), 230)],
                                  daemon=True)
        writer.start()
        folder = next(iter((tmp_path / "rec").iterdir()))
        samples = folder / "samples.csv"
        # the header and one row per sample, on disk
        assert wait_until(lambda: samples.read_bytes().count(b"\n") == n + 1, timeout=60.0)
        rec.send_signal(2)
        out, err = rec.communicate(timeout=30)
    finally:
        if rec.poll() is None:
            rec.kill()
        os.close(master)
        os.close(slave)
    assert rec.returncode == 0, err
    summary = json.loads(out)
    assert summary["frames"] == n and summary["lost_frames"] == 10
    stats = Session.open(summary["session"]).manifest["stats"]
    assert stats["lost_frames"] == 10 and stats["lost_frames_over_clock"] == 65236
    warned = [line for line in (lines + err.splitlines()) if "lost_frames_capped" in line]
    assert len(warned) == 1 and "claim 65236 frames lost" in warned[0]
