"""The rig check's window and watch on the real acquisition chain (a pty tuk-tuk → pyserial →
reader thread → decoder): the window skips the samples held for the config frame, counts a
link drop, the verdict goes into the session being recorded and the next one; a lap cancels
the check, a silent link gives a no-go after the deadline, and the lines fit 80 columns."""

from __future__ import annotations

import json
import os

import numpy as np
import pytest

from analysis.rig_check import G0, RigSamples, check_rig
from tuktuk_tui.acquire import events as ev
from tuktuk_tui.acquire.reader import Acquisition
from tuktuk_tui.acquire.rig_window import RigWindow
from tuktuk_tui.device.decoder import FrameDecoder, SampleBlock
from tuktuk_tui.fieldtest.live_feed import LiveFeed
from tuktuk_tui.fieldtest.rig_watch import GRACE_S, SETTLE_S, RigWatch, verdict_lines
from tuktuk_tui.recording.session import Session

from tests.support import wait_until
from tests.support.replay import PtyTukTuk


@pytest.fixture
def pty_tuktuk():
    started = []

    def make(**kwargs) -> PtyTukTuk:
        sim = PtyTukTuk(**kwargs).start()
        started.append(sim)
        return sim

    yield make
    for sim in started:
        sim.stop()


def _block(seq0: int, n: int) -> SampleBlock:
    seq = np.arange(seq0, seq0 + n)
    return SampleBlock(seq, seq / 250, np.zeros((n, 3)), np.zeros((n, 3)),
                       np.full(n, 3, np.uint8))


def test_window_fills_by_device_time_and_stops_taking_blocks():
    window = RigWindow(1.0, crc_errors_before=2)
    decoder = FrameDecoder()
    decoder.stats.crc_errors = 5
    assert window.add(_block(0, 100), 1.0, decoder) is False  # 0.396 s of device time
    window.link_lost()
    assert window.add(_block(100, 200), 2.0, decoder) is True  # 1.196 s: full
    assert window.full.is_set() and window.closed
    window.link_lost()  # after it closed: not the window's
    assert window.add(_block(300, 50), 3.0, decoder) is True
    contents = window.contents()
    assert [len(b) for b in contents.blocks] == [100, 200] and contents.arrivals == (1.0, 2.0)
    assert contents.crc_errors == 3 and contents.link_drops == 1 and contents.full
    closed = RigWindow(1.0)
    closed.close()
    assert closed.add(_block(0, 10), 1.0, decoder) and not closed.contents().blocks


def test_acquisition_window_skips_the_held_block_and_counts_a_drop(pty_tuktuk, tmp_path):
    sim = pty_tuktuk()
    events = []
    acq = Acquisition(sim.port, on_event=events.append, silence_s=0.3)
    window = acq.watch_rig(3.0)
    acq.start()
    try:
        wait_until(lambda: window.collected_s > 0.5, timeout=20, what="samples in the window")
        sim.pause()
        wait_until(lambda: any(isinstance(e, ev.LinkLost) for e in events), timeout=10,
                   what="the link drop")
        sim.resume()
        wait_until(window.full.is_set, timeout=20, what="the window to fill")
        contents = window.contents()
        first_ring = int(acq.ring.snapshot().seq[0])
    finally:
        acq.stop()
    assert contents.config is not None and contents.config.rate_hz == 250
    # the block released with the first config frame (samples held for it) is not in it
    assert int(contents.blocks[0].seq[0]) > first_ring
    assert contents.link_drops == 1 and contents.crc_errors == 0
    span = contents.blocks[-1].t[-1] - contents.blocks[0].t[0]
    assert span >= 3.0
    assert list(contents.arrivals) == sorted(contents.arrivals)
    assert acq._rig_window is None  # the reader let go of it once full


def test_verdict_goes_into_the_session_recording_and_the_next(tmp_path):
    acq = Acquisition("loop://")
    first = Session.create(tmp_path, "one")
    acq.start_recording(first)
    verdict = {"go": True, "verdict": "GO: rig ready (1000 samples in 4.0 s)", "findings": []}
    acq.set_rig_verdict(verdict)
    assert json.loads((first.path / "manifest.json").read_text())["rig_check"] == verdict
    acq.stop_recording()
    second = Session.create(tmp_path, "two")
    acq.start_recording(second)
    acq.stop_recording()
    assert json.loads((second.path / "manifest.json").read_text())["rig_check"] == verdict


