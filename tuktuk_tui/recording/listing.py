"""The recordings list: the session folders under a root, read from their manifests only.

A recording whose writer died is repaired on listing (:mod:`tuktuk_tui.recording.repair`),
so it lists as ``interrupted`` with the frames and times on disk.

Examples
--------
>>> import tempfile
>>> list_sessions(tempfile.mkdtemp())
[]
"""

from __future__ import annotations

import json
from dataclasses import dataclass
from pathlib import Path

from tuktuk_tui.recording.folder import FORMAT, MANIFEST, RAW, SAMPLES, data_files
from tuktuk_tui.recording.repair import repair_interrupted

__all__ = ["SessionInfo", "list_sessions"]


@dataclass(frozen=True)
class SessionInfo:
    """One entry of :func:`list_sessions`: enough for a recordings list, no samples read."""

    path: Path
    name: str
    vehicle: str
    created: str
    status: str
    laps: int
    duration_s: float | None
    size_bytes: int
    error: str = ""


def list_sessions(root: str | Path) -> list[SessionInfo]:
    """Session folders under ``root``, newest first; damaged ones listed with ``error``."""
    root = Path(root)
    if not root.is_dir():
        return []
    out = []
    for path in sorted(root.iterdir()):
        if not path.is_dir():
            continue
        files = [path / f for f in (MANIFEST,) + data_files(SAMPLES) + data_files(RAW)]
        if not any(f.is_file() for f in files):
            continue
        size = sum(f.stat().st_size for f in path.iterdir() if f.is_file())
        try:
            m = json.loads((path / MANIFEST).read_text(encoding="utf-8"))
            if m.get("format") != FORMAT:
                raise ValueError("not a tuktuk manifest")
            # A recording whose writer died lists as interrupted, as every command opens it.
            repair_interrupted(path, m)
            t0, t1 = m.get("t_first"), m.get("t_last")
            out.append(SessionInfo(
                path=path, name=str(m.get("name", path.name)), vehicle=str(m.get("vehicle", "")),
                created=str(m.get("created", "")), status=str(m.get("status", "")),
                laps=len(m.get("laps", [])),
                duration_s=(t1 - t0) if t0 is not None and t1 is not None else None,
                size_bytes=size))
        except (OSError, ValueError, TypeError, AttributeError) as exc:
            out.append(SessionInfo(path, path.name, "", "", "damaged", 0, None, size,
                                   error=f"manifest unreadable ({type(exc).__name__}); opens "
                                         "with samples only"))
    out.sort(key=lambda s: (s.created, s.path.name), reverse=True)
    return out
