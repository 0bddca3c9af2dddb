"""samples.csv and raw.bin reach the disk within about a second even when the link goes quiet."""

from __future__ import annotations

import time

import numpy as np
import pytest

from tuktuk_tui.acquire import events as ev
from tuktuk_tui.device import protocol as P
from tuktuk_tui.acquire.reader import Acquisition
from tuktuk_tui.device.link import Backoff, SerialLink
from tuktuk_tui.recording.session import Session

from tests.support import wait_until


def _frames(n: int) -> bytes:
    seq = np.arange(n)
    return P.encode_config_frame(0, 0) + P.encode_sample_frames(seq, seq * 4000,
                                                                np.zeros((n, 6)), 3)


def test_a_quiet_link_still_gets_its_last_samples_fsynced(tmp_path):
    link = SerialLink("loop://", silence_s=60.0)  # quiet, but not yet "lost"
    acq = Acquisition("loop://", link=link, stats_every_s=0.2)
    session = Session.create(tmp_path, "quiet")
    acq.start_recording(session)
    acq.start()
    try:
        assert wait_until(lambda: link.is_open, timeout=15.0)
        link.write(_frames(100))
        assert wait_until(lambda: acq.ring.total == 100, timeout=15.0)
        stored = time.monotonic()  # the samples are written (not necessarily synced) by now
        # No more bytes arrive; the recorder's own clock must fsync within about a second.
        assert wait_until(lambda: session.last_sync > stored, timeout=10.0)
    finally:
        acq.stop()
        acq.stop_recording()


def test_a_lost_link_fsyncs_at_once(tmp_path):
    link = SerialLink("loop://", silence_s=0.3)
    events = []
    acq = Acquisition("loop://", link=link, on_event=events.append, stats_every_s=3600.0,
                      reconnect=False, backoff=Backoff(0.05, 0.1))
    session = Session.create(tmp_path, "lost")
    acq.start_recording(session)
    acq.start()
    try:
        assert wait_until(lambda: link.is_open, timeout=15.0)
        link.write(_frames(50))
        assert wait_until(lambda: acq.ring.total == 50, timeout=15.0)
        stored = time.monotonic()
        assert wait_until(lambda: any(isinstance(e, ev.LinkLost) for e in events), timeout=15.0)
        assert session.last_sync > stored
    finally:
        acq.stop()
        acq.stop_recording()


def test_a_vanished_folder_is_a_record_error_and_the_reader_goes_on(tmp_path):
    """The USB stick is pulled: saving the manifest fails with ENOENT, not ENOSPC."""
    import shutil

    from tuktuk_tui.errors import InputError

    link = SerialLink("loop://", silence_s=60.0)
    events = []
    acq = Acquisition("loop://", link=link, on_event=events.append)
    session = Session.create(tmp_path / "stick", "pulled")
    acq.start_recording(session)
    acq.start()
    try:
        assert wait_until(lambda: link.is_open, timeout=15.0)
        link.write(_frames(50))
        assert wait_until(lambda: acq.ring.total == 50, timeout=15.0)
        shutil.rmtree(tmp_path / "stick")
        with pytest.raises(InputError, match="cannot save manifest.json"):
            session.add_gap(0.0, 0.1, 3)
        # A config frame with a new rate makes the recorder save the device settings.
        seq = np.arange(50, 100)
        link.write(P.encode_config_frame(50, 200_000, rate_hz=500) + P.encode_sample_frames(
            seq, seq * 2000, np.zeros((50, 6)), 3))
        assert wait_until(lambda: any(isinstance(e, ev.RecordingFailed) for e in events), timeout=15.0)
        assert wait_until(lambda: acq.ring.total == 100, timeout=15.0)  # the live view keeps streaming
        assert acq.running and not any(isinstance(e, ev.ReaderFailed) for e in events)
    finally:
        acq.stop()