def test_a_lap_cancels_the_check_and_the_virtual_tuktuk_stands_still(pty_tuktuk, tmp_path):
    sim = pty_tuktuk()
    feed = LiveFeed(sim.port, recordings_dir=tmp_path)
    speeds = []
    watch = RigWatch(feed, seconds=3.0, drive=speeds.append)
    feed.start()
    try:
        assert watch.available
        watch.start()
        assert speeds == [0.0]
        wait_until(lambda: watch.poll().state == "collecting", timeout=20, what="collecting")
        feed.start_lap(20.0, 1, 700.0)
        status = watch.poll()
        assert status.state == "cancelled" and status.check is None
        assert speeds == [0.0]  # the lap drives the tuk-tuk now, not the check
        assert watch.lines(80)[0] == ("rig check stopped: a lap started during the check; "
                                      "c checks again at rest")
        feed.end_lap()
    finally:
        feed.stop()


def test_a_silent_link_is_a_no_go_after_the_deadline(tmp_path):
    master, slave = os.openpty()
    now = [100.0]
    feed = LiveFeed(os.ttyname(slave), recordings_dir=tmp_path)
    speeds = []
    watch = RigWatch(feed, seconds=4.0, drive=speeds.append, clock=lambda: now[0])
    feed.start()
    try:
        watch.start()
        assert speeds == [0.0] and watch.busy
        assert watch.poll().state == "waiting"
        assert feed.acquisition._rig_window is None  # the virtual tuk-tuk settles first
        assert watch.lines(80) == ["rig check: waiting for samples after the rig's config frame…"]
        now[0] += SETTLE_S
        assert watch.poll().state == "waiting" and feed.acquisition._rig_window is not None
        now[0] += 4.0 + GRACE_S - 0.1
        assert watch.poll().state == "waiting"  # the deadline runs from the window's opening
        now[0] += 0.2
        assert watch.poll().state == "ready" and watch.ready
        assert speeds == [0.0, None]  # released to idle: no lap is running
        check = watch.run_check()
    finally:
        feed.stop()
        os.close(master)
        os.close(slave)
    assert not check.go and "only 0 samples arrived" in check.verdict() + check.findings[0].value
    assert feed.acquisition.rig_verdict == check.as_dict()
    assert watch.poll().check is check


def _samples(**kw):
    n = 1000
    rng = np.random.default_rng(3)
    rest = np.array([0.0, 0.0, G0]) + rng.normal(0, 0.038, (n, 3))
    t = np.arange(n) / 250
    base = dict(t=t, seat=rest, diff=rest, seq_span=n, host_s=(0.0, t[-1]), rate_hz=250,
                expected_rate_hz=250, dlpf_cfg=2, whoami_seat=0x68, whoami_diff=0x68)
    base.update(kw)
    return RigSamples(**base)


def test_verdict_lines_fit_80_columns_and_count_what_does_not_fit():
    n = 1000
    flipped = np.array([0.0, 0.0, -G0]) + np.random.default_rng(4).normal(0, 0.038, (n, 3))
    check = check_rig(_samples(seat=flipped, diff=flipped, rate_hz=100, seq_span=n + 50,
                               whoami_diff=0x98))
    lines = verdict_lines(check, 80, 4)
    assert len(lines) == 4 and all(len(line) <= 80 for line in lines), lines
    assert lines[0].startswith("rig check NO-GO: 5 problem(s): seat gravity; diff gravity")
    assert lines[0].endswith("…")  # cut at the width; the lines below carry the rest
    assert lines[1].startswith("  seat gravity no-go: z reads -1.00 g: mounted upside down")
    assert lines[2].startswith("    so that its z axis points up")  # the fix, wrapped whole
    # diff gravity, two rate items, the link, the clone warning
    assert lines[3] == "  … 5 more: all stored with the session (rig_check)"
    ok = check_rig(_samples())
    assert verdict_lines(ok, 80, 4) == [f"rig check {ok.verdict()} · c checks again"]
    clone = verdict_lines(check_rig(_samples(whoami_seat=0x98)), 80, 4)
    assert clone[0].startswith("rig check GO") and "1 warning(s)" in clone[0]
    assert clone[1].startswith("  seat who_am_i warning: 0x98") and len(clone) == 4
