"""The cells of a delimited text file: its layout from the first lines, its columns streamed.

:func:`layout` decides the separator, the header, the decimal mark and which columns hold a
clock from the lines sniffed at the start of the file (:mod:`.text_stream`).
:func:`read_columns` then streams the body in blocks of :data:`BLOCK_ROWS` lines and converts
only the columns asked for, so memory is the numbers kept (float64) plus one block of text.
Regular blocks go through :func:`numpy.loadtxt` (fast); a block it refuses is read token by
token, which also says exactly what is wrong.
"""

from __future__ import annotations

import math
import re
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from tuktuk_tui.errors import InputError

__all__ = ["BLOCK_ROWS", "CLOCK", "Layout", "clock_seconds", "is_value", "layout",
           "pick_separator", "read_columns", "split"]

#: Lines converted at a time: a few MB of text whatever the file's size.
BLOCK_ROWS = 65536
#: HH:MM:SS with an optional fraction of the second after ``:``, ``.``, ``,`` or ``::``.
CLOCK = re.compile(r"^(\d{1,2}):(\d{2}):(\d{2})(?:(::|[:.,])(\d+))?$")
#: A clock cell, alone or after a date (``2024/03/01/ 13:45:12::123``), one per line.
_BLOCK_CLOCK = re.compile(r"^(?:[^\n]*[ T])?(\d{1,2}):(\d{2}):(\d{2})(?:(?:::|[:.,])(\d+))?$",
                          re.MULTILINE)
_NUMBER = re.compile(r"^[+-]?(\d+([.,]\d*)?|[.,]\d+)([eE][+-]?\d+)?$")
_MISSING = {"", "nan", "null", "none", "na", "n/a", "-"}


