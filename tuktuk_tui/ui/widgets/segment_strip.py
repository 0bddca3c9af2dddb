"""One line with the route's segments, numbered for the digit keys, the current one highlighted."""

from __future__ import annotations

from rich.text import Text

from tuktuk_tui.safe_text import printable

from tuktuk_tui.fieldtest.route import RouteTemplate
from tuktuk_tui.ui.widgets.quiet_static import QuietStatic

__all__ = ["SegmentStrip", "abbreviate"]


def abbreviate(segment: str) -> str:
    """``"left curve 3"`` → ``"L3"``, ``"right curve"`` → ``"R"``: initials of the first word
    plus any digits, so 16 segments fit in 80 columns."""
    words = segment.split()
    if not words:
        return "?"
    digits = "".join(w for w in words if w.isdigit())
    return words[0][0].upper() + digits


class SegmentStrip(QuietStatic):
    """``1:S1 2:L1 …`` with the segment in progress in reverse video."""

    DEFAULT_CSS = """
    SegmentStrip { height: 1; }
    """
    """One line."""

    def show(self, route: RouteTemplate, current: str | None) -> None:
        """Redraw for ``route`` with ``current`` (None: nothing marked yet)."""
        colours = self.app.theme_variables
        text = Text("seg ", style="bold")
        for number, segment in enumerate(route.segments, start=1):
            key = str(number % 10) if number <= 10 else " "
            short = abbreviate(segment)
            label = printable(f"{key}:{short}" if number <= 10 else short)
            if segment == current:
                text.append(label, style=f"bold reverse {colours.get('accent', '')}")
            else:
                text.append(label)
            text.append(" ")
        self.show_text(text)
