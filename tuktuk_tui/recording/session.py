"""Session folders: crash-safe recordings with laps, segment marks and gaps.

A session is a folder ``recordings/<YYYY-MM-DD>_<vehicle>_<name>/`` holding

``manifest.json``
    Vehicle, sensors and placement, device settings (rate, range, firmware), test plan, laps
    with speed and run, segment marks, gaps, notes, link statistics. Rewritten atomically
    (temp file, fsync, rename, fsync of the folder) on every change,
    so it is never half-written.
``raw.bin``
    The byte log exactly as it came from the port, appended and flushed per chunk. The truth:
    :meth:`Session.redecode` rebuilds the samples from it.
``samples.csv``
    ``seq,t_s,seat_x,seat_y,seat_z,diff_x,diff_y,diff_z,flags`` in m/s² and device seconds,
    appended and flushed per chunk (≥ 1 Hz), fsynced about once per second. A killed
    process loses at most the chunk in flight; a truncated last line is dropped on reading
    with a warning.

A shipped recording may hold ``samples.csv.xz`` / ``raw.bin.xz`` (or ``.gz``) instead;
reading is transparent. Lap entries follow the acquisition contract::

    {"id", "speed_kmh", "run", "distance_m", "t_start", "t_end", "segments": [{"name", "t"}]}

A segment starts at its mark and ends at the next mark or at the lap's end. Times are device
seconds (unwrapped micros), the ``t_s`` column of samples.csv.

Examples
--------
>>> import tempfile
>>> root = tempfile.mkdtemp()
>>> s = Session.create(root, "demo", vehicle="tuk-tuk", created="2026-01-05T10:00:00Z")
>>> s.path.name
'2026-01-05_tuk-tuk_demo'
>>> lap = s.start_lap(20, 1, t=12.0); s.mark_segment("straight 1", 12.0); _ = s.end_lap(138.0)
>>> Session.open(s.path).laps[0]["segments"]
[{'name': 'straight 1', 't': 12.0}]
"""

from __future__ import annotations

import datetime as _dt
import errno
import gzip
import io
import json
import lzma
import os
import re
import threading
import time
import warnings
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Iterable

import numpy as np

from tuktuk_tui.device.decoder import RESTART_REASON, FrameDecoder, SampleBlock
from tuktuk_tui.errors import InputError

__all__ = [
    "MANIFEST",
    "RAW",
    "SAMPLES",
    "CSV_HEADER",
    "FORMAT",
    "DiskFullError",
    "SessionWarning",
    "Session",
    "SessionInfo",
    "list_sessions",
    "write_samples_csv",
    "read_samples_csv",
]

MANIFEST = "manifest.json"
RAW = "raw.bin"
SAMPLES = "samples.csv"
CSV_HEADER = "seq,t_s,seat_x,seat_y,seat_z,diff_x,diff_y,diff_z,flags"
FORMAT = "tuktuk-session"
_FORMAT_VERSION = 1
# 1e-5 m/s² keeps every count recoverable (1 LSB = 6e-4 m/s² at ±2 g); t to the microsecond.
_ROW_FMT = "%d,%.6f,%.5f,%.5f,%.5f,%.5f,%.5f,%.5f,%d"
_FSYNC_EVERY_S = 1.0
_PROGRESS_EVERY_S = 5.0
#: Compressed forms read transparently (a shipped recording; the recorder writes plain files).
_COMPRESSED = (".gz", ".xz")


class DiskFullError(InputError):
    """The disk (or quota) is full: recording stopped, everything written before is intact."""


class SessionWarning(UserWarning):
    """A recording opened with a problem (truncated line, missing manifest, ...)."""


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


def _now_iso() -> str:
    return _dt.datetime.now(_dt.timezone.utc).replace(microsecond=0).isoformat().replace(
        "+00:00", "Z")


def _slug(text: str) -> str:
    slug = re.sub(r"[^A-Za-z0-9._-]+", "-", text.strip()).strip("-.")
    return slug or "session"


def _is_enospc(exc: OSError) -> bool:
    return exc.errno in (errno.ENOSPC, errno.EDQUOT)


def _fsync_dir(path: Path) -> None:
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


def _remove_new_folder(path: Path) -> None:
    """Remove a session folder that :meth:`Session.create` made but could not start.

    Only the files ``create`` itself writes are removed, so a folder that somehow holds
    anything else is left alone rather than deleted with it.
    """
    for child in list(path.iterdir()) if path.is_dir() else []:
        if child.name in (MANIFEST, RAW, SAMPLES) or child.name.startswith(f".{MANIFEST}."):
            _unlink_quietly(child)
    try:
        path.rmdir()
    except OSError:
        pass  # not empty (someone else's file) or already gone: keep it


