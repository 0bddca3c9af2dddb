"""The provenance section: files and their hashes, versions, settings, clauses.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

__all__ = ["FileHash", "Provenance"]


@dataclass(frozen=True)
class FileHash:
    """One file of the recording: name relative to the folder, size and sha256."""

    name: str
    size_bytes: int
    sha256: str


@dataclass(frozen=True)
class Provenance:
    """What produced the report: tool version, settings, recording hash, clauses.

    ``recording_sha256`` is the sha256 over the sorted (name, sha256) list of ``files``.
    ``generated_at`` is the only field that changes between two runs on the same recording
    (ISO 8601 UTC; fixed by SOURCE_DATE_EPOCH when set).
    """

    tool: str
    tool_version: str
    analysis_version: str
    recording: str
    files: tuple[FileHash, ...]
    recording_sha256: str
    settings: tuple[tuple[str, str], ...]
    clauses: tuple[tuple[str, str], ...]
    library_versions: tuple[tuple[str, str], ...]
    generated_at: str


def _recording_sha(files: tuple[FileHash, ...]) -> str:
    import hashlib

    h = hashlib.sha256()
    for f in sorted(files, key=lambda f: f.name):
        h.update(f"{f.name}\0{f.sha256}\n".encode("utf-8"))
    return h.hexdigest()


def _library_versions() -> tuple[tuple[str, str], ...]:
    import scipy

    out = [("numpy", np.__version__), ("scipy", scipy.__version__)]
    try:
        import control

        out.append(("control", control.__version__))
    except ImportError:  # control is a declared dependency; say so if it is missing
        out.append(("control", "not installed"))
    return tuple(out)
