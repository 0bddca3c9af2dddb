"""The live spectrum survives a lossy link, says what it shows, and restarts at a lap's start.

The bytes are the firmware's (``FirmwareStream`` with byte corruption), decoded by the real
decoder into the real ring buffer; only the port is replaced, to drive seconds in moments.
"""

from __future__ import annotations

import numpy as np

from tuktuk_tui.acquire.events import AcquisitionStats, LinkState
from tuktuk_tui.acquire.ring import RingBuffer
from tuktuk_tui.device.decoder import FrameDecoder
from tuktuk_tui.fieldtest.live_feed import LiveFeed
from tuktuk_tui.fieldtest.live_spectrum import LiveSpectrum
from tuktuk_tui.sim.faults import Fault
from tuktuk_tui.sim.stream import FirmwareStream
from tuktuk_tui.sim.vehicle import VirtualTukTuk
from tuktuk_tui.ui.app import TuktukApp
from tuktuk_tui.ui.screens.live import LiveScreen
from tuktuk_tui.ui.widgets.spectrum_plot import SpectrumPlot


class LossyReplay:
    """Decodes the virtual tuk-tuk's (corrupted) bytes into the ring on :meth:`advance`."""

    def __init__(self, ring, *, corrupt: float, dropouts=(), seed: int = 3) -> None:
        self.ring = ring
        self.stream = FirmwareStream(VirtualTukTuk(30.0, seed=seed), corrupt=corrupt,
                                     dropouts=dropouts)
        self.decoder = FrameDecoder()

    def start(self) -> None:
        pass

    def stop(self) -> None:
        pass

    def advance(self, seconds: float) -> None:
        self.ring.append(self.decoder.feed(self.stream.next_bytes(int(round(seconds * 250)))))

    def stats(self) -> AcquisitionStats:
        return AcquisitionStats(
            state=LinkState.STREAMING, port="lossy", format="tuktuk-binary", bytes_per_s=6000.0,
            frames_per_s=250.0, reconnects=0, losses=0, gaps=0, recording=False,
            latest_t=self.ring.latest_t(), decoder=self.decoder.stats.as_dict(),
            device={"rate_hz": 250})

    def start_recording(self, session) -> None:
        pass

    def stop_recording(self) -> None:
        pass


def _feed(now, recordings, **kwargs) -> LiveFeed:
    ring = RingBuffer(30.0, 2500.0)
    feed = LiveFeed("lossy://", ring=ring, recordings_dir=recordings, clock=lambda: now[0],
                    acquisition=LossyReplay(ring, **kwargs))
    feed.start()
    return feed


def test_a_lossy_link_still_gives_a_spectrum_within_seconds(recordings):
    now = [0.0]
    feed = _feed(now, recordings, corrupt=1e-3)
    for second in range(1, 13):
        feed.acquisition.advance(1.0)
        now[0] = float(second)
        feed.spectrum()
    stats = feed.acquisition.stats()
    assert stats.lost_frames > 20  # about 2 CRC errors a second at 1e-3 per byte
    view = feed.spectrum()
    assert view is not None and view.bridged_frames > 0
    assert view.n_averages >= 3 and view.note.endswith(f"{view.n_averages} segments")
    # the bridge is for this view only: the ring still holds the gaps
    assert np.count_nonzero(np.diff(feed.ring.snapshot().seq) > 1) > 0


def test_without_a_spectrum_the_caption_says_why(recordings):
    now = [0.0]
    # a frame lost every 0.5 s is bridged; a 1 s dropout every 3 s never leaves 4 s
    feed = _feed(now, recordings, corrupt=0.0, dropouts=(Fault(1.0, 1.0, 3.0),))
    for second in range(1, 9):
        feed.acquisition.advance(1.0)
        now[0] = float(second)
        assert feed.spectrum() is None
    assert feed.spectrum_note().startswith("waiting for 4 s without gaps: link losing ")


def test_the_bridge_fills_short_runs_only():
    spectrum = LiveSpectrum()
    seq = np.r_[0:10, 20:30, 31:40]  # 10 lost (40 ms at 250 Hz): bridged; 1 lost: bridged
    x = np.column_stack([seq, 2 * seq]).astype(float)
    out_seq, out_x = spectrum.bridge(seq, x, 250.0)
    assert out_seq.tolist() == list(range(40)) and np.allclose(out_x[:, 1], 2 * out_x[:, 0])
    assert spectrum.bridged == 11
    seq = np.r_[40:50, 61:70]  # 11 lost: longer than 40 ms, the segment ends
    out_seq, _ = spectrum.bridge(seq, np.zeros((seq.size, 2)), 250.0)
    assert out_seq.tolist() == seq.tolist() and spectrum.bridged == 11


async def test_the_average_restarts_when_a_lap_starts(options, recordings):
    now = [0.0]
    feed = _feed(now, recordings, corrupt=0.0)
    for second in range(1, 25):
        feed.acquisition.advance(1.0)
        now[0] = float(second)
        feed.spectrum()
    before = feed.spectrum()
    assert before is not None and before.n_averages >= 9
    app = TuktukApp(options)
    async with app.run_test(size=(80, 24)) as pilot:
        app.push_screen(LiveScreen("lossy://", feed=feed))
        await pilot.pause()
        live = app.screen
        await pilot.press("l")
        assert feed.open_lap() is not None and feed.spectrum() is None
        assert feed.spectrum_note() == "waiting for 4 s of samples of this lap"
        live._compute_spectrum(feed, live.query_one(SpectrumPlot), (50, 10), "dark")
        plot = live.query_one(SpectrumPlot)
        for _ in range(100):
            await pilot.pause(0.05)
            if plot.caption.startswith("waiting"):
                break
        assert plot.caption.startswith("waiting")
        for second in range(25, 31):
            feed.acquisition.advance(1.0)
            now[0] = float(second)
        after = feed.spectrum()
        assert after is not None and after.n_averages < before.n_averages
        assert after.seconds <= 6.0 + 1e-9
