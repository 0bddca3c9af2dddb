"""A DataTable that shows one of the report owner's tables, narrowed to the columns that fit."""

from __future__ import annotations

import math
from typing import Any, Sequence

from textual.widgets import DataTable

__all__ = ["ReportTable", "format_cell", "SHORTER"]

#: Replacements tried, in order, when a table is wider than the terminal (80 columns): the
#: Annex C labels are the widest cells of the comfort and tuning tables.
SHORTER: tuple[tuple[str, str], ...] = (("uncomfortable", "uncomf."),)

_PADDING = 2  # DataTable's cell padding: one column either side
_SCROLLBAR = 2  # the vertical scrollbar of a long table


def format_cell(value: Any) -> str:
    """Numbers to 3 significant decimals, NaN as ``–``, None as empty."""
    if value is None:
        return ""
    if isinstance(value, bool):
        return "yes" if value else "no"
    if isinstance(value, float):
        if math.isnan(value):
            return "–"
        return f"{value:.3g}" if abs(value) < 1000 else f"{value:.0f}"
    return str(value)


def _widths(headers: Sequence[str], rows: Sequence[Sequence[str]]) -> list[int]:
    return [max([len(h), *(len(r[i]) for r in rows)]) + _PADDING for i, h in enumerate(headers)]


class ReportTable(DataTable):
    """Shows a ``report_bundle.Table`` (name, caption, headers, rows) by column name."""

    def show(self, table, columns: Sequence[str] | None = None,
             rename: dict[str, str] | None = None, *, width: int | None = None,
             blank: dict[str, str] | None = None) -> None:
        """Replace the content with ``table``'s ``columns`` (all when None).

        ``width`` (terminal columns): when the table is wider, the long labels are shortened
        (:data:`SHORTER`), then the last columns are left out, so what is shown is never cut
        in the middle of a number (``columns`` lists the most important first). ``blank`` gives
        the text of an empty cell per column (the comfort matrix's whole-recording row has no
        lap number: ``{"lap": "all"}``).
        """
        self.clear(columns=True)
        headers = list(table.headers)
        wanted = [c for c in (columns or headers) if c in headers]
        index = [headers.index(c) for c in wanted]
        rename = rename or {}
        blank = blank or {}
        names = [rename.get(c, c) for c in wanted]
        rows = [[format_cell(row[i]) or blank.get(c, "") for c, i in zip(wanted, index)]
                for row in table.rows]
        if width is not None:
            room = max(20, width - _SCROLLBAR)
            for long, short in SHORTER:
                if sum(_widths(names, rows)) <= room:
                    break
                rows = [[cell.replace(long, short) for cell in row] for row in rows]
            widths = _widths(names, rows)
            keep = 1
            while keep < len(widths) and sum(widths[: keep + 1]) <= room:
                keep += 1
            names, rows = names[:keep], [row[:keep] for row in rows]
        self.add_columns(*names)
        for row in rows:
            self.add_row(*row)
