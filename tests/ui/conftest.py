"""Fixtures of the app tests: app options, LiveFeeds over a replay, pty tuk-tuks, recordings.

The replay and the pty tuk-tuk themselves are in :mod:`tests.support.replay`: only the port
is replaced, and only in the tests that need a fixed picture (snapshots) or full control of
time (lap timer). The pty tests use the real acquisition thread and ``tuktuk simulate``.
"""

from __future__ import annotations

from pathlib import Path

import pytest

from tests.support.replay import PtyTukTuk, ReplayAcquisition


@pytest.fixture
def recordings(tmp_path) -> Path:
    """An empty recordings folder."""
    path = tmp_path / "recordings"
    path.mkdir()
    return path


@pytest.fixture
def options(recordings):
    """App options with a fixed free-disk figure (no machine-dependent text)."""
    from tuktuk_tui.ui.app import AppOptions

    return AppOptions(recordings_dir=recordings, disk_free=lambda _p: 12_345_678_901)


@pytest.fixture
def replay_feed(options):
    """A factory of LiveFeeds over a replay (``feed.acquisition.advance(s)`` moves time)."""
    from tuktuk_tui.acquire.ring import RingBuffer
    from tuktuk_tui.fieldtest.live_feed import LiveFeed

    def make(**kwargs) -> LiveFeed:
        ring = RingBuffer(30.0, 1000.0)
        return LiveFeed("replay://seed-1", ring=ring,
                        acquisition=ReplayAcquisition(ring, **kwargs),
                        recordings_dir=options.recordings_dir, disk_free=options.disk_free)

    return make


@pytest.fixture
def pty_tuktuk():
    """A running pty tuk-tuk (stopped after the test)."""
    started: list[PtyTukTuk] = []

    def make(**kwargs) -> PtyTukTuk:
        sim = PtyTukTuk(**kwargs).start()
        started.append(sim)
        return sim

    yield make
    for sim in started:
        sim.stop()


@pytest.fixture
def recorded(replay_feed):
    """Record one 30 km/h lap of 40 s with three segments through the replay; returns the
    session folder (closed, as after a field test)."""

    def make(seconds: float = 40.0, speed: float = 30.0, run: int = 1) -> Path:
        feed = replay_feed()
        feed.start()
        feed.start_lap(speed, run, 700.0)
        for name in ("straight 1", "left curve 1", "straight 2"):
            feed.mark_segment(name)
            feed.acquisition.advance(seconds / 3)
        feed.end_lap()
        folder = feed.session.path
        feed.stop()
        return folder

    return make
