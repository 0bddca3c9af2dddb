"""A Static that repaints only when its text changed, and relayouts only when its height did."""

from __future__ import annotations

from rich.text import Text
from textual.widgets import Static

__all__ = ["QuietStatic"]


class QuietStatic(Static):
    """Base of the live panels: they are fed on every redraw tick (4–10 Hz), mostly with the
    same text; ``Static.update`` would repaint and re-run the screen's layout each time."""

    _shown: Text | None = None

    def show_text(self, text: Text) -> None:
        """Update with ``text`` unless it is what is shown already."""
        if self._shown is not None and text == self._shown:
            return
        relayout = self._shown is None or text.plain.count("\n") != self._shown.plain.count("\n")
        self._shown = text
        self.update(text, layout=relayout)
