"""Text from people and devices, shown literally: control characters replaced, markup inert.

Segment names, plan labels, port descriptions and the device's text frames are data. Written
to a terminal raw, an ANSI or OSC sequence in them would recolour, retitle or move the cursor
(and forge output lines); handed to Rich or Textual as a string, ``[bold]`` would style and
``[/]`` would raise ``MarkupError``. Every place that shows such text goes through one of:

- :func:`printable` for plain output (CLI lines): control characters become visible escapes
  (``\\x1b``, ``\\n``), so one label is one line and sends no command to the terminal;
- :func:`literal` for widgets: a :class:`rich.text.Text` of the printable text, which Textual
  and Rich never parse as markup;
- :func:`markup_escape` where an API takes markup only (notifications).

Examples
--------
>>> printable("left\\x1b]0;pwned\\x07 curve\\n2")
'left\\\\x1b]0;pwned\\\\x07 curve\\\\n2'
>>> literal("[/]").plain
'[/]'
>>> markup_escape("[bold]x")
'\\\\[bold]x'
"""

from __future__ import annotations

import unicodedata

from rich.markup import escape
from rich.text import Text

__all__ = ["printable", "literal", "markup_escape"]

_NAMED = {"\n": "\\n", "\r": "\\r", "\t": "\\t"}


def _visible(ch: str) -> str:
    if ch in _NAMED:
        return _NAMED[ch]
    code = ord(ch)
    return f"\\x{code:02x}" if code <= 0xFF else f"\\u{code:04x}"


def printable(text: object) -> str:
    """``text`` with every control or format character replaced by a visible escape.

    Covers C0, DEL, C1 (ESC, CSI, OSC start all control sequences) and Unicode format
    characters such as bidirectional overrides, which reorder what the terminal shows.
    """
    s = str(text)
    if s.isprintable():
        return s
    # Spaces (Zs: no-break, thin ...) are not "printable" to Python but harmless to show.
    return "".join(ch if ch.isprintable() or unicodedata.category(ch) == "Zs" else _visible(ch)
                   for ch in s)


def literal(text: object, style: str = "") -> Text:
    """A Rich :class:`~rich.text.Text` of ``printable(text)``: shown as typed, never as markup."""
    return Text(printable(text), style=style)


def markup_escape(text: object) -> str:
    """``printable(text)`` with Rich markup escaped, for APIs that read markup."""
    return escape(printable(text))
