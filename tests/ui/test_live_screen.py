"""Live screen key paths over a replay of recorded bytes (real decoder, ring, session on disk)."""

from __future__ import annotations

import json

from tuktuk_tui.ui.app import TuktukApp
from tuktuk_tui.ui.screens.live import LiveScreen
from tuktuk_tui.fieldtest.plan import TestPlan
from tuktuk_tui.ui.widgets.lap_panel import LapPanel
from tuktuk_tui.ui.widgets.spectrum_plot import SpectrumPlot
from tuktuk_tui.ui.widgets.trace_plot import TracePlot


def _manifest(feed) -> dict:
    return json.loads((feed.session.path / "manifest.json").read_text())


async def _live(app, pilot, feed):
    app.push_screen(LiveScreen("replay://seed-1", feed=feed))
    await pilot.pause()
    return app.screen


async def test_lap_with_segments_is_saved_at_once(options, replay_feed):
    options.plan = TestPlan.parse("40 x1 700m")  # expected 63 s
    app = TuktukApp(options)
    feed = replay_feed()
    async with app.run_test(size=(80, 24)) as pilot:
        live = await _live(app, pilot, feed)
        assert isinstance(live, LiveScreen)
        await pilot.press("l")
        assert feed.recording and feed.open_lap()["speed_kmh"] == 40.0
        lap = _manifest(feed)["laps"][0]
        assert lap["t_end"] is None and lap["run"] == 1

        await pilot.press("space")
        feed.acquisition.advance(5)
        await pilot.press("space")
        feed.acquisition.advance(5)
        await pilot.press("space")
        names = [m["name"] for m in _manifest(feed)["laps"][0]["segments"]]
        assert names == ["straight 1", "left curve 1", "straight 2"]  # on disk already

        await pilot.press("u")
        assert [m["name"] for m in _manifest(feed)["laps"][0]["segments"]] == [
            "straight 1", "left curve 1"]
        await pilot.press("8")  # digit jump: segment 8 of the campus loop
        assert _manifest(feed)["laps"][0]["segments"][-1]["name"] == "right curve"
        await pilot.press("space")  # and the big key continues after the jumped-to segment
        assert _manifest(feed)["laps"][0]["segments"][-1]["name"] == "straight 5"

        # lap timer: 10 s in, not off; 70 s in (63 s expected, +11 %) it warns
        live.redraw()
        assert not live.query_one(LapPanel).has_class("-off")
        feed.acquisition.advance(60)
        live.redraw()
        reading = live.lap_reading()
        assert abs(reading.timing.elapsed_s - 70.0) < 0.01
        assert reading.timing.off and live.query_one(LapPanel).has_class("-off")

        await pilot.press("e")
        lap = _manifest(feed)["laps"][0]
        assert lap["t_end"] is not None and abs(lap["t_end"] - lap["t_start"] - 70) < 0.01
        assert "OFF >10 %: l repeats it" in live.message
        # an off-time lap is to repeat, not done: l drives it again
        assert app.plan.next_pending(feed.laps()).label == "40 km/h run 1"
        await pilot.press("l")
        assert feed.open_lap()["speed_kmh"] == 40.0 and len(feed.laps()) == 2
        feed.acquisition.advance(63)
        await pilot.press("e")
        assert "OFF" not in live.message
        assert app.plan.next_pending(feed.laps()) is None
        await pilot.press("l")  # plan complete: refused with a message, no crash
        assert "complete" in live.message and feed.open_lap() is None


async def test_spectrum_peaks_and_comfort_from_analysis(options, replay_feed):
    app = TuktukApp(options)
    feed = replay_feed()
    async with app.run_test(size=(80, 24)) as pilot:
        live = await _live(app, pilot, feed)
        view = feed.view()
        # the replay has a 1.1 Hz body mode on the seat and a 10 Hz wheel mode on the
        # differential; Welch at ≈0.45 Hz resolution finds both within one bin
        assert abs(view.spectrum.sprung_hz - 1.1) < 0.3
        assert abs(view.spectrum.unsprung_hz - 10.0) < 0.5
        live.redraw()
        assert view.comfort.running_a_v is not None and view.comfort.running_a_v > 0
        assert view.comfort.a_v is None  # no lap: nothing "since the lap started"
        assert view.comfort.label == "not uncomfortable"
        caption = live.query_one(SpectrumPlot).caption
        assert "sprung 1.1" in caption and "unsprung 10.0 Hz" in caption
        await pilot.press("l")
        feed.acquisition.advance(2)
        live.redraw()
        assert feed.view().comfort.a_v is not None
        # the average restarts with the lap: 2 s in, no segment of this lap yet
        assert feed.spectrum() is None
        assert feed.spectrum_note() == "waiting for 4 s of samples of this lap"


async def test_wrong_keys_say_why_and_never_crash(options, replay_feed):
    app = TuktukApp(options)
    feed = replay_feed()
    async with app.run_test(size=(80, 24)) as pilot:
        live = await _live(app, pilot, feed)
        await pilot.press("e")
        assert "no lap is running" in live.message
        await pilot.press("space")
        assert "inside a lap" in live.message
        await pilot.press("u")
        assert "no segment mark" in live.message
        for key in "zqwxyk!@#$%^&*()-=+;'\\,.<>":
            await pilot.press(key)
        assert app.screen is live and app.is_running
        await pilot.press("l", "e", "e")
        assert "no lap is running" in live.message


async def test_axis_freeze_and_record_toggle(options, replay_feed):
    app = TuktukApp(options)
    feed = replay_feed()
    async with app.run_test(size=(80, 24)) as pilot:
        live = await _live(app, pilot, feed)
        traces = live.query_one(TracePlot)
        assert traces.axis == 2
        await pilot.press("a")
        assert traces.axis == 0 and "x axis" in live.message
        await pilot.press("a")
        assert traces.axis == 1
        await pilot.press("a")
        assert traces.axis == 2

        live.redraw()
        shown = traces.last_t
        await pilot.press("f")
        assert live.has_class("-frozen")
        feed.acquisition.advance(3)
        live.redraw()
        assert traces.last_t == shown  # frozen: the traces stay still
        await pilot.press("f")
        live.redraw()  # a tick that brings a new spectrum leaves the traces to the next one
        live.redraw()
        assert traces.last_t > shown

        await pilot.press("r")
        assert feed.recording
        folder = feed.session.path
        feed.acquisition.advance(1)
        await pilot.press("r")
        assert not feed.recording
        manifest = json.loads((folder / "manifest.json").read_text())
        assert manifest["status"] == "closed" and manifest["frames"] == 250
        assert (folder / "samples.csv").read_text().count("\n") == 251  # header + 1 s


async def test_disconnect_asks_while_a_lap_runs(options, replay_feed):
    app = TuktukApp(options)
    feed = replay_feed()
    async with app.run_test(size=(80, 24)) as pilot:
        live = await _live(app, pilot, feed)
        await pilot.press("l")
        await pilot.press("d")
        assert type(app.screen).__name__ == "ConfirmDialog"
        await pilot.press("n")
        assert app.screen is live and feed.open_lap() is not None
        await pilot.press("d")
        await pilot.press("y")
        await pilot.pause()
        assert type(app.screen).__name__ == "ConnectScreen"
        assert feed.acquisition.stopped and not feed.recording
        laps = json.loads((next(options.recordings_dir.iterdir()) / "manifest.json").read_text())["laps"]
        assert laps[0]["t_end"] is not None  # the running lap was ended, not lost
