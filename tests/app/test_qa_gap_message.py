"""A link gap is said in one line of the 80x24 live screen, readable to its end.

The message line showed the acquisition's full gap text, "link gap 855 frames lost between
70.593 s and 74.017 s (link lost: /tmp/ttyQA: d", cut at the 80th column (tmux, a
``tuktuk simulate --link-loss``); after a restart of the simulator it read "0 frames lost"
where the number is unknown. The pty plays a drop that loses frames (real acquisition).
"""

from __future__ import annotations

from tuktuk_tui.app import TuktukApp
from tuktuk_tui.screens.live import LiveScreen


def _screen_text(app) -> str:
    """Every row of the terminal as the compositor draws it, joined."""
    return "\n".join("".join(segment.text for segment in strip)
                     for strip in app.screen._compositor.render_strips())


async def test_gap_message_fits_one_line(options, pty_tuktuk, wait):
    sim = pty_tuktuk()
    app = TuktukApp(options)
    async with app.run_test(size=(80, 24)) as pilot:
        app.push_screen(LiveScreen(sim.port))
        await pilot.pause()
        live = app.screen
        feed = live.feed
        await wait(pilot, lambda: feed.ring is not None and feed.ring.total > 250, 15,
                   "a second of samples through the pty")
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
        assert message in _screen_text(app)
