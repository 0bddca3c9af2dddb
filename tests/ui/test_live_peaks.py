"""The live sprung/unsprung readout on the virtual tuk-tuk is steady and says how precise it is.

The virtual tuk-tuk's wheel hop is heavily damped (ζ ≈ 0.4 at 9.4 Hz undamped): the
differential's PSD is flat within 20 % from ≈ 7.5 to 11 Hz, so the highest bin of a 20 s
Welch (9 averages) wanders between 6.5 and 13.5 Hz from one second to the next. Reference
figures for seeds 5 and 1 at 30/40 km/h over 60 s once the 60 s average is full: the unsprung
readout stays within 8.8–10.0 Hz (spread ≤ 0.9 Hz) and carries a ± of about 2 Hz; the sprung
one within 1.05–1.3 Hz.

The bytes are the firmware's (``FirmwareStream``), decoded by the real decoder into the real
ring buffer; only the port is replaced, to run 2 minutes of driving in a few seconds.
"""

from __future__ import annotations

import numpy as np
import pytest

from tuktuk_tui.ui.app import TuktukApp
from tuktuk_tui.device.decoder import FrameDecoder
from tuktuk_tui.acquire.ring import RingBuffer
from tuktuk_tui.ui.screens.live import LiveScreen
from tuktuk_tui.fieldtest.live_feed import LiveFeed
from tuktuk_tui.sim.virtual import FirmwareStream, VirtualTukTuk
from tuktuk_tui.ui.widgets.spectrum_plot import SpectrumPlot

from tests.support import wait_for


class VirtualReplay:
    """Stands where the acquisition stands: decodes the virtual tuk-tuk's bytes into the ring
    on :meth:`advance` (no thread, no real time)."""

    def __init__(self, ring, *, speed_kmh: float, seed: int, initial_s: float = 30.0) -> None:
        self.ring = ring
        self.stream = FirmwareStream(VirtualTukTuk(speed_kmh, seed=seed))
        self.decoder = FrameDecoder()
        self.initial_s = initial_s

    def start(self) -> None:
        self.advance(self.initial_s)

    def stop(self) -> None:
        pass

    def advance(self, seconds: float) -> None:
        self.ring.append(self.decoder.feed(self.stream.next_bytes(int(round(seconds * 250)))))

    def stats(self):
        from tuktuk_tui.acquire.events import AcquisitionStats, LinkState

        return AcquisitionStats(
            state=LinkState.STREAMING, port="virtual", format="tuktuk-binary", bytes_per_s=6000.0,
            frames_per_s=250.0, reconnects=0, losses=0, gaps=0, recording=False,
            latest_t=self.ring.latest_t(), decoder={}, device={"rate_hz": 250})

    def start_recording(self, session) -> None:
        pass

    def stop_recording(self) -> None:
        pass


def _feed(speed_kmh: float, seed: int, now: list[float], recordings) -> LiveFeed:
    ring = RingBuffer(30.0, 2500.0)
    feed = LiveFeed("virtual://", ring=ring, recordings_dir=recordings, clock=lambda: now[0],
                    acquisition=VirtualReplay(ring, speed_kmh=speed_kmh, seed=seed))
    feed.start()
    return feed


@pytest.mark.parametrize("speed_kmh, seed", [(30, 5), (40, 1)])
def test_unsprung_peak_is_steady_over_a_minute(speed_kmh, seed, recordings):
    now = [0.0]
    feed = _feed(speed_kmh, seed, now, recordings)
    sprung, unsprung, pm = [], [], []
    for second in range(30 + 60):  # 30 s in the ring at start: the 60 s average fills first
        feed.acquisition.advance(1.0)
        now[0] += 1.0
        view = feed.spectrum()
        if second >= 30:
            sprung.append(view.sprung_hz)
            unsprung.append(view.unsprung_hz)
            pm.append(getattr(view, "unsprung_pm_hz", None))
    unsprung = np.array(unsprung)
    assert 8.0 <= unsprung.min() and unsprung.max() <= 11.0, unsprung
    assert np.ptp(unsprung) < 1.5, unsprung  # the 20 s highest bin: 3.5-5 Hz
    # honest: the broad wheel hop is shown with its ±, never to one decimal alone
    assert all(p is not None and 1.0 <= p <= 4.0 for p in pm), pm
    assert 0.9 <= min(sprung) and max(sprung) <= 1.45 and np.ptp(sprung) < 0.35, sprung
    assert view.n_averages == 29 and view.resolution_hz == 0.25  # 60 s of 4 s segments


async def test_caption_shows_the_broad_wheel_hop_with_its_range(options):
    now = [0.0]
    feed = _feed(30, 5, now, options.recordings_dir)
    for _ in range(30):  # a full minute averaged before the screen opens
        feed.acquisition.advance(1.0)
        now[0] += 1.0
        feed.spectrum()
    app = TuktukApp(options)
    async with app.run_test(size=(80, 24)) as pilot:
        app.push_screen(LiveScreen("virtual://", feed=feed))
        await pilot.pause()
        live = app.screen
        plot = live.query_one(SpectrumPlot)
        await wait_for(pilot, lambda: "unsprung" in plot.caption, 10, "a spectrum caption")
        view = feed.spectrum()
        lo, hi = view.unsprung_range_hz
        assert f"unsprung {lo:.1f}–{hi:.1f} Hz" in plot.caption
        # the range is the search band's or narrower; a centroid ± half of it reached outside
        assert 5.0 <= lo < view.unsprung_hz < hi <= 20.0
        assert len(plot.caption) <= plot.size.width  # fits the 50 columns at 80x24
