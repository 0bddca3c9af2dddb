"""The live spectrum's numerics and its plotext build run in a thread worker, not on the event
loop (so the loop never blocks for more than 100 ms; bench/bench_app.py measures it).

A replay of recorded bytes (real decoder and ring); the feed's and the plot's methods are
wrapped only to note which thread ran them.
"""

from __future__ import annotations

import threading

from tuktuk_tui.ui.app import TuktukApp
from tuktuk_tui.ui.screens.live import LiveScreen
from tuktuk_tui.ui.widgets.spectrum_plot import SpectrumPlot

from tests.support import wait_for


def _note_thread(owner, name: str, log: list[bool]) -> None:
    original = getattr(owner, name)

    def noted(*args, **kwargs):
        log.append(threading.current_thread() is threading.main_thread())
        return original(*args, **kwargs)

    setattr(owner, name, noted)


async def test_spectrum_is_computed_and_built_in_a_worker(options, replay_feed):
    app = TuktukApp(options)
    feed = replay_feed()
    computed: list[bool] = []
    _note_thread(feed, "spectrum", computed)
    async with app.run_test(size=(80, 24)) as pilot:
        app.push_screen(LiveScreen("replay://seed-1", feed=feed))
        await pilot.pause()
        live = app.screen
        plot = live.query_one(SpectrumPlot)
        prepared: list[bool] = []
        _note_thread(plot, "prepare", prepared)
        first = live._spectrum_shown
        assert first is not None and computed == [True]  # the replay's first, before a frame
        feed.acquisition.advance(3)
        await wait_for(pilot, lambda: live._spectrum_shown is not first, 15, "a new spectrum")
        assert len(computed) >= 2 and not any(computed[1:])  # all later ones in the worker
        assert prepared and not any(prepared)
        # the frame shows the worker's picture: no plotext build on the event loop
        picture = plot._picture
        assert picture is not None and picture.caption == plot.caption
        assert plot.render() is picture.text
        await pilot.resize_terminal(100, 30)  # a picture of the old size is not used
        await pilot.pause()
        assert plot.render() is not picture.text


async def test_analysis_is_warmed_up_in_a_worker_on_a_real_port(options, pty_tuktuk, monkeypatch):
    # scipy's import (≈ 1 s) and the Wk design (≈ 50 ms) ran on the event loop at the first
    # samples; now a worker does them, and comfort waits for it without losing samples.
    from tuktuk_tui.fieldtest.live_feed import LiveFeed

    warmed: list[bool] = []
    original = LiveFeed.warm_up

    def warm_up(self, *args, **kwargs):
        warmed.append(threading.current_thread() is threading.main_thread())
        return original(self, *args, **kwargs)

    monkeypatch.setattr(LiveFeed, "warm_up", warm_up)
    sim = pty_tuktuk()
    app = TuktukApp(options)
    async with app.run_test(size=(80, 24)) as pilot:
        app.push_screen(LiveScreen(sim.port))
        await pilot.pause()
        feed = app.screen.feed
        await wait_for(pilot, lambda: feed.ring is not None and feed.ring.total > 250, 10,
                       "a second of samples through the pty")
        await wait_for(pilot, lambda: feed.view().comfort.running_a_v is not None, 15,
                       "a comfort reading")
        assert warmed == [False]
        # the samples that arrived while warming up were evaluated once it was done (every
        # sample taken from the ring went through the seat's z filter: no lap reset it)
        assert feed._evaluator is not None and feed._consumed > 250
        assert feed._evaluator._axes[2]._n == feed._consumed
