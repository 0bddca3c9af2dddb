"""Time goes on during an outage: the lap timer runs on the host clock, and a mark made while
no samples arrive keeps the moment it was pressed, flagged "marked during a gap".

A real pty falls silent as a Bluetooth drop does (real acquisition thread, decoder, session).
"""

from __future__ import annotations

import json
import time

from tuktuk_tui.fieldtest.live_feed import MARKED_IN_GAP
from tuktuk_tui.fieldtest.plan import TestPlan
from tuktuk_tui.ui.app import TuktukApp
from tests.support import wait_for
from tests.support.screen import live_on_port


async def test_marks_and_lap_timer_during_an_outage(options, pty_tuktuk):
    options.plan = TestPlan.parse("40 x1 700m")
    sim = pty_tuktuk()
    app = TuktukApp(options)
    async with app.run_test(size=(80, 24)) as pilot:
        live = await live_on_port(app, pilot, sim.port)
        feed = live.feed
        await pilot.press("l")
        await pilot.press("space")
        assert feed.open_lap() is not None
        # The link's clock mapping while samples flow: device time = host time - offset.
        t_dev, host = feed.acquisition.last_arrival()
        offset = host - t_dev
        sim.pause()
        total = feed.ring.total
        await wait_for(pilot, lambda: feed.device_now()[1], 10, "the outage to be noticed")
        timer_1 = live.lap_reading().timing.elapsed_s
        await wait_for(pilot, lambda: live.lap_reading().timing.elapsed_s > timer_1 + 1.0, 10,
                   "the lap timer to run on during the outage")
        await wait_for(pilot, lambda: live.link_outage, 10, "the link loss to be reported")
        pressed = time.monotonic()
        await pilot.press("space")
        assert "marked during a gap" in live.message
        mark = feed.open_lap()["segments"][-1]
        assert mark["note"] == MARKED_IN_GAP
        # within 0.3 s of the moment it was pressed (the bursts are 40 ms apart)
        assert abs(mark["t"] - (pressed - offset)) < 0.3, (mark["t"], pressed - offset)
        assert mark["t"] > feed.ring.latest_t() + 1.0  # not stamped at the loss
        sim.resume()
        await wait_for(pilot, lambda: feed.ring.total > total + 50, 15, "samples after the drop")
        await pilot.press("space")
        last = feed.open_lap()["segments"][-1]
        assert "note" not in last and last["t"] > mark["t"]
        await pilot.press("e")
        path = feed.session.path
        manifest = json.loads((path / "manifest.json").read_text())
        lap = manifest["laps"][0]
        assert [m.get("note") for m in lap["segments"]] == [None, MARKED_IN_GAP, None]
        assert lap["t_start"] < lap["segments"][1]["t"] < lap["t_end"]
