"""Export a session's samples (all, one lap or one segment) as CSV with lap and segment columns.

The file has the samples.csv columns plus ``lap,segment``; segment names are quoted and
neutralised for spreadsheets (a name starting with ``=`` stays text). It is written to a temp
file and renamed, and never replaces a file of a recording, so nothing recorded is lost.
"""

from __future__ import annotations

import os
import re
from pathlib import Path

import numpy as np

from tuktuk_tui.errors import InputError
from tuktuk_tui.recording.folder import (MANIFEST, RAW, SAMPLES, DiskFullError, data_files,
                                         is_enospc, unlink_quietly)
from tuktuk_tui.recording.samples_csv import CSV_HEADER, select_samples, write_samples_csv

__all__ = ["export_csv"]


def export_csv(session, out: str | Path, lap: int | None = None,
               segment: str | None = None) -> int:
    """Write the samples of ``session`` (a :class:`~tuktuk_tui.recording.session.Session`):
    all, a lap or a segment, to ``out``; return the number of rows written."""
    out = Path(out)
    _refuse_own_file(session.path, out)
    block = session.samples()
    if len(block) == 0:
        # A header-only CSV and exit 0 would look like a successful export.
        raise InputError(f"{session.path} holds no samples; nothing to export")
    whole = lap is None and segment is None
    if whole:
        stretches = []
    else:
        stretches = session.ranges(lap=lap, segment=segment)
    tmp = out.with_name(f".{out.name}.tmp")
    total = 0
    try:
        with open(tmp, "w", encoding="utf-8", newline="\n") as fh:
            fh.write(CSV_HEADER + ",lap,segment\n")
            if whole:
                # Everything, each sample labelled with its lap/segment (empty between laps).
                total = write_samples_csv(fh, block, _labels(session, block.t))
            for lap_id, name, t0, t1 in stretches:
                part = select_samples(block, (block.t >= t0) & (block.t < t1))
                if name:
                    suffix = [f",{lap_id},{_csv_label(name)}"] * len(part)
                else:
                    suffix = _labels(session, part.t, only_lap=lap_id)
                total += write_samples_csv(fh, part, suffix)
        if total == 0 and not whole:
            # A header-only file and exit 0 would look like a successful export.
            unlink_quietly(tmp)
            what = " ".join(x for x in (f"lap {lap}" if lap is not None else "",
                                        f"segment {segment!r}" if segment else "") if x)
            raise InputError(f"{what} of {session.name} holds no samples (it lies in a gap "
                             "of the recording, or its times are off); nothing exported")
        os.replace(tmp, out)
    except OSError as exc:
        unlink_quietly(tmp)
        if is_enospc(exc):
            raise DiskFullError(f"disk full writing {out}; nothing was exported") from exc
        raise InputError(f"cannot write {out}: {exc.strerror or exc}") from exc
    return total


def _refuse_own_file(folder_of_session: Path, out: Path) -> None:
    """An export never replaces a file of the recording itself (nothing recorded is lost;
    a plain samples.csv next to samples.csv.xz would also change what the session reads)."""
    target = out.resolve()
    folder = target.parent
    # This recording's folder, or any other session folder (it has a manifest).
    if folder != folder_of_session.resolve() and not (folder / MANIFEST).is_file():
        return
    own = set(data_files(SAMPLES) + data_files(RAW) + (MANIFEST,))
    if target.name in own or target.exists():
        raise InputError(f"{out} is a file of the recording {folder.name}; export to "
                         "another name or folder (e.g. --out lap1.csv)")


def _labels(session, t: np.ndarray, only_lap: int | None = None) -> list[str]:
    """The ``,lap,segment`` suffix of each sample at times ``t`` (empty outside laps)."""
    lap_col = np.zeros(t.shape[0], np.int64)
    seg_idx = np.full(t.shape[0], -1, np.int64)
    names: list[str] = []
    for entry in session.laps:
        if only_lap is not None and entry["id"] != only_lap:
            continue
        end = entry["t_end"] if entry["t_end"] is not None else float("inf")
        inside = (t >= entry["t_start"]) & (t < end)
        lap_col[inside] = entry["id"]
        for name, t0, t1 in session.segment_ranges(entry["id"]):
            names.append(_csv_label(name))
            seg_idx[(t >= t0) & (t < t1)] = len(names) - 1
    return [f",{l if l else ''},{names[s] if s >= 0 else ''}"
            for l, s in zip(lap_col.tolist(), seg_idx.tolist())]


def _csv_label(name: str) -> str:
    """A segment name as one CSV field: quoted, and neutralised for spreadsheets."""
    from tuktuk_tui.csv_cells import csv_field

    return csv_field(re.sub(r"[\r\n]+", " ", name))
