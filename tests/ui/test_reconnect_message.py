"""A dropped link says "reconnecting" for as long as it lasts, in one line of 80x24.

- The line fits 80 columns, the port's reason included.
- A silent port reopens at once; "reconnecting" stays until samples come again, rather than
  "link up reconnected" every second of the drop while no sample comes.
The pty falls silent as a Bluetooth drop does (real acquisition thread).
"""

from __future__ import annotations

from tuktuk_tui.ui.app import TuktukApp

from tests.support import wait_for
from tests.support.screen import live_on_port, screen_lines


async def test_reconnecting_is_said_through_the_drop_in_one_line(options, pty_tuktuk):
    sim = pty_tuktuk()
    app = TuktukApp(options)
    async with app.run_test(size=(80, 24)) as pilot:
        live = await live_on_port(app, pilot, sim.port)
        feed = live.feed
        sim.pause()
        acquisition = feed.acquisition
        await wait_for(pilot, lambda: acquisition.reconnects >= 2, 15,
                       "the silent port reopened twice")
        await pilot.pause()
        message = live.message
        assert message.startswith("link lost: reconnecting"), message
        assert len(message) <= 80, message
        assert message in "\n".join(screen_lines(app))
        total = feed.ring.total
        sim.resume()
        await wait_for(pilot, lambda: feed.ring.total > total, 15, "data after the drop")
        await wait_for(pilot, lambda: live.message.startswith("link gap"), 10, "the gap message")


async def test_a_vanished_port_still_says_reconnecting(options, pty_tuktuk):
    # A port that disappears (an rfcomm device, the simulator's --link-loss removing its
    # link, a closed pty) fails to reopen: "open_failed" made the line "link connecting
    # cannot open /tmp/ttyQA: [Errno 2] could not open port /tmp/ttyQA: [Errno 2] No such fi"
    # (cut at 80) in the middle of the drop.
    sim = pty_tuktuk()
    app = TuktukApp(options)
    async with app.run_test(size=(80, 24)) as pilot:
        live = await live_on_port(app, pilot, sim.port)
        feed = live.feed
        sim.stop()  # both ends closed: the pty device is gone
        await wait_for(pilot, lambda: feed.view().link.state == "reconnecting"
                       and "cannot" in feed.link_detail.lower(), 15, "a failed reopen")
        await pilot.pause()
        message = live.message
        assert message.startswith("link lost: reconnecting"), message
        assert message in "\n".join(screen_lines(app))
