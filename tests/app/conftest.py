"""Fixtures of the app tests: a deterministic replay of recorded bytes and app factories.

The replay feeds wire bytes (encoded exactly as the firmware frames them) through the real
:class:`~tuktuk_tui.device.decoder.FrameDecoder` into the real ring buffer and, when recording, into a
real :class:`~tuktuk_tui.recording.session.Session` on disk; only the port is replaced, and only in the
tests that need a fixed picture (snapshots) or full control of time (lap timer). The pty tests
use the real acquisition thread and ``tuktuk simulate``.
"""

from __future__ import annotations

import asyncio
import time
from pathlib import Path

import numpy as np
import pytest

from tuktuk_tui.device.decoder import FrameDecoder
from tuktuk_tui.device.protocol import encode_config_frame, encode_sample_frames

FS = 250


def road_bytes(seconds: float, *, start_s: float = 0.0, seed: int = 1) -> bytes:
    """Wire bytes of a seeded, tuk-tuk-like signal: body ≈1.1 Hz on the seat, wheel ≈10 Hz
    on the differential, at 250 Hz and ±2 g (16384 LSB/g)."""
    rng = np.random.default_rng(seed)
    i0 = int(round(start_s * FS))
    n = int(round(seconds * FS))
    idx = np.arange(i0, i0 + n)
    t = idx / FS
    g = 16384
    counts = np.zeros((n, 6))
    counts[:, 2] = g * (1 + 0.06 * np.sin(2 * np.pi * 1.1 * t) + 0.02 * np.sin(2 * np.pi * 5 * t))
    counts[:, 5] = g * (1 + 0.15 * np.sin(2 * np.pi * 10 * t))
    counts[:, [0, 1, 3, 4]] = rng.normal(0, 200, (n, 4))
    counts[:, [2, 5]] += rng.normal(0, 60, (n, 2))
    head = encode_config_frame(i0, i0 * 4000) if i0 == 0 else b""
    return head + encode_sample_frames(idx, idx * 4000, counts.astype(np.int16), 3)


class ReplayAcquisition:
    """Stands where :class:`tuktuk_tui.acquire.reader.Acquisition` stands, without a thread:
    :meth:`advance` decodes the next seconds of recorded bytes into the ring and the session."""

    def __init__(self, ring, *, seed: int = 1, initial_s: float = 20.0) -> None:
        self.ring = ring
        self.seed = seed
        self.decoder = FrameDecoder()
        self.session = None
        self.position_s = 0.0
        self.initial_s = initial_s
        self.started = self.stopped = False

    def start(self) -> None:
        self.started = True
        self.advance(self.initial_s)

    def stop(self) -> None:
        self.stopped = True

    def advance(self, seconds: float) -> None:
        data = road_bytes(seconds, start_s=self.position_s, seed=self.seed)
        self.position_s += seconds
        block = self.decoder.feed(data)
        if self.session is not None:
            self.session.write_raw(data)
            self.session.write_samples(block)
        self.ring.append(block)

    def stats(self):
        from tuktuk_tui.acquire.events import AcquisitionStats, LinkState

        return AcquisitionStats(
            state=LinkState.STREAMING, port="replay", format="tuktuk-binary", bytes_per_s=6000.0,
            frames_per_s=250.0, reconnects=0, losses=0, gaps=0,
            recording=self.session is not None, latest_t=self.ring.latest_t(),
            decoder=self.decoder.stats.as_dict(), device={"rate_hz": 250})

    def start_recording(self, session) -> None:
        self.session = session

    def stop_recording(self) -> None:
        self.session = None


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


async def wait_for(pilot, condition, timeout: float = 10.0, what: str = "condition") -> None:
    """Poll ``condition()`` between pilot pauses until it holds or the deadline passes."""
    deadline = time.monotonic() + timeout
    while not condition():
        if time.monotonic() > deadline:
            raise AssertionError(f"timed out after {timeout:.0f} s waiting for {what}")
        await pilot.pause(0.05)


@pytest.fixture
def wait():
    """The :func:`wait_for` helper as a fixture (importlib mode: no sibling imports)."""
    return wait_for


def screen_lines(app) -> list[str]:
    """The text of every row of the terminal as the compositor draws it."""
    return ["".join(segment.text for segment in strip)
            for strip in app.screen._compositor.render_strips()]


@pytest.fixture
def screen_rows():
    """:func:`screen_lines` as a fixture: what a user sees, row by row."""
    return screen_lines


async def live_on_port(app, pilot, port: str):
    """Open the live screen on ``port`` and wait for a second of samples in its ring;
    returns the screen (its ``feed`` is the real acquisition chain)."""
    from tuktuk_tui.ui.screens.live import LiveScreen

    app.push_screen(LiveScreen(port))
    await pilot.pause()
    live = app.screen
    await wait_for(pilot, lambda: live.feed.ring is not None and live.feed.ring.total > 250, 15,
                   "a second of samples through the pty")
    return live


@pytest.fixture
def live_streaming():
    """:func:`live_on_port` as a fixture."""
    return live_on_port


class PtyTukTuk:
    """A pseudo-terminal with a writer thread that plays :func:`road_bytes` in real time,
    as ``tuktuk simulate`` does; ``pause()``/``resume()`` make the link fall silent (a Bluetooth
    drop that does not close the port, acquisition.md) and come back with frames lost."""

    def __init__(self, *, seed: int = 1, rate_x: float = 1.0) -> None:
        import os
        import threading
        import tty

        self.master, self.slave = os.openpty()
        tty.setraw(self.slave)
        self.port = os.ttyname(self.slave)
        self.seed = seed
        self.rate_x = rate_x
        self._stop = threading.Event()
        self._paused = threading.Event()
        self.sent_s = 0.0
        self._thread = threading.Thread(target=self._run, daemon=True, name="pty-tuktuk")

    def start(self) -> "PtyTukTuk":
        self._thread.start()
        return self

    def _run(self) -> None:
        import os

        chunk_s = 0.04  # HC-05-like bursts of ≈10 frames
        t0 = time.monotonic()
        position = 0.0
        while not self._stop.is_set():
            due = t0 + position / self.rate_x
            wait = due - time.monotonic()
            if wait > 0 and self._stop.wait(wait):
                break
            data = road_bytes(chunk_s, start_s=position, seed=self.seed)
            position += chunk_s
            if self._paused.is_set():
                continue  # samples produced but never sent: lost frames, as on the radio
            try:
                os.write(self.master, data)
            except OSError:
                break
            self.sent_s = position

    def pause(self) -> None:
        self._paused.set()

    def resume(self) -> None:
        self._paused.clear()

    def stop(self) -> None:
        import os

        self._stop.set()
        self._thread.join(2)
        for fd in (self.master, self.slave):
            try:
                os.close(fd)
            except OSError:
                pass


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
