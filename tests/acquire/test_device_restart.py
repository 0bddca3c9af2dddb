"""A device that restarts while the link is down (seq and micros reset): a gap, not a splice."""

from __future__ import annotations

import time

import numpy as np
import pytest

from tuktuk_tui.acquire import events as ev
from tuktuk_tui.device import protocol as P
from tuktuk_tui.acquire.reader import Acquisition
from tuktuk_tui.device.decoder import RESTART_REASON, FrameDecoder
from tuktuk_tui.device.link import Backoff, SerialLink
from tuktuk_tui.recording.session import Session

from tests.support import wait_until


def _frames(seq0: int, t0_us: int, n: int) -> bytes:
    seq = np.arange(seq0, seq0 + n)
    return P.encode_sample_frames(seq, t0_us + (seq - seq0) * 4000, np.zeros((n, 6)), 3)


def test_restart_is_a_flagged_gap_of_the_host_measured_length():
    dec = FrameDecoder()
    first = dec.feed(P.encode_config_frame(100, 5_000_000) + _frames(100, 5_000_000, 50))
    dec.note_outage(600.0)  # ten minutes away: longer than a u16 seq wrap at 250 Hz
    after = dec.feed(P.encode_config_frame(0, 100_000) + _frames(0, 100_000, 50))
    assert len(after.gaps) == 1
    gap = after.gaps[0]
    assert gap.restart and gap.lost_frames == 0
    assert gap.t_after - gap.t_before == pytest.approx(600.0, abs=1e-6)
    assert after.t[0] - first.t[-1] == pytest.approx(600.0, abs=1e-6)
    assert dec.stats.restarts == 1 and dec.stats.lost_frames == 0  # no phantom wraps
    assert np.all(np.diff(np.concatenate([first.seq, after.seq])) == 1)


def test_restart_without_an_outage_estimate_is_still_flagged():
    dec = FrameDecoder()
    dec.feed(P.encode_config_frame(100, 5_000_000) + _frames(100, 5_000_000, 10))
    dec.note_outage(3.0)
    dec.feed(_frames(110, 5_040_000, 10))  # no restart: the estimate is forgotten
    after = dec.feed(_frames(0, 100_000, 10))
    assert [g.restart for g in after.gaps] == [True]
    assert after.gaps[0].t_after - after.gaps[0].t_before == pytest.approx(0.004)


def test_restart_during_a_link_loss_is_recorded_and_redecoded_alike(tmp_path):
    link = SerialLink("loop://", silence_s=0.3)
    events = []
    acq = Acquisition("loop://", link=link, on_event=events.append, backoff=Backoff(0.05, 0.1))
    session = Session.create(tmp_path, "restart")
    acq.start_recording(session)
    acq.start()
    assert wait_until(lambda: link.is_open, timeout=15.0)
    link.write(P.encode_config_frame(1000, 9_000_000) + _frames(1000, 9_000_000, 100))
    assert wait_until(lambda: acq.ring.total == 100, timeout=15.0)
    sent_last = time.monotonic()
    # silence → lost → reopen
    assert wait_until(lambda: any(isinstance(e, ev.LinkReconnected) for e in events), timeout=15.0)
    # The UNO rebooted meanwhile: seq from 0, micros from 0.2 s.
    link.write(P.encode_config_frame(0, 200_000) + _frames(0, 200_000, 100))
    outage_floor = time.monotonic() - sent_last
    assert wait_until(lambda: acq.ring.total == 200, timeout=15.0)
    acq.stop()
    acq.stop_recording()
    r = Session.open(session.path)
    assert len(r.gaps) == 1
    gap = r.gaps[0]
    assert gap["reason"].startswith("link lost") and RESTART_REASON in gap["reason"]
    assert gap["lost_frames"] == 0
    # The device's clock cannot tell how long it was away; the host's says at least this.
    assert gap["t_end"] - gap["t_start"] >= outage_floor - 0.05
    live = r.samples()
    again = r.redecode()
    assert len(again) == len(live) == 200
    np.testing.assert_allclose(again.t, live.t, atol=2e-6)


def test_the_port_is_reopened_within_a_second_of_its_return(tmp_path):
    """A 3.2 s Bluetooth drop: the default back-off must not sleep through the return."""
    import os
    import tty

    link_path = tmp_path / "rfcomm0"

    def new_pty():
        master, slave = os.openpty()
        tty.setraw(slave)
        tmp = tmp_path / "rfcomm0.tmp"
        tmp.symlink_to(os.ttyname(slave))
        os.replace(tmp, link_path)
        return master, slave

    master, slave = new_pty()
    events = []
    acq = Acquisition(str(link_path), on_event=events.append, silence_s=5.0)  # default back-off
    acq.start()
    try:
        assert wait_until(lambda: any(isinstance(e, ev.LinkOpened) for e in events), timeout=15.0)
        os.write(master, P.encode_config_frame(0, 0) + _frames(0, 0, 10))
        assert wait_until(lambda: acq.ring.total == 10, timeout=15.0)
        os.close(master)
        os.close(slave)
        link_path.unlink()
        assert wait_until(lambda: any(isinstance(e, ev.LinkLost) for e in events), timeout=15.0)
        gone = time.monotonic()
        while time.monotonic() - gone < 3.2:  # the outage itself, not a synchronisation wait
            time.sleep(0.05)
        master, slave = new_pty()
        back = time.time()
        assert wait_until(lambda: any(isinstance(e, ev.LinkReconnected) for e in events), timeout=15.0)
        reopened = next(e.host_time for e in events if isinstance(e, ev.LinkReconnected))
        # At most one back-off ceiling (1 s) plus scheduling slack on a loaded machine.
        assert reopened - back < 1.5, f"reopened {reopened - back:.2f} s after the port returned"
    finally:
        acq.stop()
        os.close(master)
        os.close(slave)
