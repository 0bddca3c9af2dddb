"""What a user sees in a Textual app under the pilot, read through public API.

:func:`screen_lines` reads the rows of the terminal from :meth:`textual.app.App.export_screenshot`
(the SVG the snapshot tests compare): each text run in it is placed at its column by its x
coordinate, and a row is padded to the terminal's width as a terminal shows it.
"""

from __future__ import annotations

import html
import re

from tests.support.waiting import wait_for

__all__ = ["live_on_port", "screen_lines"]

# One run of text of the exported SVG: x of its first cell, its width in px, the row it is
# clipped to, the text (spaces as &#160;).
_RUN = re.compile(r'<text [^>]*?x="([\d.]+)" y="[\d.]+" textLength="([\d.]+)" '
                  r'clip-path="url\(#[\w-]+-line-(\d+)\)">(.*?)</text>')


def screen_lines(app) -> list[str]:
    """The text of every row of the app's terminal, as the screen draws it.

    Examples
    --------
    ``assert any("link streaming" in row for row in screen_lines(app))`` inside
    ``async with app.run_test(size=(80, 24)) as pilot``.
    """
    width, height = app.size
    rows = [[" "] * width for _ in range(height)]
    # rich writes every space as &#160; (a no-break space) so that the SVG keeps it
    runs = [(float(x), float(length), int(row), html.unescape(text).replace("\xa0", " "))
            for x, length, row, text in _RUN.findall(app.export_screenshot())]
    # Cell width in px: every run is as wide as its characters (len, not cell_len, in rich).
    cell = next((length / len(text) for _, length, _, text in runs if text), 1.0)
    for x, _, row, text in runs:
        col = round(x / cell)
        for k, ch in enumerate(text):
            if row < height and col + k < width:
                rows[row][col + k] = ch
    return ["".join(r) for r in rows]


async def live_on_port(app, pilot, port: str):
    """Open the live screen on ``port`` and wait for a second of samples in its ring;
    returns the screen (its ``feed`` is the real acquisition chain)."""
    from tuktuk_tui.ui.screens.live import LiveScreen

    app.push_screen(LiveScreen(port))
    await pilot.pause()
    live = app.screen
    await wait_for(pilot, lambda: live.feed.ring is not None and live.feed.ring.total > 250, 15,
                   "a second of samples through the pty")
    return live
