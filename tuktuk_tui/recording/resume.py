"""Continuing a recording: one campaign per field day, across a crash, a restart or a reconnect.

The recording to continue is the newest one whose writer stopped without closing it
(:func:`resumable`: ``"status": "interrupted"``, a dead writer's recording repaired on
listing). :func:`resume_session` opens it for appending again: the same folder, laps, marks
and gaps, and the manifest's ``field_plan`` (the plan and route the app drove). A last line
the dead writer was cut off in is removed from samples.csv first (it was never a row), the
lock is taken, and ``"resumes"`` records when and after what. The new connection joins with
a gap whose reason starts with ``"resumed"``: the decoder goes on from the last sample
(:meth:`tuktuk_tui.device.decoder.FrameDecoder.continue_after`), so the time axis never runs
back and the junction is a gap like a link loss.

Examples
--------
>>> import tempfile
>>> resumable(tempfile.mkdtemp()) is None
True
"""

from __future__ import annotations

import os
import time
import warnings
from pathlib import Path

from tuktuk_tui.errors import InputError
from tuktuk_tui.recording import lock as writer_lock
from tuktuk_tui.recording.folder import RAW, SAMPLES, now_iso
from tuktuk_tui.recording.listing import SessionInfo, list_sessions
from tuktuk_tui.recording.repair import INTERRUPTED
from tuktuk_tui.recording.samples_csv import CSV_HEADER

__all__ = ["resumable", "resume_session", "last_sample"]

_TAIL = 4096


def resumable(root: str | Path) -> SessionInfo | None:
    """The newest recording under ``root`` that stopped without being closed, or ``None``."""
    return next((info for info in list_sessions(root) if info.status == "interrupted"
                 and not info.error), None)


def _cut_torn_line(path: Path) -> None:
    """Drop a last line without its newline (the dead writer's chunk in flight)."""
    with open(path, "rb+") as fh:
        size = fh.seek(0, os.SEEK_END)
        if size == 0:
            return
        fh.seek(max(0, size - _TAIL))
        tail = fh.read()
        if tail.endswith(b"\n"):
            return
        cut = tail.rfind(b"\n")
        fh.truncate(size - len(tail) + cut + 1 if cut >= 0 else 0)


def last_sample(path: Path) -> tuple[int, float] | None:
    """``(seq, t_s)`` of the last complete row of a samples.csv (``None`` when it has none)."""
    with open(path, "rb") as fh:
        size = fh.seek(0, os.SEEK_END)
        fh.seek(max(0, size - _TAIL))
        lines = fh.read().split(b"\n")[:-1]  # what follows the last newline is no row
    for line in reversed(lines):
        parts = line.split(b",")
        try:
            return int(float(parts[0])), float(parts[1])
        except (ValueError, IndexError):
            continue
    return None


def resume_session(path: str | Path):
    """Open the recording at ``path`` for appending again and return the :class:`Session`.

    ``session.resumed_after`` is ``(seq, t_s)`` of its last sample (``None`` when it holds
    none) and ``session.resume_outage_s`` the seconds since its files last changed (the
    host's measure of the outage, used when the device restarted meanwhile). Raises
    :class:`InputError` for a recording another writer still holds or a compressed one.
    """
    from tuktuk_tui.recording.session import Session, SessionWarning

    with warnings.catch_warnings():
        # kept in session.problems; a warning would print into the app's terminal
        warnings.simplefilter("ignore", SessionWarning)
        session = Session.open(path)
    path, m = session.path, session._manifest
    if m.get("status") == "recording":
        raise InputError(f"{path.name} is being recorded by another program (see its "
                         f"{writer_lock.LOCK}); continue it there, or close that program")
    samples = path / SAMPLES
    if not samples.is_file() and any(path.glob(SAMPLES + ".*")):
        raise InputError(f"{path.name} holds compressed samples (a shipped copy): it is not "
                         "continued; start a new recording")
    fresh = not samples.is_file()
    if not fresh:
        _cut_torn_line(samples)
    newest = max((f.stat().st_mtime for f in (samples, path / RAW) if f.is_file()),
                 default=time.time())
    session.resume_outage_s = max(0.0, time.time() - newest)
    session.resumed_after = None if fresh else last_sample(samples)
    writer_lock.acquire(path)
    session._raw_fh = open(path / RAW, "ab")
    session._csv_fh = open(samples, "a", encoding="utf-8", newline="\n")
    if fresh:
        session._csv_fh.write(CSV_HEADER + "\n")
        session._csv_fh.flush()
    with session._lock:
        after = m.pop("interrupted", None) or {"status": m.get("status")}
        m.setdefault("resumes", []).append({"at": now_iso(), "after": after})
        m["status"] = "recording"
        session.problems = [p for p in session.problems if not p.startswith(INTERRUPTED)]
        session._save()
    return session
