"""The live screen on the real path: pty → pyserial link → acquisition thread → decoder →
session on disk → ring buffer → widgets. A link drop mid-lap shows "reconnecting", the lap
goes on and the gap is written to the manifest."""

from __future__ import annotations

import json

from tuktuk_tui.ui.app import TuktukApp
from tuktuk_tui.ui.screens.live import LiveScreen
from tuktuk_tui.ui.widgets.link_health import LinkHealth

from tests.support import wait_for
from tests.support.screen import live_on_port


async def test_live_over_a_pty_records_a_lap_and_marks_a_link_drop(options, pty_tuktuk):
    sim = pty_tuktuk()
    app = TuktukApp(options)
    async with app.run_test(size=(80, 24)) as pilot:
        live = await live_on_port(app, pilot, sim.port)
        feed = live.feed
        await wait_for(pilot, lambda: live.query_one(LinkHealth).has_class("-bad") is False and
                       feed.view().link.state == "streaming", 5, "link streaming")
        before_lap = feed.ring.total
        await pilot.press("l")
        await pilot.press("space")
        folder = feed.session.path
        sim.pause()
        await wait_for(pilot, lambda: "reconnecting" in live.message or feed.view().link.state
                       in ("reconnecting", "silent"), 10, "the drop to be noticed")
        assert feed.open_lap() is not None  # the lap goes on
        total = feed.ring.total
        sim.resume()
        await wait_for(pilot, lambda: feed.ring.total > total + 125, 15, "data after the drop")
        after_drop = feed.ring.total - total
        await wait_for(pilot, lambda: json.loads((folder / "manifest.json").read_text())["gaps"],
                       10, "the gap in the manifest")
        await pilot.press("space")
        await pilot.press("e")
        manifest = json.loads((folder / "manifest.json").read_text())
        lap = manifest["laps"][0]
        assert [m["name"] for m in lap["segments"]] == ["straight 1", "left curve 1"]
        gap = manifest["gaps"][0]
        assert lap["t_start"] < gap["t_start"] < gap["t_end"] < lap["t_end"]
        assert gap["lost_frames"] > 0
        await pilot.press("d")
        await pilot.pause()
        seen = feed.ring.total - before_lap
    assert (folder / "raw.bin").stat().st_size > 0
    final = json.loads((folder / "manifest.json").read_text())
    # Recording starts at l; how many samples arrive before the pause depends on the
    # machine's load (CI once recorded exactly 250), so the bounds come from the ring: at
    # least what arrived after the drop, at most what arrived from l to d.
    assert final["status"] == "closed"
    assert after_drop <= final["frames"] <= seen, (after_drop, final["frames"], seen)
    assert (folder / "samples.csv").read_text().count("\n") == final["frames"] + 1


async def test_virtual_tuktuk_key_starts_tuktuk_simulate_on_a_pty(options):
    from tuktuk_tui.ui.screens.connect import ConnectScreen

    options.list_ports = lambda: []
    app = TuktukApp(options)
    async with app.run_test(size=(80, 24)) as pilot:
        assert isinstance(app.screen, ConnectScreen)
        await pilot.press("v")
        await wait_for(pilot, lambda: isinstance(app.screen, LiveScreen) and app.screen.feed, 20,
                       "the live screen")
        live = app.screen
        assert live.virtual and live.port.startswith("/dev/pts/")
        simulator = app.simulator
        assert simulator.running and simulator.port == live.port
        await wait_for(pilot, lambda: live.feed.ring is not None and live.feed.ring.total > 250, 15,
                       "a second of the virtual tuk-tuk's samples")
        assert live.feed.view().link.crc_errors == 0
        # From the very first samples seat z reads about +1 g: the acquisition holds samples
        # until the firmware's first config frame (every 2 s) says ±4 g. (They were once
        # scaled at the decoder's default ±2 g and read 0.5 g for up to 2 s.)
        first = live.feed.ring.snapshot().seat[:125, 2]
        assert 8.8 < float(first.mean()) < 10.8, float(first.mean())
        await wait_for(pilot, lambda: (live.feed._stats().device or {}).get("range_g") == 4,
                   10, "the config frame")
        total = live.feed.ring.total
        await wait_for(pilot, lambda: live.feed.ring.total > total + 250, 10, "a second more")
        z = live.feed.ring.snapshot().seat[-125:, 2]
        assert 8.8 < float(z.mean()) < 10.8
    assert not simulator.running  # stopped with the app


