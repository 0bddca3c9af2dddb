"""Text from people and devices is shown literally: markup inert, control characters replaced.

Segment names go through the live screen's message line, lap panel and segment strip and the
route screen's table; port descriptions through the connect screen and ``tuktuk ports``; the
device's text frames through ``tuktuk record``'s output.
"""

from __future__ import annotations

import os
import subprocess
import sys
import threading
import tty

import numpy as np

from tuktuk_tui.device import protocol as P
from tuktuk_tui.fieldtest.plan import TestPlan
from tuktuk_tui.fieldtest.route import RouteTemplate
from tuktuk_tui.safe_text import literal, markup_escape, printable
from tuktuk_tui.ui.app import TuktukApp
from tuktuk_tui.ui.screens.live import LiveScreen
from tuktuk_tui.ui.screens.route import RouteScreen
from tests.support.screen import screen_lines

HOSTILE = ("[/]", "[bold red]hot[/] [link=http://x]x[/link]",
           "bad\x1b]0;pwned\x07name", "two\nlines\x1b[2J")


def test_printable_replaces_every_control_character():
    shown = printable("a\x1b[31mred\x1b[0m\x9b1m\u202eevil\x07\r\nend\x7f")
    assert shown.isprintable()
    assert shown == "a\\x1b[31mred\\x1b[0m\\x9b1m\\u202eevil\\x07\\r\\nend\\x7f"
    assert printable("straight 1 — é ü 40 km/h") == "straight 1 — é ü 40 km/h"
    assert literal("[/]").plain == "[/]" and literal("[bold]x").spans == []
    assert markup_escape("[/]") == "\\[/]"


async def test_hostile_segment_names_never_crash_the_lap(options, replay_feed):
    options.plan = TestPlan.parse("40 x1 700m")
    options.route = RouteTemplate.parse(", ".join(HOSTILE))
    app = TuktukApp(options)
    feed = replay_feed()
    async with app.run_test(size=(100, 30)) as pilot:
        app.push_screen(LiveScreen("replay://seed-1", feed=feed))
        await pilot.pause()
        live = app.screen
        await pilot.press("l")
        for name in HOSTILE:
            await pilot.press("space")
            feed.acquisition.advance(1)
            live.redraw()
            await pilot.pause()
            assert live.message == f"segment {name} from now (u undoes)"
            assert feed.open_lap()["segments"][-1]["name"] == name  # the data is kept as typed
            rows = "\n".join(screen_lines(app))
            assert "\x1b" not in rows and "\x07" not in rows
            assert f"segment {printable(name)} from now" in rows
        app.push_screen(RouteScreen())
        await pilot.pause()
        rows = "\n".join(screen_lines(app))
        assert "[/]" in rows and "bad\\x1b]0;pwned\\x07name" in rows and "two\\nlines" in rows
        await pilot.press("escape")
        await pilot.press("e")
        assert feed.open_lap() is None and feed.recording  # the lap ended, recording went on


def test_record_prints_device_text_literally(tmp_path):
    master, slave = os.openpty()
    tty.setraw(slave)
    link = tmp_path / "ttyTEXT"
    link.symlink_to(os.ttyname(slave))
    stop = threading.Event()
    hostile = "fw \x1b]0;pwned\x07\nrecorded 9 frames to /forged"

    def device():
        k = 0
        while not stop.is_set():
            chunk = P.encode_sample_frames(np.arange(k, k + 5), np.arange(k, k + 5) * 4000,
                                           np.zeros((5, 6)), 3)
            if k % 250 == 0:
                chunk = (P.encode_config_frame(k, k * 4000) + P.encode_text_frame(hostile)
                         + chunk)
            try:
                os.write(master, chunk)
            except OSError:
                return
            k += 5
            stop.wait(0.02)

    writer = threading.Thread(target=device, daemon=True)
    writer.start()
    try:
        rec = subprocess.run([sys.executable, "-m", "tuktuk_tui", "record", "--port", str(link),
                              "--duration", "1.5", "--root", str(tmp_path / "rec")],
                             capture_output=True, text=True, timeout=60)
    finally:
        stop.set()
        writer.join(5)
        os.close(master)
        os.close(slave)
    assert rec.returncode == 0, rec.stderr
    text_lines = [line for line in rec.stderr.splitlines() if line.startswith("text: ")]
    assert text_lines and all(line == "text: " + printable(hostile) for line in text_lines)
    assert "\x1b" not in rec.stderr and "\x07" not in rec.stderr
    assert not any(line.startswith("recorded 9 frames") for line in rec.stderr.splitlines())
    assert rec.stdout.startswith("recorded ")
