"""A link gap is said in one line of the 80x24 live screen, readable to its end.

The message line showed the acquisition's full gap text, "link gap 855 frames lost between
70.593 s and 74.017 s (link lost: /tmp/ttyQA: d", cut at the 80th column (tmux, a
``tuktuk simulate --link-loss``); after a restart of the simulator it read "0 frames lost"
where the number is unknown. The pty plays a drop that loses frames (real acquisition).
"""

from __future__ import annotations

from tuktuk_tui.ui.app import TuktukApp


async def test_gap_message_fits_one_line(options, pty_tuktuk, wait, screen_rows, live_streaming):
    sim = pty_tuktuk()
    app = TuktukApp(options)
    async with app.run_test(size=(80, 24)) as pilot:
        live = await live_streaming(app, pilot, sim.port)
        feed = live.feed
        sim.pause()
        await wait(pilot, lambda: feed.view().link.state in ("reconnecting", "silent")
                   or "reconnecting" in live.message, 10, "the drop to be noticed")
        total = feed.ring.total
        sim.resume()
        await wait(pilot, lambda: feed.ring.total > total, 15, "data after the drop")
        await wait(pilot, lambda: live.message.startswith("link gap"), 10, "the gap message")
        message = live.message
        assert len(message) <= 80, message
        assert "frames lost" in message and "link dropped" in message, message
        await pilot.pause()
        assert message in "\n".join(screen_rows(app))