def pick_separator(lines) -> str | None:
    """``;``, tab or ``,`` if every line of the second half of the sample has it, else None
    (whitespace)."""
    sample = list(lines)[:200]
    for sep in (";", "\t", ","):
        counts = [ln.count(sep) for ln in sample]
        if counts and min(counts[len(counts) // 2:]) > 0:
            return sep
    return None


def split(line: str, sep: str | None) -> list[str]:
    """The cells of a line, unquoted and stripped."""
    parts = line.split(sep) if sep else line.split()
    return [s.strip().strip('"').strip("'").strip() for s in parts]


def is_value(tok: str) -> bool:
    """A number (decimal point or comma) or a clock time."""
    return bool(_NUMBER.match(tok) or CLOCK.match(tok))


def clock_seconds(tokens) -> np.ndarray:
    """Seconds of the day of ``HH:MM:SS[:f]`` cells, unwrapped past midnight.

    The last field is the decimal fraction of the second whatever its digit count and
    separator: Physics Toolbox writes ``HH:MM:SS:mmm`` (3 digits) or ``:ffff`` (4), the Arduino
    serial monitor ``.mmm``, Serial Studio ``::zzz`` (milliseconds).
    """
    out = np.empty(len(tokens))
    for i, tok in enumerate(tokens):
        m = CLOCK.match(tok)
        if not m:
            raise InputError(f"time value {tok!r} on data row {i + 1} is not HH:MM:SS[:mmm]")
        h, mi, s, _, frac = m.groups()
        out[i] = int(h) * 3600 + int(mi) * 60 + int(s) + (float("0." + frac) if frac else 0.0)
    wrap = np.diff(out) < -12 * 3600  # past midnight
    if wrap.any():
        out[1:] += 86400.0 * np.cumsum(wrap)
    return out


@dataclass
class Layout:
    """Separator, header, names, decimal mark and clock columns of a file, from its head."""

    sep: str | None
    trailing: bool
    header: bool
    names: list
    width: int
    decimal: str
    is_clock: list
    first: int
    rows: list
    empty: list
    clock_of: dict

    def head_floats(self, i: int) -> np.ndarray:
        """Column ``i`` of the head's data rows as float (NaN where not a number)."""
        out = []
        for r in self.rows:
            tok = r[i] if i < len(r) else ""
            tok = tok.replace(",", ".") if self.decimal == "," else tok
            try:
                out.append(float(tok))
            except ValueError:
                out.append(math.nan)
        return np.array(out)


def _clock_cell(tok: str) -> str | None:
    """The clock part of a cell: the cell itself, or the time of a date-and-time cell
    (``2024/03/01/ 13:45:12::123``, ``2024-03-01 13:45:12.123``)."""
    if CLOCK.match(tok):
        return tok
    last = tok.replace("T", " ").split(" ")[-1] if " " in tok or "T" in tok else ""
    return last if CLOCK.match(last) else None


def layout(lines, p: Path, *, header_at: int | None = None, sep: str | None = ...) -> Layout:
    """The layout of a file from its first (blank- and comment-free) lines.

    ``header_at`` : the index of the header line when a known format found it; otherwise the
    header is the last non-numeric line before the first all-numeric one (titles skipped).
    """
    lines = list(lines)
    sep = pick_separator(lines) if sep is ... else sep
    head = [split(ln, sep) for ln in lines[:400]]
    trailing = all(r and r[-1] == "" for r in head[: min(len(head), 50)])
    if trailing:
        # Physics Toolbox ends each line with ';': drop that empty last field.
        head = [r[:-1] if r and r[-1] == "" else r for r in head]
    if header_at is not None:
        first = header_at + 1
    else:
        first = next((i for i, r in enumerate(head) if r and all(is_value(t) or t == "" for t in r)
                      and any(t for t in r)), None)
        if first is None:
            raise InputError(f"{p}: no row of numbers found in the first 64 KB; is this an "
                             "accelerometer text file?")
    rows = head[first:]
    if not rows:
        raise InputError(f"{p}: no data rows after the header; nothing to analyse")
    widths = [len(r) for r in rows]
    width = max(set(widths), key=widths.count)
    names = head[first - 1] if first > 0 else [f"col{i + 1}" for i in range(width)]
    if len(names) != width:
        names = (names + [f"col{i + 1}" for i in range(width)])[:width]
    decimal = "."
    if sep != ",":
        if any(re.match(r"^[+-]?\d+,\d+([eE][+-]?\d+)?$", t) for r in rows[:200] for t in r):
            decimal = ","
    clock_of = {i: _clock_cell(rows[0][i]) is not None for i in range(min(width, len(rows[0])))}
    is_clock = [i < len(rows[0]) and CLOCK.match(rows[0][i]) is not None for i in range(width)]
    empty = [names[i] for i in range(width) if all((r[i] if i < len(r) else "") == "" for r in rows)]
    return Layout(sep, trailing, first > 0, names, width, decimal, is_clock, first, rows, empty,
                  clock_of)


def _cells(line: str, lay: Layout) -> list[str]:
    r = split(line, lay.sep)
    if lay.trailing and r and r[-1] == "":
        r = r[:-1]
    return r


def _float(tok: str, decimal: str, name: str) -> float:
    if tok.lower() in _MISSING:
        return math.nan
    try:
        return float(tok.replace(",", ".") if decimal == "," else tok)
    except ValueError:
        raise InputError(f"column {name!r} holds {tok!r}, not a number; fix the file or choose "
                         "other columns") from None


class _Blocks:
    """Converted blocks of the columns asked for; counts rows and empty cells as it goes."""

    def __init__(self, lay: Layout, cols: list, clock: int | None, p: Path):
        self.lay, self.cols, self.clock, self.p = lay, cols, clock, p
        self.numeric = [c for c in cols if c != clock]
        self.parts: list[np.ndarray] = []
        self.times: list[np.ndarray] = []
        self.n = 0
        self.seen = {c: False for c in cols}
        self.fast = True
        self.notes: list[str] = []

    def add(self, block: list, last: bool) -> None:
        lay = self.lay
        arr = None
        if self.numeric:
            try:
                text = block if lay.decimal == "." else [ln.replace(",", ".") for ln in block]
                arr = np.loadtxt(text, delimiter=lay.sep, usecols=self.numeric, ndmin=2,
                                 dtype=float, comments=None, quotechar='"')
                if arr.shape[0] != len(block) or any(
                        len(_cells(ln, lay)) != lay.width for ln in (block[0], block[-1])):
                    raise ValueError("row count")
                for c in self.numeric:
                    self.seen[c] = True
            except ValueError:
                arr = None
        if arr is None and self.numeric:
            self.fast = False
            arr, block = self._tokens(block, last)
        if self.clock is not None:
            self.times.append(self._clock(block))
            self.seen[self.clock] = True
        if arr is not None:
            self.parts.append(arr)
        self.n += len(block)

    def _clock(self, block: list) -> np.ndarray:
        """Seconds of the day of the clock column of a block: one regular expression over
        the block's cells joined (C speed), cell by cell only to say what is wrong."""
        lay, i = self.lay, self.clock
        sep = lay.sep
        cells = [(ln.split(sep) if sep else ln.split())[i].strip().strip('"') for ln in block]
        found = _BLOCK_CLOCK.findall("\n".join(cells))
        if len(found) == len(cells):
            parts = np.array(found)
            frac = np.char.add("0.", np.where(parts[:, 3] == "", "0", parts[:, 3])).astype(float)
            out = (parts[:, 0].astype(float) * 3600 + parts[:, 1].astype(float) * 60
                   + parts[:, 2].astype(float) + frac)
            wrap = np.diff(out) < -12 * 3600  # past midnight
            if wrap.any():
                out[1:] += 86400.0 * np.cumsum(wrap)
            return out
        try:
            return clock_seconds([_clock_cell(c) or c for c in cells])
        except InputError as exc:
            raise InputError(f"{self.p}: {exc}; the clock column changes format") from None

    def _tokens(self, block: list, last: bool):
        lay = self.lay
        rows = [_cells(ln, lay) for ln in block]
        bad = [i for i, r in enumerate(rows) if len(r) != lay.width]
        if bad:
            if last and bad == [len(rows) - 1]:
                self.notes.append("the last row is incomplete and was dropped")
                rows, block = rows[:-1], block[:-1]
            else:
                i = bad[0]
                raise InputError(f"{self.p}: data row {self.n + i + 1} has {len(rows[i])} fields, "
                                 f"the others {lay.width}; the file is ragged (mixed "
                                 "separators?)")
        out = np.empty((len(rows), len(self.numeric)))
        for k, c in enumerate(self.numeric):
            name = lay.names[c]
            col = [r[c] for r in rows]
            if any(t != "" for t in col):
                self.seen[c] = True
            out[:, k] = [_float(t, lay.decimal, name) for t in col]
        return out, block

    def result(self) -> dict:
        out = {}
        if self.numeric:
            arr = np.concatenate(self.parts) if self.parts else np.empty((0, len(self.numeric)))
            self.parts.clear()
            for k, c in enumerate(self.numeric):
                out[c] = np.ascontiguousarray(arr[:, k])
            del arr
        if self.clock is not None:
            t = np.concatenate(self.times) if self.times else np.empty(0)
            wrap = np.diff(t) < -12 * 3600  # midnight between two blocks
            if wrap.any():
                t[1:] += 86400.0 * np.cumsum(wrap)
            out[self.clock] = t
        return out


def read_columns(source, lay: Layout, cols: list, clock: int | None, p: Path,
                 transform=None) -> tuple[dict, int, list, list, str]:
    """Stream the body, converting only ``cols`` (``clock``: the one read as a clock).

    Returns ``(columns, n_rows, empty_names, notes, parser)``: column index → float64 array
    (a clock column in seconds of the day), the names of asked-for columns without a value.
    """
    blocks = _Blocks(lay, sorted(set(cols) | ({clock} if clock is not None else set())), clock, p)
    skip = lay.first
    block: list[str] = []
    for lines in source.chunks():
        if transform is not None:
            lines = [transform(ln) for ln in lines]
        lines = [ln for ln in lines if ln and ln[0] != "#"]
        if skip:
            lines, skip = lines[skip:], max(0, skip - len(lines))
        block.extend(lines)
        # Keep the last line for the last block: only there may an incomplete row be dropped.
        while len(block) > BLOCK_ROWS:
            blocks.add(block[:BLOCK_ROWS], last=False)
            del block[:BLOCK_ROWS]
    if block:
        blocks.add(block, last=True)
    empty = [lay.names[c] for c, s in blocks.seen.items() if not s]
    parser = "numpy.loadtxt" if blocks.fast else "tokens"
    return blocks.result(), blocks.n, empty, blocks.notes, parser
