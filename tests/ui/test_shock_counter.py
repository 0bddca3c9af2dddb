"""The live view's shock counter: fed from the live data path, it counts the seat's shocks
since the lap's start and shows the last one's size, at 80×24 under the recording panel; the
shocks it counts live are those the recorded lap holds afterwards (``tuktuk shocks``)."""

from __future__ import annotations

from tuktuk_tui.ui.app import TuktukApp
from tuktuk_tui.ui.screens.live import LiveScreen
from tuktuk_tui.ui.widgets.shock_counter import ShockCounter

from tests.support.screen import screen_lines

#: Two potholes inside the first lap (device seconds, seat peak m/s²); the replay starts with
#: 20 s in the ring and the lap starts at its end.
BUMPS = ((24.0, 6.0), (27.0, -5.0))


def _counter_row(app) -> str:
    return next((row for row in screen_lines(app) if "shocks" in row), "")


async def test_shocks_are_counted_live_and_reset_at_a_lap_start(options, replay_feed):
    from tuktuk_tui.recording.road_events import road_events

    feed = replay_feed(bumps=BUMPS)
    app = TuktukApp(options)
    async with app.run_test(size=(80, 24)) as pilot:
        app.push_screen(LiveScreen("replay://seed-1", feed=feed))
        await pilot.pause()
        live = app.screen
        await pilot.press("l")  # lap 1 starts (and the recording)
        live.redraw()
        await pilot.pause()
        assert "shocks 0" in _counter_row(app), screen_lines(app)
        feed.acquisition.advance(10.0)  # both potholes
        live.redraw()
        await pilot.pause()
        row = _counter_row(app)
        reading = live.query_one(ShockCounter)
        assert "shocks 2 (2 road)" in row, row
        shown = float(row.split("last ")[1].split(" m/s²")[0])
        assert -5.8 < shown < -4.2  # the second pothole, its sign kept
        # the whole panel column still fits: the recording panel keeps its last line above
        text = "\n".join(screen_lines(app))
        assert "free disk 11.5 GB" in text and reading.size.height == 1
        await pilot.press("e")
        await pilot.pause()
        # the recorded lap holds the same shocks (the offline definition, same threshold)
        lap = road_events(feed.session.path, 1).laps[0]
        events = lap.shocks.events
        assert len(events) == 2 and all(e.road_input for e in events)
        assert abs(events[-1].peak - shown) <= 0.1
        await pilot.press("l")  # lap 2: the count starts again
        live.redraw()
        await pilot.pause()
        assert "shocks 0" in _counter_row(app), _counter_row(app)
        assert "last" not in _counter_row(app)
