"""A footer that wraps its keys onto several rows, so every key is visible at 80 columns."""

from __future__ import annotations

import math

from textual.app import ComposeResult
from textual.widgets import Footer

__all__ = ["KeyFooter"]


class KeyFooter(Footer):
    """Textual's :class:`~textual.widgets.Footer` laid out as a grid over several rows.

    The stock footer is one scrolling row; at 80×24 the live screen has more keys than fit, and
    a key that scrolled away is a key the engineer in the tuk-tuk cannot see. The
    number of columns is the largest whose widest cells still fit the terminal's width.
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
    """Grid layout; columns and their widths are set in :meth:`compose`."""

    def compose(self) -> ComposeResult:
        """Compose the stock footer keys, then size the grid to the terminal width."""
        children = list(super().compose())
        widths = [_cell_width(child) for child in children]
        available = max(20, self.app.size.width or 80)
        columns = [available]
        for n in range(min(8, max(1, len(widths))), 0, -1):
            columns = [max(widths[j::n], default=0) for j in range(n)]
            if sum(columns) <= available:
                break
        self.styles.grid_size_columns = len(columns)
        self.styles.grid_columns = " ".join(str(w) for w in columns)
        self.styles.height = max(1, math.ceil(len(children) / len(columns)))
        yield from children


def _cell_width(key) -> int:
    """Characters a compact footer key needs: key, space, description, one space of margin."""
    return len(getattr(key, "key_display", "")) + 1 + len(getattr(key, "description", "")) + 2