def _atomic_write_json(path: Path, data: dict) -> None:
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
        _unlink_quietly(tmp)
        if _is_enospc(exc):
            raise DiskFullError(
                f"disk full while saving {path.name} in {path.parent}; free space — the previous "
                "manifest and all samples written so far are intact") from exc
        # A vanished or read-only folder (a pulled USB stick, a remount after an I/O error):
        # an InputError, so the recorder reports it instead of its thread dying.
        raise InputError(f"cannot save {path.name} in {path.parent}: "
                         f"{exc.strerror or exc}") from exc
    _fsync_dir(path.parent)


#: More laps than any field day holds: a manifest listing more is refused, not evaluated.
MAX_LAPS = 1000
#: A manifest is a few kilobytes; one larger than this is not a tuktuk manifest.
MAX_MANIFEST_BYTES = 8 * 1024 * 1024


def _manifest_text(path: Path) -> str:
    """The manifest's text: UTF-8 (with or without the BOM Windows editors add) or UTF-16."""
    if path.stat().st_size > MAX_MANIFEST_BYTES:
        raise InputError(f"{path}: {path.stat().st_size / 1e6:.0f} MB, too large to be a tuktuk "
                         "manifest (a few kB); check the file")
    raw = path.read_bytes()
    if raw[:2] in (b"\xff\xfe", b"\xfe\xff"):
        return raw.decode("utf-16")
    return raw.decode("utf-8-sig")


def _is_time(value) -> bool:
    """A finite number (not a bool), as a lap's times and speed must be."""
    return (isinstance(value, (int, float)) and not isinstance(value, bool)
            and bool(np.isfinite(value)))


def _checked_laps(laps) -> tuple[list, list[str], list]:
    """The well-formed lap entries of a manifest, one problem per entry left out, and the
    entries left out as they were.

    A hand-edited or foreign manifest with ``"laps": "x"``, a lap without ``t_start`` or a
    segment mark without a time made analyze, export and tune end in an internal error
    (exit 1); the entries that cannot be used are left out with a problem instead. They are
    kept (``laps_left_out``) so that a later save (a relabel in the app) does not delete
    what someone may still repair by hand.
    """
    if not isinstance(laps, list):
        return [], [f"{MANIFEST}: 'laps' is not a list ({type(laps).__name__}); no laps are "
                    "used (restore manifest.json from a backup)"], [laps]
    good, problems, left_out = [], [], []
    for entry in laps:
        ok = (isinstance(entry, dict) and isinstance(entry.get("id"), int)
              and not isinstance(entry.get("id"), bool) and _is_time(entry.get("t_start"))
              and (entry.get("t_end") is None or _is_time(entry.get("t_end")))
              and _is_time(entry.get("speed_kmh")) and isinstance(entry.get("run", 0), int)
              and isinstance(entry.get("segments", []), list)
              and all(isinstance(m, dict) and isinstance(m.get("name"), str)
                      and _is_time(m.get("t")) for m in entry.get("segments", [])))
        if ok:
            entry.setdefault("segments", [])
            entry.setdefault("run", 0)
            good.append(entry)
        else:
            left_out.append(entry)
            problems.append(f"{MANIFEST}: lap entry {str(entry)[:60]} is malformed (id, "
                            "speed_kmh, t_start, t_end and segment times must be numbers) and "
                            "is left out (kept in laps_left_out)")
    return good, problems, left_out


def _unlink_quietly(path: Path) -> None:
    """Remove a temp file after a failed write; it may never have been created."""
    try:
        path.unlink()
    except OSError:
        pass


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
        with _open_read(path) as fh:
            raw = fh.read()
    except (EOFError, lzma.LZMAError):
        # A compressed file cut short: read what decompresses.
        raw = _read_partial(path)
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


def _open_read(path: Path):
    """Open a data file for reading bytes, decompressing ``.gz`` and ``.xz`` transparently."""
    if path.suffix == ".gz":
        return gzip.open(path, "rb")
    if path.suffix == ".xz":
        return lzma.open(path, "rb")
    return open(path, "rb")


def _data_files(base: str) -> tuple[str, ...]:
    return (base,) + tuple(base + ext for ext in _COMPRESSED)


def _read_partial(path: Path) -> bytes:
    """What decompresses of a ``.gz``/``.xz`` file cut short (a copy that was interrupted)."""
    import zlib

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


