"""The files of a session folder and the crash-safe way they are written.

A session folder holds ``manifest.json`` (rewritten atomically: temp file, fsync, rename,
fsync of the folder, so it is never half-written), ``raw.bin`` (the byte log from the port)
and ``samples.csv`` (the decoded samples). A shipped recording may hold the data files
compressed (``.gz`` or ``.xz``); they are read transparently.

Examples
--------
>>> slug("campus laps / 2")
'campus-laps-2'
>>> data_files(SAMPLES)
('samples.csv', 'samples.csv.gz', 'samples.csv.xz')
"""

from __future__ import annotations

import datetime as _dt
import errno
import gzip
import json
import lzma
import os
import re
import threading
import zlib
from pathlib import Path

from tuktuk_tui.errors import InputError

__all__ = [
    "MANIFEST", "RAW", "SAMPLES", "FORMAT", "FORMAT_VERSION", "COMPRESSED", "DiskFullError",
    "now_iso", "slug", "is_enospc", "fsync_dir", "unlink_quietly", "atomic_write_json",
    "make_folder", "remove_new_folder", "data_files", "open_read", "read_partial",
]

MANIFEST = "manifest.json"
RAW = "raw.bin"
SAMPLES = "samples.csv"
FORMAT = "tuktuk-session"
FORMAT_VERSION = 1
#: Compressed forms read transparently (a shipped recording; the recorder writes plain files).
COMPRESSED = (".gz", ".xz")


class DiskFullError(InputError):
    """The disk (or quota) is full: recording stopped, everything written before is intact."""


def now_iso() -> str:
    """The current UTC time as ISO 8601 to the second (``2026-01-05T10:00:00Z``)."""
    return _dt.datetime.now(_dt.timezone.utc).replace(microsecond=0).isoformat().replace(
        "+00:00", "Z")


def slug(text: str) -> str:
    """``text`` as a safe folder-name part (letters, digits, ``._-``)."""
    out = re.sub(r"[^A-Za-z0-9._-]+", "-", text.strip()).strip("-.")
    return out or "session"


def is_enospc(exc: OSError) -> bool:
    """Whether ``exc`` says the disk or the quota is full."""
    return exc.errno in (errno.ENOSPC, errno.EDQUOT)


def fsync_dir(path: Path) -> None:
    """fsync a folder, so that a rename inside it survives a power loss."""
    try:
        fd = os.open(path, os.O_RDONLY)
    except OSError:  # pragma: no cover - platforms without directory fds
        return
    try:
        os.fsync(fd)
    except OSError:  # pragma: no cover
        pass
    finally:
        os.close(fd)


def unlink_quietly(path: Path) -> None:
    """Remove a temp file after a failed write; it may never have been created."""
    try:
        path.unlink()
    except OSError:
        pass


def atomic_write_json(path: Path, data: dict) -> None:
    """Write-temp, fsync, rename, fsync the folder: the file is old or new, never half."""
    text = json.dumps(data, indent=1, sort_keys=False) + "\n"
    tmp = path.with_name(f".{path.name}.{os.getpid()}.{threading.get_ident()}.tmp")
    try:
        with open(tmp, "w", encoding="utf-8") as fh:
            fh.write(text)
            fh.flush()
            os.fsync(fh.fileno())
        os.replace(tmp, path)
    except OSError as exc:
        unlink_quietly(tmp)
        if is_enospc(exc):
            raise DiskFullError(
                f"disk full while saving {path.name} in {path.parent}; free space — the previous "
                "manifest and all samples written so far are intact") from exc
        # A vanished or read-only folder (a pulled USB stick, a remount after an I/O error):
        # an InputError, so the recorder reports it instead of its thread dying.
        raise InputError(f"cannot save {path.name} in {path.parent}: "
                         f"{exc.strerror or exc}") from exc
    fsync_dir(path.parent)


def make_folder(root: Path, base: str, *, exact: bool = False) -> Path:
    """Create the folder ``root/base`` (``-2``, ``-3`` appended while it exists) and return it.

    With ``exact`` an existing folder is refused instead of numbered.
    """
    try:
        root.mkdir(parents=True, exist_ok=True)
        path = root / base
        k = 2
        while path.exists():
            if exact:
                raise InputError(f"{path} exists already; choose another name or remove it")
            path = root / f"{base}-{k}"
            k += 1
        path.mkdir()
    except OSError as exc:
        if is_enospc(exc):
            raise DiskFullError(f"disk full: cannot create a session in {root}") from exc
        raise InputError(f"cannot create a session folder in {root}: {exc.strerror}") from exc
    return path


def remove_new_folder(path: Path) -> None:
    """Remove a session folder that was made but could not be started.

    Only the files a new session writes are removed, so a folder that somehow holds
    anything else is left alone rather than deleted with it.
    """
    for child in list(path.iterdir()) if path.is_dir() else []:
        if child.name in (MANIFEST, RAW, SAMPLES) or child.name.startswith(f".{MANIFEST}."):
            unlink_quietly(child)
    try:
        path.rmdir()
    except OSError:
        pass  # not empty (someone else's file) or already gone: keep it


def data_files(base: str) -> tuple[str, ...]:
    """The names a data file may have in a folder: plain, then each compressed form."""
    return (base,) + tuple(base + ext for ext in COMPRESSED)


def open_read(path: Path):
    """Open a data file for reading bytes, decompressing ``.gz`` and ``.xz`` transparently."""
    if path.suffix == ".gz":
        return gzip.open(path, "rb")
    if path.suffix == ".xz":
        return lzma.open(path, "rb")
    return open(path, "rb")


def read_partial(path: Path) -> bytes:
    """What decompresses of a ``.gz``/``.xz`` file cut short (a copy that was interrupted)."""
    if path.suffix == ".xz":
        dec = lzma.LZMADecompressor()
        error: type[Exception] = lzma.LZMAError
    else:
        dec = zlib.decompressobj(16 + zlib.MAX_WBITS)
        error = zlib.error
    out = bytearray()
    with open(path, "rb") as fh:
        for chunk in iter(lambda: fh.read(1 << 16), b""):
            try:
                out += dec.decompress(chunk)
            except error:
                break
    return bytes(out)
