"""The rig check on the live screen: ``tuktuk simulate`` at rest on a real pty (with sensor
faults and a wrong rate) → pyserial → acquisition thread → the check's window → the check in
a worker → one go / no-go line with the fixes, and the verdict in the session's manifest."""

from __future__ import annotations

import json

import pytest

from tuktuk_tui.ui.app import TuktukApp
from tuktuk_tui.ui.screens.live import LiveScreen
from tuktuk_tui.ui.widgets.rig_verdict import RigVerdict

from tests.support import wait_for
from tests.support.screen import screen_lines
from tests.support.simulators import simulators_at_rest

pytestmark = pytest.mark.slow


@pytest.fixture
def at_rest(tmp_path):
    """Start ``tuktuk simulate --speed 0`` (plus faults) on a pty; returns its path."""
    with simulators_at_rest(tmp_path, duration_s=60, prefix="ttyREST") as start:
        yield start


async def _verdict(app, pilot, port: str):
    app.push_screen(LiveScreen(port))
    await pilot.pause()
    live = app.screen
    widget = live.query_one(RigVerdict)
    return live, widget


async def _wait_verdict(pilot, widget, app):
    return await wait_for(pilot, lambda: widget.watch.status().check, 40, "the rig verdict",
                          shows=lambda: "\n".join(screen_lines(app)))


def _manifest(folder) -> dict:
    return json.loads((folder / "manifest.json").read_text())


async def test_clean_rig_is_go_and_stored_in_the_session_recording_already(options, at_rest):
    port = at_rest()
    app = TuktukApp(options)
    async with app.run_test(size=(80, 24)) as pilot:
        live, widget = await _verdict(app, pilot, port)
        assert widget.display and widget.watch.status().check is None
        await pilot.press("r")  # recording before the verdict: it is written when it comes
        folder = live.feed.session.path
        check = await _wait_verdict(pilot, widget, app)
        assert check.go, [f.line() for f in check.findings]
        await pilot.pause(0.3)
        text = "\n".join(screen_lines(app))
        assert "rig check GO: rig ready (" in text, text
        assert widget.has_class("-go") and not widget.has_class("-no-go")
        stored = await wait_for(pilot, lambda: _manifest(folder).get("rig_check"), 10,
                                "the verdict in the manifest")
        assert stored == check.as_dict()  # the shape `tuktuk check --session` stores
        assert stored["go"] is True and stored["samples"] >= 900
        assert stored["figures"]["rate"]["configured_hz"] == 250
        assert {f["sensor"] for f in stored["findings"]} >= {"seat", "diff", "device", "link"}


async def test_upside_down_seat_is_no_go_with_its_fix_and_stored_when_recording_starts(
        options, at_rest):
    port = at_rest("--sensor-fault", "seat:upside-down")
    app = TuktukApp(options)
    async with app.run_test(size=(80, 24)) as pilot:
        live, widget = await _verdict(app, pilot, port)
        check = await _wait_verdict(pilot, widget, app)
        assert not check.go
        await pilot.pause(0.3)
        lines = screen_lines(app)
        text = "\n".join(lines)
        assert "rig check NO-GO: 1 problem(s): seat gravity" in text, text
        assert "mounted upside down" in text and "fix: turn the sensor" in text, text
        assert widget.has_class("-no-go")
        await pilot.press("r")  # recording after the verdict: the new session gets it
        stored = _manifest(live.feed.session.path)["rig_check"]
        assert stored["go"] is False and stored["verdict"] == check.verdict()
        gravity = next(f for f in stored["findings"]
                       if (f["sensor"], f["item"]) == ("seat", "gravity"))
        assert gravity["level"] == "no-go" and gravity["fix"].startswith("turn the sensor")


async def test_clone_is_a_warning_and_c_checks_again(options, at_rest):
    port = at_rest("--sensor-fault", "diff:clone")
    app = TuktukApp(options)
    async with app.run_test(size=(80, 24)) as pilot:
        live, widget = await _verdict(app, pilot, port)
        first = await _wait_verdict(pilot, widget, app)
        assert first.go and "1 warning(s)" in first.verdict()
        await pilot.pause(0.3)
        text = "\n".join(screen_lines(app))
        assert "diff who_am_i warning: 0x98" in text, text
        await pilot.press("c")
        assert "keep the tuk-tuk still" in live.message
        assert widget.watch.status().check is None  # a new window, the old verdict gone
        again = await _wait_verdict(pilot, widget, app)
        assert again is not first and again.go
        await pilot.press("l")
        await pilot.press("c")  # not while driving: the check is for a rig at rest
        assert "runs at rest, between laps" in live.message
        assert widget.watch.status().check is again


async def test_wrong_rate_is_no_go(options, at_rest):
    port = at_rest("--rate", "100")
    app = TuktukApp(options)
    async with app.run_test(size=(80, 24)) as pilot:
        _live, widget = await _verdict(app, pilot, port)
        check = await _wait_verdict(pilot, widget, app)
        assert not check.go
        await pilot.pause(0.3)
        text = "\n".join(screen_lines(app))
        assert "rig check NO-GO" in text and "device rate" in text, text
        assert "streams 100 Hz, the test plan expects 250 Hz" in text, text


async def test_a_replay_has_no_rig_line(options, replay_feed):
    app = TuktukApp(options)
    async with app.run_test(size=(80, 24)) as pilot:
        app.push_screen(LiveScreen("replay://seed-1", feed=replay_feed()))
        await pilot.pause()
        widget = app.screen.query_one(RigVerdict)
        assert not widget.display
        await pilot.press("c")
        assert "no rig check on this link" in app.screen.message


async def test_the_virtual_tuktuk_stands_still_for_the_check_then_idles(options):
    from tuktuk_tui.ui.screens.connect import ConnectScreen

    options.list_ports = lambda: []
    app = TuktukApp(options)
    async with app.run_test(size=(80, 24)) as pilot:
        assert isinstance(app.screen, ConnectScreen)
        await pilot.press("v")
        await wait_for(pilot, lambda: isinstance(app.screen, LiveScreen) and app.screen.feed, 40,
                       "the live screen")
        simulator = app.simulator
        widget = app.screen.query_one(RigVerdict)
        await wait_for(pilot, lambda: "speed 0 km/h" in simulator.output, 10, "the stop")
        check = await _wait_verdict(pilot, widget, app)
        await wait_for(pilot, lambda: simulator.output[-1] == "speed 30 km/h", 10,
                       "the idle speed again")
        levels = {(f.sensor, f.item): f.level for f in check.findings}
        assert levels[("seat", "noise")] == "ok" and levels[("diff", "noise")] == "ok", \
            [f.line() for f in check.findings]
        assert check.go, [f.line() for f in check.findings]
