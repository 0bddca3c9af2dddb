"""In a real terminal (tmux, 80×24): the live screen's comfort gauge (a_v beside its label,
the Annex C scale) and the spectrum (ticks at powers of ten, legend, unit) keep their columns;
a glyph the terminal drew two cells wide would shift the side panels out of line."""

from __future__ import annotations

import re

from tests.support import wait_until
from tests.support.tmux_app import app_in_tmux


def test_tmux_live_gauge_and_spectrum_keep_their_columns(tmp_path):
    with app_in_tmux(tmp_path, "--seed", "5", name="tuktuk-live") as app:
        screen = app.screen
        wait_until(lambda: "(m/s²)²/Hz" in screen() and "a_v 1 s" in screen(), timeout=60,
                   what="the gauge and a spectrum", shows=screen, poll_s=0.2)
        lines = screen().splitlines()
        assert all(len(line) <= 80 for line in lines)
        gauge = next(i for i, line in enumerate(lines) if "a_v 1 s" in line)
        column = lines[gauge].index("a_v 1 s")
        label = lines[gauge + 1]
        assert re.match(r"a_v \d\.\d{3} \S", label[column:]), label
        scale, ticks = lines[gauge + 2], lines[gauge + 4]
        assert "┃" in scale and "━" in scale
        assert ticks[column:].split() == [".315", ".63", "1", "1.6", "2.5"], ticks
        # the link panel starts in the gauge's column: nothing drawn two cells wide before it
        link = next(line for line in lines if "link streaming" in line)
        assert link.index("link streaming") == column
        footer = next(line for line in lines if "(m/s²)²/Hz" in line)
        assert "■ seat ■ diff" in footer
        top = next(i for i, line in enumerate(lines) if "┌" in line)  # the spectrum's box
        bottom = next(i for i in range(top, len(lines)) if "└" in lines[i])
        labels = [re.match(r"^\s*(\S+)┤", line) for line in lines[top + 1:bottom]]
        assert all(labels), lines[top:bottom + 1]  # a tick on every row
        assert all(re.fullmatch(r"10|1|0\.1|0\.01|100|1e-?\d+", m.group(1)) for m in labels), \
            lines[top:bottom + 1]
        app.keys("C-q")
