"""A dropped link says "reconnecting" for as long as it lasts, in one line of 80x24.

Two faults seen in tmux (``tuktuk simulate --link-loss``) and on a silent pty:
- the line was "link lost: reconnecting… the lap goes on, the gap is marked (/dev/pts/4:
  silent for 1.0 s)", 90 characters, cut at the 80th column in the port's reason;
- a silent port reopens at once, so every second of the drop "link up reconnected:
  /dev/pts/4" replaced "reconnecting" in the same tick: the engineer read "link up" while
  no sample came.
The pty falls silent as a Bluetooth drop does (real acquisition thread).
"""

from __future__ import annotations

from tuktuk_tui.ui.app import TuktukApp


async def test_reconnecting_is_said_through_the_drop_in_one_line(options, pty_tuktuk, wait,
                                                                 screen_rows, live_streaming):
    sim = pty_tuktuk()
    app = TuktukApp(options)
    async with app.run_test(size=(80, 24)) as pilot:
        live = await live_streaming(app, pilot, sim.port)
        feed = live.feed
        sim.pause()
        acquisition = feed.acquisition
        await wait(pilot, lambda: acquisition.reconnects >= 2, 15,
                   "the silent port reopened twice")
        await pilot.pause()
        message = live.message
        assert message.startswith("link lost: reconnecting"), message
        assert len(message) <= 80, message
        assert message in "\n".join(screen_rows(app))
        total = feed.ring.total
        sim.resume()
        await wait(pilot, lambda: feed.ring.total > total, 15, "data after the drop")
        await wait(pilot, lambda: live.message.startswith("link gap"), 10, "the gap message")


async def test_a_vanished_port_still_says_reconnecting(options, pty_tuktuk, wait, screen_rows,
                                                       live_streaming):
    # A port that disappears (an rfcomm device, the simulator's --link-loss removing its
    # link, a closed pty) fails to reopen: "open_failed" made the line "link connecting
    # cannot open /tmp/ttyQA: [Errno 2] could not open port /tmp/ttyQA: [Errno 2] No such fi"
    # (cut at 80) in the middle of the drop.
    sim = pty_tuktuk()
    app = TuktukApp(options)
    async with app.run_test(size=(80, 24)) as pilot:
        live = await live_streaming(app, pilot, sim.port)
        feed = live.feed
        sim.stop()  # both ends closed: the pty device is gone
        await wait(pilot, lambda: feed.view().link.state == "reconnecting"
                   and "cannot" in feed.link_detail.lower(), 15, "a failed reopen")
        await pilot.pause()
        message = live.message
        assert message.startswith("link lost: reconnecting"), message
        assert message in "\n".join(screen_rows(app))
