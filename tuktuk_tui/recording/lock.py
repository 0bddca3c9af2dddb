"""The writer's lock of a recording: who is writing it, and whether that writer is gone.

A session that records holds ``recording.lock`` in its folder while its files are open:
``{"pid", "host", "started", "boot_id", "proc_start"}`` (the process, the machine's host name,
the ISO 8601 UTC start, the kernel's boot id and the process's start time in clock ticks
since boot, both from ``/proc`` where there is one). The writer touches the lock at every
fsync (about once per second while recording) and removes it when it closes the recording.

A recording whose manifest still says ``"status": "recording"`` has a dead writer when
(:func:`writer_gone`):

* the lock was written on this host and its process is gone: the pid no longer exists, the
  pid now belongs to a process started at another time, or the machine rebooted since
  (another boot id);
* or the lock was written on another host (a folder copied or on a shared disk), or there is
  no lock at all, and neither the lock nor ``samples.csv`` nor ``raw.bin`` changed for
  :data:`STALE_S` seconds (a live writer touches them every second; its host's processes
  cannot be seen from here).

Examples
--------
>>> import tempfile
>>> from pathlib import Path
>>> folder = Path(tempfile.mkdtemp())
>>> _ = acquire(folder)
>>> writer_gone(folder, {"status": "recording"}) is None   # this process: alive
True
>>> release(folder)
>>> read_lock(folder) is None
True
"""

from __future__ import annotations

import json
import os
import socket
import time
from pathlib import Path

from tuktuk_tui.recording.folder import RAW, SAMPLES, atomic_write_json, now_iso, unlink_quietly

__all__ = ["LOCK", "STALE_S", "acquire", "refresh", "release", "read_lock", "writer_gone"]

LOCK = "recording.lock"
#: Silence after which a recording written elsewhere (or without a lock) counts as abandoned.
#: A live writer touches its files at least once per second, so ten minutes is never a pause.
STALE_S = 600.0


def _boot_id() -> str:
    try:
        return Path("/proc/sys/kernel/random/boot_id").read_text().strip()
    except OSError:
        return ""


def _proc_start(pid: int) -> str:
    """Field 22 of ``/proc/<pid>/stat``: the start time in ticks since boot ("" if unknown)."""
    try:
        stat = Path(f"/proc/{pid}/stat").read_text()
    except OSError:
        return ""
    # The command name (field 2) may hold spaces and parentheses: split after its last ")".
    fields = stat[stat.rfind(")") + 2:].split()
    return fields[19] if len(fields) > 19 else ""


def acquire(folder: Path) -> Path:
    """Write this process's lock into ``folder`` (atomically) and return its path."""
    path = Path(folder) / LOCK
    atomic_write_json(path, {"pid": os.getpid(), "host": socket.gethostname(),
                             "started": now_iso(), "boot_id": _boot_id(),
                             "proc_start": _proc_start(os.getpid())})
    return path


def refresh(folder: Path) -> None:
    """Touch the lock: the writer is alive (read by the other-host rule)."""
    try:
        os.utime(Path(folder) / LOCK)
    except OSError:
        pass  # the lock is advice for readers; recording goes on without it


def release(folder: Path) -> None:
    """Remove the lock (the recording is closed)."""
    unlink_quietly(Path(folder) / LOCK)


def read_lock(folder: Path) -> dict | None:
    """The lock's contents, ``{}`` for an unreadable lock, ``None`` when there is none."""
    path = Path(folder) / LOCK
    try:
        data = json.loads(path.read_text(encoding="utf-8"))
    except FileNotFoundError:
        return None
    except (OSError, ValueError, UnicodeDecodeError):
        return {}
    return data if isinstance(data, dict) else {}


def _pid_alive(pid: int) -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:
        return True  # another user's process: it exists
    except OSError:
        return False
    return True


def _silent_s(folder: Path) -> float:
    """Seconds since the lock or a data file last changed (inf when none exists)."""
    times = []
    for name in (LOCK, SAMPLES, RAW):
        try:
            times.append((Path(folder) / name).stat().st_mtime)
        except OSError:
            continue
    return time.time() - max(times) if times else float("inf")


def writer_gone(folder: Path, manifest: dict) -> str | None:
    """Why the writer of a recording still marked ``"recording"`` is gone, or ``None``.

    ``None`` means the recording is closed (any other status) or its writer may be alive;
    the text says which rule of the module docstring found it dead.
    """
    if manifest.get("status") != "recording":
        return None
    lock = read_lock(folder)
    pid, host = (lock or {}).get("pid"), (lock or {}).get("host")
    if isinstance(pid, int) and not isinstance(pid, bool) and host == socket.gethostname():
        who = f"writer pid {pid} on this host"
        boot = lock.get("boot_id") or ""
        if boot and _boot_id() and boot != _boot_id():
            return f"{who} ended with a restart of the machine"
        if not _pid_alive(pid):
            return f"{who} is gone"
        started = lock.get("proc_start") or ""
        now = _proc_start(pid)
        if started and now and started != now:
            return f"{who} is gone (the pid is another process's now)"
        return None
    silent = _silent_s(folder)
    if silent < STALE_S:
        return None
    where = (f"writer on host {str(host)[:40]!r}" if lock and host
             else "no writer's lock" if lock is None else "unreadable writer's lock")
    return f"{where}, no change for {silent / 60:.0f} min (over {STALE_S / 60:.0f} min: gone)"