class Session:
    """A recording folder: create and record, or open, relabel, read and export.

    Use :meth:`create` or :meth:`open`, not the constructor. The lap and gap methods save the
    manifest at once and may be called from any thread (a lock serialises them); the
    recorder methods (:meth:`write_raw`, :meth:`write_samples`) belong to one producer thread.
    """

    def __init__(self, path: Path, manifest: dict, *, problems: list[str] | None = None):
        self.path = Path(path)
        self._manifest = manifest
        self._lock = threading.RLock()
        self._raw_fh = None
        self._csv_fh = None
        self._last_fsync = time.monotonic()
        self._last_progress = time.monotonic()
        #: Problems met while opening or reading (also emitted as :class:`SessionWarning`).
        self.problems: list[str] = list(problems or [])
        self.closed = False
        #: An unreadable manifest.json that this recording's first save would replace (see _save).
        self._replaces: Path | None = None
        #: Decoder statistics of the last :meth:`redecode`.
        self.last_decoder_stats: dict[str, int] = {}

    # -- creating and opening ---------------------------------------------------------------
    @classmethod
    def create(
        cls,
        root: str | Path,
        name: str,
        *,
        vehicle: str = "tuk-tuk",
        sensors: dict | None = None,
        test_plan: list | dict | None = None,
        notes: str = "",
        device: dict | None = None,
        port: str = "",
        created: str | None = None,
        folder: str | None = None,
        record: bool = True,
    ) -> "Session":
        """Create a new session folder under ``root`` and open its files for appending.

        Parameters
        ----------
        root : path
            Where session folders live (``recordings/``); created if missing.
        name : str
            Short name (``"campus-laps"``); the folder is ``<date>_<vehicle>_<name>``, with
            ``-2``, ``-3`` appended if it exists.
        vehicle, sensors, test_plan, notes, device, port
            Manifest metadata (``device`` as :meth:`protocol.DeviceConfig.as_dict`).
        created : str, optional
            ISO 8601 UTC creation time (default now).
        folder : str, optional
            Exact folder name instead of the generated one (the demo recording).
        record : bool
            Open raw.bin and samples.csv for appending (default); ``False`` writes only the
            manifest (a tool that writes the data files itself, e.g. the demo generator).
        """
        root = Path(root)
        created = created or _now_iso()
        try:
            root.mkdir(parents=True, exist_ok=True)
            base = folder or f"{created[:10]}_{_slug(vehicle)}_{_slug(name)}"
            path = root / base
            k = 2
            while path.exists():
                if folder:
                    raise InputError(f"{path} exists already; choose another name or remove it")
                path = root / f"{base}-{k}"
                k += 1
            path.mkdir()
        except OSError as exc:
            if _is_enospc(exc):
                raise DiskFullError(f"disk full: cannot create a session in {root}") from exc
            raise InputError(f"cannot create a session folder in {root}: {exc.strerror}") from exc
        manifest = {
            "format": FORMAT,
            "version": _FORMAT_VERSION,
            "name": name,
            "vehicle": vehicle,
            "created": created,
            "status": "recording",
            "port": port,
            "sensors": sensors if sensors is not None else {
                "seat": {"address": "0x68", "placement": "passenger seat", "mass": "sprung",
                         "axes": "z up, x forward"},
                "diff": {"address": "0x69", "placement": "differential housing",
                         "mass": "unsprung", "axes": "z up, x forward"},
            },
            "device": device or {},
            "test_plan": test_plan if test_plan is not None else [],
            "laps": [],
            "gaps": [],
            "notes": notes,
            "stats": {},
            "files": {"raw": RAW, "samples": SAMPLES},
            "t_first": None,
            "t_last": None,
            "frames": 0,
        }
        session = cls(path, manifest)
        try:
            session._save()
            if record:
                session._raw_fh = open(path / RAW, "ab")
                session._csv_fh = open(path / SAMPLES, "a", encoding="utf-8", newline="\n")
                session._csv_fh.write(CSV_HEADER + "\n")
                session._csv_fh.flush()
        except (OSError, InputError) as exc:
            # Nothing was recorded yet: leave no half-made folder behind (it would list as a
            # damaged session), and say so rather than "earlier data intact".
            session._close_files()
            _remove_new_folder(path)
            cause = exc.__cause__ if isinstance(exc, InputError) else exc
            if isinstance(exc, DiskFullError) or (isinstance(cause, OSError)
                                                  and _is_enospc(cause)):
                raise DiskFullError(f"disk full: cannot start a session in {root}; free space "
                                    "and try again (nothing was recorded)") from exc
            if isinstance(exc, InputError):
                raise
            raise InputError(f"cannot start a session in {root}: "
                             f"{exc.strerror or exc}") from exc
        return session

    @classmethod
    def open(cls, path: str | Path) -> "Session":
        """Open an existing session folder for reading and relabelling.

        A folder whose manifest is missing or damaged but whose samples or raw log survive
        opens with a warning (laps unknown); anything else raises :class:`InputError`.
        """
        path = Path(path)
        if not path.is_dir():
            raise InputError(f"no recording at {path}; give a session folder (tuktuk record "
                             "makes them under recordings/)")
        problems: list[str] = []
        manifest_path = path / MANIFEST
        manifest = None
        replaces = None
        if manifest_path.is_file():
            try:
                manifest = json.loads(_manifest_text(manifest_path))
                if not isinstance(manifest, dict) or manifest.get("format") != FORMAT:
                    problems.append(f"{MANIFEST} is not a tuktuk session manifest")
                    manifest = None
            except RecursionError:
                raise InputError(f"{manifest_path}: nested too deep to be a tuktuk manifest; "
                                 "restore it from a backup") from None
            except (ValueError, UnicodeDecodeError) as exc:
                problems.append(f"{MANIFEST} is damaged ({type(exc).__name__}); laps and labels "
                                "are lost, samples are read")
                manifest = None
            if manifest is not None and len(manifest.get("laps") or ()) > MAX_LAPS:
                raise InputError(f"{manifest_path}: {len(manifest['laps'])} laps, more than a "
                                 f"field test holds (at most {MAX_LAPS}); check the file")
            if manifest is None:
                replaces = manifest_path
        else:
            problems.append(f"{MANIFEST} is missing; laps and labels unknown, samples are read")
        has_data = any((path / f).is_file() for f in _data_files(SAMPLES) + _data_files(RAW))
        if manifest is None:
            if not has_data:
                raise InputError(f"{path} is not a recording (no {MANIFEST}, {SAMPLES} or {RAW})")
            manifest = {
                "format": FORMAT, "version": _FORMAT_VERSION, "name": path.name,
                "vehicle": "unknown", "created": "", "status": "damaged", "sensors": {},
                "device": {}, "test_plan": [], "laps": [], "gaps": [], "notes": "",
                "stats": {}, "files": {"raw": RAW, "samples": SAMPLES},
                "t_first": None, "t_last": None, "frames": 0,
            }
        else:
            for key, default in (("laps", []), ("gaps", []), ("device", {}), ("notes", "")):
                manifest.setdefault(key, default)
            manifest["laps"], bad, left_out = _checked_laps(manifest["laps"])
            problems.extend(bad)
            if left_out:
                kept = manifest.get("laps_left_out")
                manifest["laps_left_out"] = (kept if isinstance(kept, list) else []) + left_out
            if not has_data:
                problems.append("no samples.csv or raw.bin: the recording holds no data")
        session = cls(path, manifest, problems=problems)
        session._replaces = replaces
        for p in problems:
            warnings.warn(f"{path.name}: {p}", SessionWarning, stacklevel=2)
        return session

    # -- manifest -----------------------------------------------------------------------------
    @property
    def manifest(self) -> dict:
        """A deep copy of the manifest (edit through the methods, which save it)."""
        with self._lock:
            return json.loads(json.dumps(self._manifest))

    @property
    def name(self) -> str:
        """The session's name."""
        return str(self._manifest.get("name", self.path.name))

    @property
    def laps(self) -> list[dict]:
        """Copies of the lap entries."""
        return self.manifest["laps"]

    @property
    def gaps(self) -> list[dict]:
        """Copies of the gap entries ``{"t_start", "t_end", "lost_frames", "reason"}``."""
        return self.manifest["gaps"]

    def _save(self) -> None:
        with self._lock:
            if self._replaces is not None:
                # The first save of a session opened with an unreadable manifest would
                # overwrite it: its bytes are kept beside it for a repair by hand.
                keep = self.path / f"{MANIFEST}.damaged"
                if self._replaces.is_file() and not keep.exists():
                    os.replace(self._replaces, keep)
                self._replaces = None
            _atomic_write_json(self.path / MANIFEST, self._manifest)

    def update(self, **fields: Any) -> None:
        """Set top-level manifest fields (``notes``, ``vehicle``, ``device``, ...) and save."""
        with self._lock:
            for key, value in fields.items():
                if key in ("format", "version", "laps", "gaps"):
                    raise InputError(f"manifest field {key!r} is managed by the session")
                self._manifest[key] = value
            self._save()

    # -- laps and segments --------------------------------------------------------------------
    def _lap(self, lap_id: int) -> dict:
        for lap in self._manifest["laps"]:
            if lap["id"] == lap_id:
                return lap
        lost = next((p for p in self.problems if p.startswith(MANIFEST)), None)
        if lost and not self._manifest["laps"]:
            # "laps: none" would send the user looking for a lap that was never recorded.
            raise InputError(f"no lap {lap_id} in {self.name}: {lost}; without --lap the whole "
                             "recording is used")
        raise InputError(f"no lap {lap_id} in {self.name}; laps: "
                         f"{', '.join(str(l['id']) for l in self._manifest['laps']) or 'none'}")

    def open_lap(self) -> dict | None:
        """The lap in progress (no ``t_end``), or ``None``."""
        with self._lock:
            for lap in reversed(self._manifest["laps"]):
                if lap.get("t_end") is None:
                    return json.loads(json.dumps(lap))
        return None

    def start_lap(self, speed_kmh: float, run: int, t: float, distance_m: float = 700.0) -> int:
        """Start a lap at device time ``t``; return its id. Refused while a lap is open."""
        if not (np.isfinite(speed_kmh) and speed_kmh > 0):
            raise InputError(f"lap speed {speed_kmh!r} km/h: give a positive speed")
        with self._lock:
            if self.open_lap() is not None:
                raise InputError("a lap is already running; end it first")
            laps = self._manifest["laps"]
            lap_id = max((lap["id"] for lap in laps), default=0) + 1
            laps.append({
                "id": lap_id, "speed_kmh": float(speed_kmh), "run": int(run),
                "distance_m": float(distance_m), "t_start": float(t), "t_end": None,
                "segments": [],
            })
            self._save()
            return lap_id

    def end_lap(self, t: float) -> dict:
        """End the open lap at device time ``t``; return a copy of it."""
        with self._lock:
            lap = self.open_lap()
            if lap is None:
                raise InputError("no lap is running")
            entry = self._lap(lap["id"])
            if t < entry["t_start"]:
                raise InputError(f"lap end {t:.3f} s is before its start {entry['t_start']:.3f} s")
            entry["t_end"] = float(t)
            self._save()
            return json.loads(json.dumps(entry))

    def mark_segment(self, name: str, t: float, note: str | None = None) -> None:
        """The open lap enters segment ``name`` at device time ``t`` (``note``: e.g. "marked
        during a gap", saved with the mark)."""
        name = str(name).strip()
        if not name:
            raise InputError("a segment needs a name")
        with self._lock:
            lap = self.open_lap()
            if lap is None:
                raise InputError("segments are marked inside a lap; start a lap first")
            entry = self._lap(lap["id"])
            if t < entry["t_start"]:
                raise InputError("a segment mark cannot come before its lap's start")
            entry["segments"].append({"name": name, "t": float(t),
                                      **({"note": str(note)} if note else {})})
            self._save()

    def undo_last_mark(self) -> dict | None:
        """Remove the open lap's last segment mark (or the last lap's); return it or ``None``."""
        with self._lock:
            laps = self._manifest["laps"]
            if not laps:
                return None
            lap = self._lap(self.open_lap()["id"]) if self.open_lap() else laps[-1]
            if not lap["segments"]:
                return None
            removed = lap["segments"].pop()
            self._save()
            return removed

    def relabel_lap(
        self,
        lap_id: int,
        *,
        speed_kmh: float | None = None,
        run: int | None = None,
        distance_m: float | None = None,
        t_start: float | None = None,
        t_end: float | None = None,
        segments: list[dict] | None = None,
    ) -> dict:
        """Edit a lap afterwards (speed, run, distance, bounds, segment list); saved at once."""
        with self._lock:
            lap = self._lap(lap_id)
            new = dict(lap)
            if speed_kmh is not None:
                if not speed_kmh > 0:
                    raise InputError("lap speed must be positive")
                new["speed_kmh"] = float(speed_kmh)
            if run is not None:
                new["run"] = int(run)
            if distance_m is not None:
                new["distance_m"] = float(distance_m)
            if t_start is not None:
                new["t_start"] = float(t_start)
            if t_end is not None:
                new["t_end"] = float(t_end)
            if segments is not None:
                new["segments"] = [{"name": str(s["name"]), "t": float(s["t"])} for s in segments]
                new["segments"].sort(key=lambda s: s["t"])
            if new["t_end"] is not None and new["t_end"] < new["t_start"]:
                raise InputError("a lap cannot end before it starts")
            lap.update(new)
            self._save()
            return json.loads(json.dumps(lap))

    def rename_segment(self, lap_id: int, index: int, name: str) -> None:
        """Rename segment mark ``index`` (0-based) of lap ``lap_id``."""
        with self._lock:
            lap = self._lap(lap_id)
            if not 0 <= index < len(lap["segments"]):
                raise InputError(f"lap {lap_id} has {len(lap['segments'])} segment marks")
            lap["segments"][index]["name"] = str(name).strip()
            self._save()

    def delete_lap(self, lap_id: int) -> None:
        """Remove a lap entry (the samples stay)."""
        with self._lock:
            lap = self._lap(lap_id)
            self._manifest["laps"].remove(lap)
            self._save()

    def add_gap(self, t_start: float, t_end: float, lost_frames: int, reason: str = "") -> None:
        """Record a gap in the data (link loss, silence, dropout) and save at once."""
        with self._lock:
            self._manifest["gaps"].append({
                "t_start": float(t_start), "t_end": float(t_end),
                "lost_frames": int(lost_frames), "reason": reason,
            })
            self._save()

    def segment_ranges(self, lap_id: int) -> list[tuple[str, float, float]]:
        """``(name, t_start, t_end)`` of each segment of a lap (ends at the next mark/lap end)."""
        with self._lock:
            lap = self._lap(lap_id)
            marks = sorted(lap["segments"], key=lambda s: s["t"])
            end = lap["t_end"] if lap["t_end"] is not None else float("inf")
            return [(m["name"], m["t"], marks[i + 1]["t"] if i + 1 < len(marks) else end)
                    for i, m in enumerate(marks)]

    # -- recording ----------------------------------------------------------------------------
    @property
    def recording(self) -> bool:
        """Whether this recording has open files for appending."""
        return self._raw_fh is not None

    def write_raw(self, data: bytes) -> None:
        """Append bytes from the port to raw.bin (flushed)."""
        if not data or self._raw_fh is None:
            return
        try:
            self._raw_fh.write(data)
            self._raw_fh.flush()
        except OSError as exc:
            self._fail(exc)

    def write_samples(self, block: SampleBlock) -> None:
        """Append decoded samples to samples.csv (flushed; fsynced about once per second)."""
        if self._csv_fh is None:
            return
        try:
            if len(block):
                write_samples_csv(self._csv_fh, block)
                self._csv_fh.flush()
                with self._lock:
                    m = self._manifest
                    if m["t_first"] is None:
                        m["t_first"] = float(block.t[0])
                    m["t_last"] = float(block.t[-1])
                    m["frames"] = int(m["frames"]) + len(block)
            now = time.monotonic()
            if now - self._last_fsync >= _FSYNC_EVERY_S:
                self._fsync_files(now)
            if now - self._last_progress >= _PROGRESS_EVERY_S:
                self._last_progress = now
                self._save()
        except OSError as exc:
            self._fail(exc)

    @property
    def last_sync(self) -> float:
        """``time.monotonic()`` of the last fsync of raw.bin and samples.csv."""
        return self._last_fsync

    def sync(self, force: bool = False) -> None:
        """fsync raw.bin and samples.csv when the last fsync is ≥ 1 s old (or ``force``).

        The recorder calls it on its own clock as well: a link that falls silent or drops
        must not leave the last second in the page cache only (a kill
        or power loss loses at most the last second).
        """
        if self._csv_fh is None:
            return
        now = time.monotonic()
        if force or now - self._last_fsync >= _FSYNC_EVERY_S:
            try:
                self._fsync_files(now)
            except OSError as exc:
                self._fail(exc)

    def _fsync_files(self, now: float) -> None:
        self._last_fsync = now
        os.fsync(self._raw_fh.fileno())
        os.fsync(self._csv_fh.fileno())

    def set_stats(self, stats: dict) -> None:
        """Keep the link statistics for the manifest (saved with the next progress save)."""
        with self._lock:
            self._manifest["stats"] = dict(stats)

    def _fail(self, exc: OSError) -> None:
        self._close_files()
        if _is_enospc(exc):
            raise DiskFullError(
                f"disk full while recording to {self.path}; recording stopped — everything "
                "written before is intact; free space and start a new recording") from exc
        raise InputError(f"cannot write to {self.path}: {exc.strerror or exc}") from exc

    def _close_files(self) -> None:
        for fh in (self._raw_fh, self._csv_fh):
            if fh is None:
                continue
            try:
                fh.close()
            except OSError:
                pass
        self._raw_fh = self._csv_fh = None

    def close(self, status: str = "closed") -> None:
        """Flush, fsync and close the files; save the manifest with ``status``."""
        if self.closed:
            return
        self.closed = True
        error = None
        try:
            for fh in (self._raw_fh, self._csv_fh):
                if fh is not None:
                    fh.flush()
                    os.fsync(fh.fileno())
        except OSError as exc:
            error = exc
        self._close_files()
        with self._lock:
            self._manifest["status"] = status if error is None else "interrupted"
            try:
                self._save()
            except InputError:
                if error is None:
                    raise
        if error is not None:
            self._fail(error)

    # -- reading ------------------------------------------------------------------------------
    def _file(self, base: str) -> Path | None:
        for candidate in (self.path / name for name in _data_files(base)):
            if candidate.is_file():
                return candidate
        return None

    def samples(self, lap: int | None = None, segment: str | None = None) -> SampleBlock:
        """The decoded samples (all, one lap, or one segment's occurrences).

        Reads samples.csv (or .xz/.gz); when it is absent, decodes raw.bin. Problems are added
        to :attr:`problems` and warned once.
        """
        csv_path = self._file(SAMPLES)
        problems: list[str] = []
        if csv_path is not None:
            block = read_samples_csv(csv_path, problems)
        elif self._file(RAW) is not None:
            block = self.redecode()
        else:
            raise InputError(f"{self.path} holds no samples (no {SAMPLES} or {RAW})")
        for p in problems:
            if p not in self.problems:
                self.problems.append(p)
                warnings.warn(f"{self.path.name}: {p}", SessionWarning, stacklevel=2)
        if lap is None and segment is None:
            return block
        mask = self.selection_mask(block.t, lap=lap, segment=segment)
        return _select(block, mask)

    def selection_mask(self, t: np.ndarray, lap: int | None = None,
                       segment: str | None = None) -> np.ndarray:
        """Boolean mask of the samples at times ``t`` inside a lap and/or named segment."""
        ranges = self.ranges(lap=lap, segment=segment)
        mask = np.zeros(t.shape[0], bool)
        for _, _, t0, t1 in ranges:
            mask |= (t >= t0) & (t < t1)
        return mask

    def ranges(self, lap: int | None = None, segment: str | None = None
               ) -> list[tuple[int, str, float, float]]:
        """``(lap_id, segment_or_"", t_start, t_end)`` of the selected stretches."""
        with self._lock:
            laps = [self._lap(lap)] if lap is not None else list(self._manifest["laps"])
        out = []
        for entry in laps:
            if segment is None:
                end = entry["t_end"] if entry["t_end"] is not None else float("inf")
                out.append((entry["id"], "", entry["t_start"], end))
            else:
                for name, t0, t1 in self.segment_ranges(entry["id"]):
                    if name == segment:
                        out.append((entry["id"], name, t0, t1))
        if segment is not None and not out:
            names = sorted({s["name"] for l in laps for s in l["segments"]})
            raise InputError(f"no segment {segment!r} in {self.name}"
                             f"{' lap ' + str(lap) if lap is not None else ''}; segments: "
                             f"{', '.join(names) or 'none marked'}")
        return out

    def redecode(self) -> SampleBlock:
        """Decode raw.bin (or raw.bin.xz/.gz) again from the first byte."""
        raw_path = self._file(RAW)
        if raw_path is None:
            raise InputError(f"{self.path} has no {RAW} to decode")
        range_g = int(self._manifest.get("device", {}).get("range_g", 2) or 2)
        # The outages the live decoder measured across device restarts (host clock).
        outages = [float(g["t_end"]) - float(g["t_start"]) for g in self._manifest["gaps"]
                   if RESTART_REASON in str(g.get("reason", ""))]
        decoder = FrameDecoder(range_g=range_g, wait_for_config=True, max_wait_s=1e9,
                               restart_outages_s=outages)
        blocks = []
        try:
            with _open_read(raw_path) as fh:
                for chunk in iter(lambda: fh.read(1 << 20), b""):
                    blocks.append(decoder.feed(chunk))
        except (EOFError, lzma.LZMAError):
            # Start again on what decompresses (the stream decoder kept no partial state).
            decoder = FrameDecoder(range_g=range_g, wait_for_config=True, max_wait_s=1e9,
                                   restart_outages_s=outages)
            blocks = [decoder.feed(_read_partial(raw_path))]
            problem = f"{raw_path.name} is truncated; decoded up to the damage"
            if problem not in self.problems:
                self.problems.append(problem)
                warnings.warn(f"{self.path.name}: {problem}", SessionWarning, stacklevel=2)
        blocks.append(decoder.flush())
        self.last_decoder_stats = decoder.stats.as_dict()
        return SampleBlock.concat(blocks)

    def export_csv(self, out: str | Path, lap: int | None = None,
                   segment: str | None = None) -> int:
        """Write samples (all, a lap or a segment) to ``out`` as CSV with ``lap,segment``
        columns; return the number of rows. Written to a temp file, then renamed."""
        out = Path(out)
        self._refuse_own_file(out)
        block = self.samples()
        if len(block) == 0:
            # A header-only CSV and exit 0 looked like a successful export.
            raise InputError(f"{self.path} holds no samples; nothing to export")
        if lap is None and segment is None:
            stretches = self.ranges() if self._manifest["laps"] else []
            if not stretches:
                stretches = [(0, "", -np.inf, np.inf)]
        else:
            stretches = self.ranges(lap=lap, segment=segment)
        tmp = out.with_name(f".{out.name}.tmp")
        total = 0
        try:
            with open(tmp, "w", encoding="utf-8", newline="\n") as fh:
                fh.write(CSV_HEADER + ",lap,segment\n")
                if lap is None and segment is None:
                    # Everything, each sample labelled with its lap/segment (empty between laps).
                    labels = self._labels(block.t)
                    total = write_samples_csv(fh, block, labels)
                else:
                    for lap_id, name, t0, t1 in stretches:
                        mask = (block.t >= t0) & (block.t < t1)
                        part = _select(block, mask)
                        if name:
                            suffix = [f",{lap_id},{_csv_label(name)}"] * len(part)
                        else:
                            suffix = self._labels(part.t, only_lap=lap_id)
                        total += write_samples_csv(fh, part, suffix)
            if total == 0 and (lap is not None or segment is not None):
                # A header-only file and exit 0 looked like a successful export.
                _unlink_quietly(tmp)
                what = " ".join(x for x in (f"lap {lap}" if lap is not None else "",
                                            f"segment {segment!r}" if segment else "") if x)
                raise InputError(f"{what} of {self.name} holds no samples (it lies in a gap "
                                 "of the recording, or its times are off); nothing exported")
            os.replace(tmp, out)
        except OSError as exc:
            _unlink_quietly(tmp)
            if _is_enospc(exc):
                raise DiskFullError(f"disk full writing {out}; nothing was exported") from exc
            raise InputError(f"cannot write {out}: {exc.strerror or exc}") from exc
        return total

    def _refuse_own_file(self, out: Path) -> None:
        """An export never replaces a file of the recording itself (nothing recorded is lost;
        a plain samples.csv next to samples.csv.xz would also change what the session reads)."""
        target = out.resolve()
        folder = target.parent
        # This recording's folder, or any other session folder (it has a manifest).
        if folder != self.path.resolve() and not (folder / MANIFEST).is_file():
            return
        own = set(_data_files(SAMPLES) + _data_files(RAW) + (MANIFEST,))
        if target.name in own or target.exists():
            raise InputError(f"{out} is a file of the recording {folder.name}; export to "
                             "another name or folder (e.g. --out lap1.csv)")

    def _labels(self, t: np.ndarray, only_lap: int | None = None) -> list[str]:
        lap_col = np.zeros(t.shape[0], np.int64)
        seg_idx = np.full(t.shape[0], -1, np.int64)
        names: list[str] = []
        for entry in self.laps:
            if only_lap is not None and entry["id"] != only_lap:
                continue
            end = entry["t_end"] if entry["t_end"] is not None else float("inf")
            inside = (t >= entry["t_start"]) & (t < end)
            lap_col[inside] = entry["id"]
            for name, t0, t1 in self.segment_ranges(entry["id"]):
                names.append(_csv_label(name))
                seg_idx[(t >= t0) & (t < t1)] = len(names) - 1
        return [f",{l if l else ''},{names[s] if s >= 0 else ''}"
                for l, s in zip(lap_col.tolist(), seg_idx.tolist())]

    def duration_s(self) -> float | None:
        """Seconds between the first and last sample according to the manifest."""
        m = self._manifest
        if m.get("t_first") is None or m.get("t_last") is None:
            return None
        return float(m["t_last"]) - float(m["t_first"])

    def __enter__(self) -> "Session":
        return self

    def __exit__(self, *exc) -> None:
        if self.recording:
            self.close("closed" if exc[0] is None else "interrupted")

    def __repr__(self) -> str:
        return f"Session({str(self.path)!r})"


def _csv_label(name: str) -> str:
    """A segment name as one CSV field: quoted, and neutralised for spreadsheets."""
    from tuktuk_tui.csv_cells import csv_field

    return csv_field(re.sub(r"[\r\n]+", " ", name))


def _select(block: SampleBlock, mask: np.ndarray) -> SampleBlock:
    return SampleBlock(block.seq[mask], block.t[mask], block.seat[mask], block.diff[mask],
                       block.flags[mask])


def list_sessions(root: str | Path) -> list[SessionInfo]:
    """Session folders under ``root``, newest first; damaged ones listed with ``error``."""
    root = Path(root)
    if not root.is_dir():
        return []
    out = []
    for path in sorted(root.iterdir()):
        if not path.is_dir():
            continue
        files = [path / f for f in (MANIFEST,) + _data_files(SAMPLES) + _data_files(RAW)]
        if not any(f.is_file() for f in files):
            continue
        size = sum(f.stat().st_size for f in path.iterdir() if f.is_file())
        try:
            m = json.loads((path / MANIFEST).read_text(encoding="utf-8"))
            if m.get("format") != FORMAT:
                raise ValueError("not a tuktuk manifest")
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
