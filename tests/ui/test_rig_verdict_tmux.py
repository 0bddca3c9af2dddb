"""The rig check's line in a real terminal: ``tuktuk`` in tmux at 80×24 on ``tuktuk simulate``
at rest with the seat sensor upside down. The NO-GO line and its fix fit the width whole, and
the panels, the segment strip and the footer keep their rows."""

from __future__ import annotations

import re

import pytest

from tests.support import wait_until
from tests.support.tmux_app import app_in_tmux


@pytest.mark.slow
def test_tmux_shows_the_no_go_line_and_its_fix_within_80x24(tmp_path):
    with app_in_tmux(tmp_path, "--speed", "0", "--seed", "3", "--sensor-fault",
                     "seat:upside-down", name="tuktuk-rig") as app:
        screen = app.screen
        wait_until(lambda: "rig check: " in screen(), timeout=30,
                   what="the rig check's progress line", shows=screen, poll_s=0.1)
        wait_until(lambda: "rig check NO-GO" in screen() and "fix:" in screen(), timeout=40,
                   what="the NO-GO line and its fix", shows=screen, poll_s=0.1)
        text = screen()
        lines = text.splitlines()
        assert len(lines) <= 24 and all(len(line) <= 80 for line in lines), text
        verdict = next(line for line in lines if "rig check NO-GO" in line)
        # the whole line: verdict, the item, the key that checks again
        assert verdict.rstrip() == "rig check NO-GO: 1 problem(s): seat gravity · c checks again", text
        at = lines.index(verdict)
        fix = " ".join(line.strip() for line in lines[at + 1:at + 3])
        assert re.fullmatch(r"seat gravity no-go: z reads -\d\.\d\d g: mounted upside down; "
                            r"fix: turn the sensor so that its z axis points up "
                            r"\(component side up\)", fix), text
        # the rest of the screen keeps its rows: the link panel's last line, the segment
        # strip above the verdict, the footer's keys below it
        assert "silence" in text and "seg 1:S1" in text and "Lap start" in text, text
