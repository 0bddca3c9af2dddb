"""Deterministic wire bytes for the app tests: a replay without a thread and a pty tuk-tuk.

The bytes are encoded exactly as the firmware frames them and go through the real
:class:`~tuktuk_tui.device.decoder.FrameDecoder` into the real ring buffer and, when
recording, into a real :class:`~tuktuk_tui.recording.session.Session` on disk.
"""

from __future__ import annotations

import time

import numpy as np

from tuktuk_tui.device.decoder import FrameDecoder
from tuktuk_tui.device.protocol import encode_config_frame, encode_sample_frames

__all__ = ["FS", "PtyTukTuk", "ReplayAcquisition", "road_bytes", "swaying_bytes"]

FS = 250


def road_bytes(seconds: float, *, start_s: float = 0.0, seed: int = 1, bumps=()) -> bytes:
    """Wire bytes of a seeded, tuk-tuk-like signal: body ≈1.1 Hz on the seat, wheel ≈10 Hz
    on the differential, at 250 Hz and ±2 g (16384 LSB/g).

    ``bumps``: (t_s, peak m/s²) shocks: a 52 ms half-sine of ``peak`` on the seat's z, the
    same on the differential's z 40 ms before (the wheel meets the pothole first)."""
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
    for at_s, peak in bumps:
        for col, lead in ((2, 0), (5, 10)):
            k = np.arange(13)
            i = int(round(at_s * FS)) - lead - i0 + k
            inside = (i >= 0) & (i < n)
            counts[i[inside], col] += g * peak / 9.80665 * np.sin(np.pi * k[inside] / 13)
    head = encode_config_frame(i0, i0 * 4000) if i0 == 0 else b""
    return head + encode_sample_frames(idx, idx * 4000, counts.astype(np.int16), 3)


def swaying_bytes(seconds: float, *, start_s: float = 0.0, seed: int = 1) -> bytes:
    """Wire bytes of a seat that sways sideways (1 Hz, 0.045 g on x) over the gentle vertical
    ride of :func:`road_bytes`: a_w z alone is "not uncomfortable", the seat's total value a_v
    (0.40 m/s²) "a little uncomfortable"."""
    rng = np.random.default_rng(seed + int(start_s * 10))
    i0, n = int(round(start_s * FS)), int(round(seconds * FS))
    idx = np.arange(i0, i0 + n)
    t = idx / FS
    g = 16384
    counts = np.zeros((n, 6))
    counts[:, 0] = g * 0.045 * np.sin(2 * np.pi * 1.0 * t)
    counts[:, 2] = g * (1 + 0.06 * np.sin(2 * np.pi * 1.1 * t) + 0.02 * np.sin(2 * np.pi * 5 * t))
    counts[:, 5] = g * (1 + 0.15 * np.sin(2 * np.pi * 10 * t))
    counts[:, [1, 3, 4]] = rng.normal(0, 100, (n, 3))
    head = encode_config_frame(i0, i0 * 4000) if i0 == 0 else b""
    return head + encode_sample_frames(idx, idx * 4000, counts.astype(np.int16), 3)


class ReplayAcquisition:
    """Stands where :class:`tuktuk_tui.acquire.reader.Acquisition` stands, without a thread:
    :meth:`advance` decodes the next seconds of recorded bytes into the ring and the session."""

    def __init__(self, ring, *, seed: int = 1, initial_s: float = 20.0, bumps=(),
                 source=None) -> None:
        self.ring = ring
        self.source = source
        self.seed = seed
        self.bumps = tuple(bumps)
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
        if self.source is None:
            data = road_bytes(seconds, start_s=self.position_s, seed=self.seed, bumps=self.bumps)
        else:
            data = self.source(seconds, start_s=self.position_s, seed=self.seed)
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


class PtyTukTuk:
    """A pseudo-terminal with a writer thread that plays :func:`road_bytes` in real time,
    as ``tuktuk simulate`` does; ``pause()``/``resume()`` make the link fall silent (a Bluetooth
    drop that does not close the port) and come back with frames lost."""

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
            i0 = int(round(position * FS))
            if i0 and i0 % (2 * FS) == 0:
                # The firmware repeats its config frame every 2 s, so a reader that opened the
                # port after the first one (pyserial's open flushes the input) still learns it.
                data = encode_config_frame(i0, i0 * 4000) + data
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
