"""A sequence counter that steps back is said in one line of the 80x24 live screen, and the
link panel's lost-frame count stays what the device time allows.

A pty plays 250 Hz frames in real time (real acquisition); after the screen is up the u16
counter steps back by 300 while the device clock runs on.
"""

from __future__ import annotations

import os
import threading
import time
import tty

import numpy as np

from tuktuk_tui.device import protocol as P
from tuktuk_tui.ui.app import TuktukApp

from tests.support import wait_for
from tests.support.screen import live_on_port, screen_lines

FS = 250


class SteppingTukTuk:
    """Frames at rest in bursts of 10 every 40 ms, a config frame every 2 s; after
    :meth:`step_back` the counter runs 300 below the sample index."""

    def __init__(self) -> None:
        self.master, self.slave = os.openpty()
        tty.setraw(self.slave)
        self.port = os.ttyname(self.slave)
        self.offset = 0
        self._stop = threading.Event()
        self._thread = threading.Thread(target=self._run, daemon=True)
        self._thread.start()

    def step_back(self) -> None:
        self.offset = 65536 - 300

    def _run(self) -> None:
        t0, i = time.monotonic(), 0
        counts = np.zeros((10, 6), np.int16)
        counts[:, 2] = counts[:, 5] = 16384
        while not self._stop.wait(max(0.0, t0 + i / FS - time.monotonic())):
            idx = np.arange(i, i + 10)
            data = P.encode_config_frame(i, i * 4000) if i % (2 * FS) == 0 else b""
            data += P.encode_sample_frames((idx + self.offset) & 0xFFFF, idx * 4000, counts, 3)
            try:
                os.write(self.master, data)
            except OSError:
                return
            i += 10

    def stop(self) -> None:
        self._stop.set()
        self._thread.join(2)
        os.close(self.master)
        os.close(self.slave)


async def test_a_counter_stepping_back_is_one_line_and_not_65k_lost(options):
    sim = SteppingTukTuk()
    app = TuktukApp(options)
    try:
        async with app.run_test(size=(80, 24)) as pilot:
            live = await live_on_port(app, pilot, sim.port)
            sim.step_back()
            await wait_for(pilot, lambda: live.message.startswith("lost frames capped"), 15,
                           "the capped-count message")
            message = live.message
            assert len(message) <= 80, message
            assert "seq claims 65236, device time allows 0" in message, message
            stats = live.feed.acquisition.stats()
            assert stats.lost_frames == 0 and stats.decoder["seq_jumps_capped"] == 1
            await pilot.pause()
            assert message in "\n".join(screen_lines(app))
    finally:
        sim.stop()
