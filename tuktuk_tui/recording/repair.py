"""A recording whose writer died: its manifest recounted from the samples on disk.

A writer killed while recording (``kill -9``, a crash, a power loss) leaves everything it
wrote in ``samples.csv`` and ``raw.bin``, but its ``manifest.json`` as of its last progress
save: ``"status": "recording"``, a frame count and times seconds or minutes old (or none),
and a lap it never ended. :func:`repair_interrupted` recounts the frames and the first and
last times from samples.csv (streaming, one chunk at a time: a day's file is never held
whole), ends an open lap at the last sample, sets ``"status": "interrupted"`` with an
``"interrupted"`` entry saying why, rewrites the manifest atomically and removes the dead
writer's lock. :func:`interrupted_line` is the one line every command shows for such a
recording.

Examples
--------
>>> interrupted_line({"status": "closed"}) is None
True
>>> interrupted_line({"status": "interrupted", "frames": 1250, "t_first": 0.0, "t_last": 4.996})
'recording interrupted (it was not closed): 1250 frames, t 0.000–4.996 s'
"""

from __future__ import annotations

from pathlib import Path

from tuktuk_tui.errors import InputError
from tuktuk_tui.recording.folder import (MANIFEST, SAMPLES, atomic_write_json, now_iso,
                                         open_read)
from tuktuk_tui.recording.lock import release, writer_gone

__all__ = ["INTERRUPTED", "count_samples", "repair_interrupted", "interrupted_line"]

#: How the line of :func:`interrupted_line` starts (a command picks it out of the problems).
INTERRUPTED = "recording interrupted"

_CHUNK = 1 << 20


def _time_of(line: bytes) -> float | None:
    """The ``t_s`` field of a samples.csv row (``None`` for the header or a malformed row)."""
    parts = line.split(b",")
    if len(parts) != 9:
        return None
    try:
        return float(parts[1])
    except ValueError:
        return None


def count_samples(path: Path) -> tuple[int, float | None, float | None]:
    """``(rows, t_first, t_last)`` of a samples.csv, read one chunk at a time.

    Rows are the complete (newline-ended) lines after the header; a last line the writer
    was cut off in is not a row (the reader drops it too).
    """
    rows, t_first, last, carry, header_seen = 0, None, b"", b"", False
    with open_read(Path(path)) as fh:
        for chunk in iter(lambda: fh.read(_CHUNK), b""):
            data = carry + chunk
            cut = data.rfind(b"\n")
            if cut < 0:
                carry = data
                continue
            lines, carry = data[:cut].split(b"\n"), data[cut + 1:]
            if not header_seen:
                header_seen = True
                if lines[0].startswith(b"seq"):
                    lines = lines[1:]
            lines = [line for line in lines if line.strip()]
            if lines:
                rows += len(lines)
                t_first = _time_of(lines[0]) if t_first is None else t_first
                last = lines[-1]
    return rows, t_first, _time_of(last) if rows else None


def repair_interrupted(folder: Path, manifest: dict) -> bool:
    """Repair ``manifest`` (in place) when its writer is gone; return whether it was.

    The repaired manifest is saved atomically; a folder that cannot be written (read-only
    media) keeps its file, and the repair holds for this reading only (said in the entry).
    """
    folder = Path(folder)
    reason = writer_gone(folder, manifest)
    if reason is None:
        return False
    samples = folder / SAMPLES
    frames, t_first, t_last = count_samples(samples) if samples.is_file() else (0, None, None)
    closed = []
    for lap in manifest.get("laps") or ():
        if isinstance(lap, dict) and lap.get("t_end") is None and t_last is not None:
            start = lap.get("t_start")
            lap["t_end"] = max(float(t_last), float(start)) if isinstance(
                start, (int, float)) else float(t_last)
            closed.append(lap.get("id"))
    entry = {"found": now_iso(), "reason": reason, "frames_in_manifest": manifest.get("frames"),
             "laps_closed_at_last_sample": closed}
    manifest.update(status="interrupted", frames=frames, t_first=t_first, t_last=t_last,
                    interrupted=entry)
    try:
        atomic_write_json(folder / MANIFEST, manifest)
    except InputError as exc:
        entry["not_saved"] = str(exc)
        return True
    release(folder)
    return True


def interrupted_line(manifest: dict) -> str | None:
    """The one line saying a recording was interrupted, or ``None`` when it was not."""
    if manifest.get("status") != "interrupted":
        return None
    entry = manifest.get("interrupted") if isinstance(manifest.get("interrupted"), dict) else {}
    why = str(entry.get("reason") or "it was not closed")
    t0, t1 = manifest.get("t_first"), manifest.get("t_last")
    times = (f", t {t0:.3f}–{t1:.3f} s" if isinstance(t0, (int, float))
             and isinstance(t1, (int, float)) else "")
    line = f"{INTERRUPTED} ({why}): {manifest.get('frames', 0)} frames{times}"
    if entry:
        line += " (recounted from samples.csv)"
    if entry.get("laps_closed_at_last_sample"):
        laps = ", ".join(str(i) for i in entry["laps_closed_at_last_sample"])
        line += f"; lap {laps} ended at the last sample"
    if entry.get("not_saved"):
        line += " (not saved: the folder is read-only)"
    return line
