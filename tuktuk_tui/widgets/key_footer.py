"""A footer that wraps its keys onto several rows, so every key is visible at 80 columns."""

from __future__ import annotations

import math

from textual.app import ComposeResult
from textual.widgets import Footer

__all__ = ["KeyFooter"]


class KeyFooter(Footer):
    """Textual's :class:`~textual.widgets.Footer` laid out as a grid of fixed-width key cells.

    The stock footer is one scrolling row; at 80×24 the live screen has more keys than fit, and
    a key that scrolled away is a key the engineer in the tuk-tuk cannot see (DESIGN.md).
    """

    DEFAULT_CSS = """
    KeyFooter {
        layout: grid;
        grid-gutter: 0 0;
        height: auto;
        max-height: 4;
    }
    KeyFooter FooterKey { width: 100%; }
    KeyFooter FooterKey.-command-palette { dock: none; border-left: none; }
    """
    """Grid layout; the number of columns follows the terminal width (see ``_columns``)."""

    CELL_WIDTH = 13
    """Characters per key cell: fits ``space Next seg`` in compact style."""

    def compose(self) -> ComposeResult:
        """Compose the stock footer keys, then size the grid to the terminal width."""
        children = list(super().compose())
        columns = max(1, (self.app.size.width or 80) // self.CELL_WIDTH)
        self.styles.grid_size_columns = columns
        self.styles.height = max(1, math.ceil(len(children) / columns))
        yield from children
