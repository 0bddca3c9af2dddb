"""The live feed's laps are the session's, whichever thread read them last.

The live screen reads the laps on the UI thread (the lap panel) and in the spectrum worker (its
"waiting for 4 s of samples of this lap" line). A read in one thread must never leave laps
cached that are older than the session's: the lap panel then says "no lap" through a whole
lap, and ``l`` answers "a lap is already running". The session folder is real, on disk; the
samples are firmware-framed bytes (tests.support.replay) through the real decoder into the ring.
"""

from __future__ import annotations

import threading

from tests.support.replay import ReplayAcquisition
from tuktuk_tui.acquire.ring import RingBuffer
from tuktuk_tui.fieldtest.live_feed import LiveFeed


def _feed(tmp_path) -> LiveFeed:
    ring = RingBuffer(30.0, 2500.0)
    recordings = tmp_path / "recordings"
    recordings.mkdir()
    feed = LiveFeed("replay://", ring=ring, recordings_dir=recordings,
                    acquisition=ReplayAcquisition(ring, initial_s=1.0))
    feed.start()
    return feed


def test_laps_read_before_a_change_are_not_kept_after_it(tmp_path):
    feed = _feed(tmp_path)
    try:
        feed.start_recording()
        assert feed.open_lap() is None  # read (and kept) before the lap starts
        # The lap starts while that read is what the feed holds: the interleaving of a
        # worker's read that lands just before the session appends the lap.
        feed.session.start_lap(20.0, 1, feed.latest_t())
        lap = feed.open_lap()
        assert lap is not None and lap["speed_kmh"] == 20.0
        feed.acquisition.advance(0.5)
        feed.session.end_lap(feed.latest_t())
        assert feed.open_lap() is None
        assert [x["id"] for x in feed.laps()] == [1]
    finally:
        feed.stop()


def test_a_second_thread_reading_the_laps_never_hides_a_started_lap(tmp_path):
    feed = _feed(tmp_path)
    stop = threading.Event()

    def spectrum_worker() -> None:
        while not stop.is_set():
            feed.open_lap()

    reader = threading.Thread(target=spectrum_worker, daemon=True)
    try:
        feed.start_recording()
        reader.start()
        for run in range(1, 31):
            feed.start_lap(20.0, run, 700.0)
            assert feed.open_lap() is not None, f"lap {run} started but the feed shows none"
            feed.acquisition.advance(0.1)
            feed.end_lap()
            assert feed.open_lap() is None, f"lap {run} ended but the feed shows it open"
        assert len(feed.laps()) == 30
    finally:
        stop.set()
        reader.join(timeout=10)
        feed.stop()
