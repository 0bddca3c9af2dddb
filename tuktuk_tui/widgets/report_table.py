"""A DataTable that shows one of the report owner's tables, narrowed to the columns that fit."""

from __future__ import annotations

import math
from typing import Any, Sequence

from textual.widgets import DataTable

__all__ = ["ReportTable", "format_cell"]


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


class ReportTable(DataTable):
    """Shows a ``report_bundle.Table`` (name, caption, headers, rows) by column name."""

    def show(self, table, columns: Sequence[str] | None = None,
             rename: dict[str, str] | None = None) -> None:
        """Replace the content with ``table``'s ``columns`` (all when None)."""
        self.clear(columns=True)
        headers = list(table.headers)
        wanted = [c for c in (columns or headers) if c in headers]
        index = [headers.index(c) for c in wanted]
        rename = rename or {}
        self.add_columns(*[rename.get(c, c) for c in wanted])
        for row in table.rows:
            self.add_row(*[format_cell(row[i]) for i in index])