async def test_full_disk_stops_recording_and_the_live_view_goes_on(options, pty_tuktuk, tmp_path):
    import subprocess
    import uuid

    import pytest

    small = tmp_path / f"small-{uuid.uuid4().hex[:6]}"
    small.mkdir()
    mounted = subprocess.run(["mount", "-t", "tmpfs", "-o", "size=256k", "tmpfs", str(small)],
                             capture_output=True, text=True)
    if mounted.returncode != 0:
        pytest.skip(f"cannot mount a small tmpfs here (needs root): {mounted.stderr.strip()}")
    try:
        options.recordings_dir = small
        sim = pty_tuktuk(rate_x=8.0)  # 2000 frames/s: the 256 KB disk fills in about a second
        app = TuktukApp(options)
        async with app.run_test(size=(80, 24)) as pilot:
            app.push_screen(LiveScreen(sim.port))
            await pilot.pause()
            live = app.screen
            feed = live.feed
            await wait_for(pilot, lambda: feed.ring is not None and feed.ring.total > 100, 10, "data")
            await pilot.press("l")
            assert feed.recording or "RECORDING STOPPED" in live.message, live.message
            await wait_for(pilot, lambda: "RECORDING STOPPED" in live.message, 20, "the disk to fill")
            assert "disk full" in live.message
            await wait_for(pilot, lambda: not feed.recording, 5, "recording off")
            live.redraw()
            assert live.query_one("#recording").has_class("-alert")
            total = feed.ring.total
            await wait_for(pilot, lambda: feed.ring.total > total + 500, 10, "the live view going on")
            await pilot.press("e")
            assert "recording had stopped" in live.message
            await pilot.press("l")  # a new recording on the full disk: refused, clearly
            assert "disk" in live.message.lower() and not feed.recording
            assert app.is_running and app.screen is live
        # the refused second recording may leave an empty folder behind (session.py's business)
        (folder,) = [p for p in small.iterdir() if (p / "manifest.json").exists()]
        manifest = json.loads((folder / "manifest.json").read_text())
        assert manifest["laps"][0]["speed_kmh"] == 20.0  # the lap's start survived
    finally:
        subprocess.run(["umount", "-l", str(small)], capture_output=True)  # lazy: open files


async def test_port_option_connects_at_start(options, pty_tuktuk):
    sim = pty_tuktuk()
    options.port = sim.port
    options.list_ports = lambda: []
    app = TuktukApp(options)
    async with app.run_test(size=(80, 24)) as pilot:
        await wait_for(pilot, lambda: isinstance(app.screen, LiveScreen) and app.screen.feed and
                       app.screen.feed.ring is not None and app.screen.feed.ring.total > 0, 10,
                       "the live screen streaming")
        assert app.screen.port == sim.port


async def test_virtual_tuktuk_drives_each_lap_at_its_speed(options):
    """l tells the virtual tuk-tuk the lap's speed, e the idle speed between laps; the wheel's
    vibration follows (a class C road is rougher in time at 40 km/h than at 20 km/h), and d
    stops the child and says so."""
    import numpy as np

    from tuktuk_tui.ui.screens.connect import ConnectScreen
    from tuktuk_tui.fieldtest.plan import TestPlan

    options.list_ports = lambda: []
    options.plan = TestPlan.parse("20 40 x1 700m")
    app = TuktukApp(options)
    async with app.run_test(size=(80, 24)) as pilot:
        await pilot.press("v")
        await wait_for(pilot, lambda: isinstance(app.screen, LiveScreen) and app.screen.feed, 20,
                       "the live screen")
        live, simulator = app.screen, app.simulator
        feed = live.feed
        await wait_for(pilot, lambda: feed.ring is not None and feed.ring.total > 250, 15,
                       "samples")

        def wheel_rms_after(total: int) -> float:
            block = feed.ring.snapshot()
            new = block.diff[-(feed.ring.total - total):, 2]
            return float(np.std(new))

        async def lap(speed: str, *keys: str) -> float:
            await pilot.press(*keys)
            await wait_for(pilot, lambda: f"speed {speed} km/h" in simulator.output, 5,
                       f"the simulator to drive at {speed} km/h")
            start = feed.ring.total + 125  # half a second of pty backlog at the old speed
            await wait_for(pilot, lambda: feed.ring.total > start + 1000, 15, "4 s of the lap")
            rms = wheel_rms_after(start)
            await pilot.press("e")
            await wait_for(pilot, lambda: simulator.output[-1] == "speed 30 km/h", 5, "idle speed")
            return rms

        slow = await lap("20", "l")
        # the short 20 km/h lap is off its 126 s, so l would repeat it: the plan screen
        # drives the highlighted 40 km/h row instead
        fast = await lap("40", "p", "down", "l", "escape")
        assert [lap["speed_kmh"] for lap in feed.laps()] == [20.0, 40.0]
        assert fast > 1.3 * slow, (slow, fast)
        await pilot.press("d")
        await wait_for(pilot, lambda: isinstance(app.screen, ConnectScreen), 5, "the connect screen")
        assert not simulator.running and app.simulator is None
        assert "virtual tuk-tuk stopped" in str(app.screen.query_one("#connect-status").render())
