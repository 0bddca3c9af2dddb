"""A Static that repaints only when its text changed, and relayouts only when its height did."""

from __future__ import annotations

from rich.text import Text
from textual.widgets import Static

__all__ = ["QuietStatic"]


class QuietStatic(Static):
    """Base of the live panels: they are fed on every redraw tick (4–10 Hz), mostly with the
    same text; ``Static.update`` would repaint and re-run the screen's layout each time.

    The height that matters is the *wrapped* one: a line that grows past the panel's width
    (a long session name, a longer label) takes one more row without one more newline, and
    without a relayout that row would be cut off (the panel keeps its old height).
    """

    _shown: Text | None = None
    _rows: int | None = None

    def show_text(self, text: Text) -> None:
        """Update with ``text`` unless it is what is shown already."""
        if self._shown is not None and text == self._shown:
            return
        rows = self.wrapped_rows(text)
        relayout = self._shown is None or rows != self._rows
        self._shown, self._rows = text, rows
        self.update(text, layout=relayout)

    def wrapped_rows(self, text: Text) -> int:
        """Rows ``text`` takes at the panel's current content width (newlines when unknown)."""
        width = self.content_size.width
        if width <= 0:
            return text.plain.count("\n") + 1
        return len(text.wrap(self.app.console, width))

    def on_resize(self) -> None:
        """A new width can change the wrapped height: measure again at the next update."""
        self._shown = None
