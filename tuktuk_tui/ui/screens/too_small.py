"""The screen shown while the terminal is smaller than 80×24: one clear line, nothing cut.

The live screen's panels need 80×24 (two plots of 40 columns beside 28-column panels); below
that, labels were cut mid-word and the current segment disappeared. This screen lies over
whatever runs underneath (recording, laps and marks go on) and closes itself when the
terminal is large enough again. ``ctrl+q`` still quits (it asks during a lap).
"""

from __future__ import annotations

from textual.app import ComposeResult
from textual.containers import Center, Middle
from textual.screen import ModalScreen
from textual.widgets import Label

__all__ = ["TooSmallScreen", "MIN_SIZE", "too_small"]

#: The smallest terminal the screens are laid out for (columns, rows).
MIN_SIZE = (80, 24)


def too_small(width: int, height: int) -> bool:
    """Whether a terminal of ``width`` × ``height`` is below :data:`MIN_SIZE`."""
    return width < MIN_SIZE[0] or height < MIN_SIZE[1]


class TooSmallScreen(ModalScreen[None]):
    """``terminal too small: 80×24 needed (now 60×20)``; recording goes on underneath."""

    def compose(self) -> ComposeResult:
        """One centred line."""
        with Middle():
            with Center():
                yield Label(self.line(*self.app.size), id="too-small")
            with Center():
                yield Label("recording and laps go on; ctrl+q quits")

    @staticmethod
    def line(width: int, height: int) -> str:
        """The one line, with the size now."""
        return f"terminal too small: {MIN_SIZE[0]}×{MIN_SIZE[1]} needed (now {width}×{height})"

    def on_resize(self) -> None:
        """Say the new size, or close when the terminal is large enough."""
        width, height = self.app.size
        if not too_small(width, height):
            if self.app.screen is self:  # resize events come in bursts: dismiss once
                self.dismiss(None)
        else:
            self.query_one("#too-small", Label).update(self.line(width, height))
