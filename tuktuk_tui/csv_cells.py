"""CSV cells that are safe to open in a spreadsheet.

A spreadsheet runs a text cell that begins with ``=``, ``+``, ``-`` or ``@`` as a formula
(``=cmd|'/c calc'!A1``, ``=HYPERLINK(...)``), and some also do after a leading tab or carriage
return. The OWASP rule for CSV injection: prefix such a cell with a single quote, so the
spreadsheet shows it as text, and quote every field that holds a separator, so it stays one
cell in a ``,`` locale and in a ``;`` locale alike. Numbers are written as numbers: only text
taken from people or devices (lap labels, segment names, notes) goes through here.

Every CSV the tool writes (the report bundle's tables, ``tuktuk export``) uses these helpers.
"""

from __future__ import annotations

import csv
import io
import math
import numbers
from typing import Any, Iterable, Sequence

__all__ = ["FORMULA_PREFIXES", "safe_text", "csv_field", "csv_value", "csv_document"]

#: First characters that make a spreadsheet read a cell as a formula (OWASP CSV injection).
FORMULA_PREFIXES = ("=", "+", "-", "@", "\t", "\r")


def safe_text(text: str) -> str:
    """``text`` with a leading ``'`` when it begins like a formula.

    Examples
    --------
    >>> safe_text("=HYPERLINK(\\"http://x\\";\\"y\\")")
    '\\'=HYPERLINK("http://x";"y")'
    >>> safe_text("left curve 2")
    'left curve 2'
    """
    return "'" + text if text.startswith(FORMULA_PREFIXES) else text


def csv_field(text: str) -> str:
    """One CSV field for a text cell: neutralised, and quoted when it holds ``,`` ``;`` ``"``
    or a line break (RFC 4180 quoting; ``;`` as well because ``;`` locales split on it)."""
    text = safe_text(str(text))
    if any(c in text for c in ',;"\r\n'):
        return '"' + text.replace('"', '""') + '"'
    return text


def csv_value(x: Any) -> str:
    """A cell in full precision: floats as ``repr`` (NaN/inf empty), text neutralised."""
    if x is None:
        return ""
    if isinstance(x, str):
        return safe_text(x)
    if isinstance(x, (bool, numbers.Integral)):
        return str(x)
    try:  # Python and numpy floats alike
        number = float(x)
    except (TypeError, ValueError):
        return safe_text(str(x))
    return repr(number) if math.isfinite(number) else ""


def csv_document(headers: Sequence[str], rows: Iterable[Sequence[Any]]) -> str:
    """A whole CSV text with ``\\n`` line ends; every cell through :func:`csv_value`."""
    buf = io.StringIO()
    writer = csv.writer(buf, lineterminator="\n")
    writer.writerow([safe_text(h) for h in headers])
    for row in rows:
        writer.writerow([csv_value(x) for x in row])
    return buf.getvalue()
