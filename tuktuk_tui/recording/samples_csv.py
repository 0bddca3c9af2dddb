"""samples.csv: the decoded samples of a session, one row per sample.

Columns ``seq,t_s,seat_x,seat_y,seat_z,diff_x,diff_y,diff_z,flags``: the frame counter,
device seconds (unwrapped micros), the seat (sprung) and differential (unsprung)
accelerations in m/s², and the sensor flags. A truncated last line (a killed recorder) is
dropped on reading with a problem, malformed rows are skipped with one.

Examples
--------
>>> import io
>>> import numpy as np
>>> from tuktuk_tui.device.decoder import SampleBlock
>>> block = SampleBlock(np.array([0, 1]), np.array([0.0, 0.004]), np.zeros((2, 3)),
...                     np.ones((2, 3)), np.zeros(2, np.uint8))
>>> fh = io.StringIO()
>>> write_samples_csv(fh, block)
2
>>> fh.getvalue().splitlines()[1]
'1,0.004000,0.00000,0.00000,0.00000,1.00000,1.00000,1.00000,0'
"""

from __future__ import annotations

import io
import lzma
from pathlib import Path
from typing import Iterable

import numpy as np

from tuktuk_tui.device.decoder import SampleBlock
from tuktuk_tui.errors import InputError
from tuktuk_tui.recording.folder import open_read, read_partial

__all__ = ["CSV_HEADER", "write_samples_csv", "read_samples_csv", "select_samples"]

CSV_HEADER = "seq,t_s,seat_x,seat_y,seat_z,diff_x,diff_y,diff_z,flags"
# 1e-5 m/s² keeps every count recoverable (1 LSB = 6e-4 m/s² at ±2 g); t to the microsecond.
_ROW_FMT = "%d,%.6f,%.5f,%.5f,%.5f,%.5f,%.5f,%.5f,%d"


def write_samples_csv(fh, block: SampleBlock, extra: Iterable[str] | None = None) -> int:
    """Append ``block`` as samples.csv rows to a text file; return the number of rows.

    ``extra`` adds one preformatted suffix per row (e.g. ``",3,left curve 1"`` for exports).
    """
    n = len(block)
    if n == 0:
        return 0
    table = np.empty((n, 9))
    table[:, 0] = block.seq
    table[:, 1] = block.t
    table[:, 2:5] = block.seat
    table[:, 5:8] = block.diff
    table[:, 8] = block.flags
    rows = table.tolist()
    fmt = _ROW_FMT
    if extra is None:
        fh.write("".join(fmt % tuple(r) + "\n" for r in rows))
    else:
        fh.write("".join(fmt % tuple(r) + e + "\n" for r, e in zip(rows, extra)))
    return n


def _parse_rows(lines: list[str], source: str, problems: list[str]) -> np.ndarray:
    """Parse CSV rows of 9 numbers; fast path with loadtxt, slow path skipping bad lines."""
    if not lines:
        return np.zeros((0, 9))
    try:
        table = np.loadtxt(io.StringIO("\n".join(lines)), delimiter=",", ndmin=2)
        if table.shape[1] == 9:
            return table
    except ValueError:
        pass
    good = []
    bad = 0
    for line in lines:
        parts = line.split(",")
        if len(parts) != 9:
            bad += 1
            continue
        try:
            good.append([float(p) for p in parts])
        except ValueError:
            bad += 1
    if bad:
        problems.append(f"{source}: skipped {bad} malformed line(s)")
    return np.array(good, dtype=float).reshape(-1, 9)


def read_samples_csv(path: Path, problems: list[str] | None = None) -> SampleBlock:
    """Read a samples.csv(.xz/.gz) into a :class:`SampleBlock`, tolerating a truncated last line.

    Problems found (a truncated last line, malformed rows) are appended to ``problems``.
    """
    problems = [] if problems is None else problems
    path = Path(path)
    try:
        with open_read(path) as fh:
            raw = fh.read()
    except (EOFError, lzma.LZMAError):
        # A compressed file cut short: read what decompresses.
        raw = read_partial(path)
        problems.append(f"{path.name}: compressed file is truncated; read up to the damage")
    text = raw.decode("utf-8", "replace")
    if text and not text.endswith("\n"):
        cut = text.rfind("\n")
        tail = text[cut + 1 :]
        text = text[: cut + 1]
        problems.append(f"{path.name}: dropped a truncated last line ({len(tail)} bytes) — "
                        "the recording was interrupted while writing")
    lines = text.splitlines()
    if lines and lines[0].strip().startswith("seq"):
        header = lines.pop(0).strip()
        if header != CSV_HEADER:
            raise InputError(f"{path}: unexpected header {header[:60]!r}; expected {CSV_HEADER!r}")
    table = _parse_rows([ln for ln in lines if ln.strip()], path.name, problems)
    return SampleBlock(
        seq=table[:, 0].astype(np.int64),
        t=table[:, 1].copy(),
        seat=table[:, 2:5].copy(),
        diff=table[:, 5:8].copy(),
        flags=table[:, 8].astype(np.uint8),
    )


def select_samples(block: SampleBlock, mask: np.ndarray) -> SampleBlock:
    """The samples of ``block`` where ``mask`` is true."""
    return SampleBlock(block.seq[mask], block.t[mask], block.seat[mask], block.diff[mask],
                       block.flags[mask])
