"""The provenance section: files and their hashes, versions, settings, clauses.

Examples
--------
>>> import numpy as np
>>> from analysis.report.build import build_report
>>> from analysis.report.recording import G0, Lap, RecordingData
>>> t = np.arange(4000) / 200.0
>>> seat = np.column_stack([0.2 * np.sin(2 * np.pi * 2.0 * t), 0.1 * np.sin(2 * np.pi * 3.0 * t),
...                         G0 + 0.5 * np.sin(2 * np.pi * 1.5 * t)])
>>> data = RecordingData.from_arrays(t, seat, fs=200.0, name="demo",
...                                  laps=(Lap(1, 30.0, 1, 160.0, 0.0, 20.0),))
>>> prov = build_report(data, files=(FileHash("samples.csv", 3, "ab"),)).provenance
>>> prov.recording, prov.files[0].name
('demo', 'samples.csv')
>>> prov.recording_sha256
'154a27b131be40c066a563f5792d50a5ebb2305ada7744cf39f42acf1fdf19d1'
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
