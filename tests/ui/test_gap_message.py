"""A link gap is said in one line of the 80x24 live screen, readable to its end.

The acquisition's full gap text ("link gap 855 frames lost between 70.593 s and 74.017 s
(link lost: ...") does not fit in 80 columns; the message line says the frames lost and that
the link dropped, within 80 columns. The pty plays a drop that loses frames (real acquisition).
"""

from __future__ import annotations

from tuktuk_tui.ui.app import TuktukApp

from tests.support import wait_for
from tests.support.screen import live_on_port, screen_lines


async def test_gap_message_fits_one_line(options, pty_tuktuk):
    sim = pty_tuktuk()
    app = TuktukApp(options)
    async with app.run_test(size=(80, 24)) as pilot:
        live = await live_on_port(app, pilot, sim.port)
        feed = live.feed
        sim.pause()
        await wait_for(pilot, lambda: feed.view().link.state in ("reconnecting", "silent")
                       or "reconnecting" in live.message, 10, "the drop to be noticed")
        total = feed.ring.total
        sim.resume()
        await wait_for(pilot, lambda: feed.ring.total > total, 15, "data after the drop")
        await wait_for(pilot, lambda: live.message.startswith("link gap"), 10, "the gap message")
        message = live.message
        assert len(message) <= 80, message
        assert "frames lost" in message and "link dropped" in message, message
        await pilot.pause()
        assert message in "\n".join(screen_lines(app))
