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

import json
import lzma
import os
import threading
import time
import warnings
from pathlib import Path
from typing import Any


from tuktuk_tui.device.decoder import RESTART_REASON, FrameDecoder, SampleBlock
from tuktuk_tui.errors import InputError
from tuktuk_tui.recording.export import export_csv
from tuktuk_tui.recording.folder import (FORMAT, MANIFEST, RAW, SAMPLES, DiskFullError,
                                         atomic_write_json, data_files, is_enospc,
                                         make_folder, now_iso, open_read, read_partial,
                                         remove_new_folder, slug)
from tuktuk_tui.recording import lock as writer_lock
from tuktuk_tui.recording.laps import LapEditing
from tuktuk_tui.recording.listing import SessionInfo, list_sessions
from tuktuk_tui.recording.manifest_file import (MAX_LAPS, MAX_MANIFEST_BYTES, new_manifest,
                                                placeholder_manifest, read_manifest)
from tuktuk_tui.recording.repair import interrupted_line, repair_interrupted
from tuktuk_tui.recording.samples_csv import (CSV_HEADER, read_samples_csv, select_samples,
                                              write_samples_csv)

__all__ = [
    "MANIFEST",
    "RAW",
    "SAMPLES",
    "CSV_HEADER",
    "FORMAT",
    "MAX_LAPS",
    "MAX_MANIFEST_BYTES",
    "DiskFullError",
    "SessionWarning",
    "Session",
    "SessionInfo",
    "list_sessions",
    "write_samples_csv",
    "read_samples_csv",
]

_FSYNC_EVERY_S = 1.0
_PROGRESS_EVERY_S = 5.0


class SessionWarning(UserWarning):
    """A recording opened with a problem (truncated line, missing manifest, ...)."""


class Session(LapEditing):
    """A recording folder: create and record, or open, relabel, read and export.

    Use :meth:`create` or :meth:`open`, not the constructor. The lap and gap methods save the
    manifest at once and may be called from any thread (a lock serialises them); the
    recorder methods (:meth:`write_raw`, :meth:`write_samples`) belong to one producer thread.
    """

    def __init__(self, path: Path, manifest: dict, *, problems: list[str] | None = None):
        self.path = Path(path)
        self._manifest = manifest
        self._lock = threading.RLock()
        #: Counts saves of the manifest (see :meth:`laps_at`).
        self.saves = 0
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
        #: (seq, t_s) of the last sample before a resume (see recording/resume.py).
        self.resumed_after: tuple[int, float] | None = None
        self.resume_outage_s = 0.0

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
        created = created or now_iso()
        path = make_folder(root, folder or f"{created[:10]}_{slug(vehicle)}_{slug(name)}",
                           exact=bool(folder))
        session = cls(path, new_manifest(name, vehicle=vehicle, created=created,
                                         sensors=sensors, test_plan=test_plan, notes=notes,
                                         device=device, port=port))
        session._start(root, record)
        return session

    @classmethod
    def open(cls, path: str | Path) -> "Session":
        """Open an existing session folder for reading and relabelling.

        A folder whose manifest is missing or damaged but whose samples or raw log survive
        opens with a warning (laps unknown); anything else raises :class:`InputError`. A
        recording whose writer died (:mod:`tuktuk_tui.recording.lock`) is repaired first
        (:mod:`tuktuk_tui.recording.repair`); an interrupted one opens with a problem saying so.
        """
        path = Path(path)
        if not path.is_dir():
            raise InputError(f"no recording at {path}; give a session folder (tuktuk record "
                             "makes them under recordings/)")
        problems: list[str] = []
        manifest_path = path / MANIFEST
        manifest = replaces = None
        if manifest_path.is_file():
            manifest = read_manifest(manifest_path, problems)
            # An unreadable manifest is kept beside the new one on the first save (see _save).
            replaces = manifest_path if manifest is None else None
        else:
            problems.append(f"{MANIFEST} is missing; laps and labels unknown, samples are read")
        has_data = any((path / f).is_file() for f in data_files(SAMPLES) + data_files(RAW))
        placeholder = manifest is None
        if manifest is None:
            if not has_data:
                raise InputError(f"{path} is not a recording (no {MANIFEST}, {SAMPLES} or {RAW})")
            manifest = placeholder_manifest(path.name)
        elif not has_data:
            problems.append("no samples.csv or raw.bin: the recording holds no data")
        if not placeholder:
            repair_interrupted(path, manifest)
            line = interrupted_line(manifest)
            if line:
                problems.append(line)
        session = cls(path, manifest, problems=problems)
        session._replaces = replaces
        for p in problems:
            warnings.warn(f"{path.name}: {p}", SessionWarning, stacklevel=2)
        return session

    def _start(self, root: Path, record: bool) -> None:
        """Save the first manifest and open the data files; a failure leaves no folder."""
        try:
            self._save()
            if record:
                writer_lock.acquire(self.path)
                self._raw_fh = open(self.path / RAW, "ab")
                self._csv_fh = open(self.path / SAMPLES, "a", encoding="utf-8", newline="\n")
                self._csv_fh.write(CSV_HEADER + "\n")
                self._csv_fh.flush()
        except (OSError, InputError) as exc:
            # Nothing was recorded yet: leave no half-made folder behind (it would list as a
            # damaged session), and say so rather than "earlier data intact".
            self._close_files()
            writer_lock.release(self.path)
            remove_new_folder(self.path)
            cause = exc.__cause__ if isinstance(exc, InputError) else exc
            if isinstance(exc, DiskFullError) or (isinstance(cause, OSError)
                                                  and is_enospc(cause)):
                raise DiskFullError(f"disk full: cannot start a session in {root}; free space "
                                    "and try again (nothing was recorded)") from exc
            if isinstance(exc, InputError):
                raise
            raise InputError(f"cannot start a session in {root}: "
                             f"{exc.strerror or exc}") from exc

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

    def laps_at(self) -> tuple[int, list[dict]]:
        """``(saves, laps)``: copies of the lap entries and the save count they belong to.

        Read together under the lock, so that a cache keyed on :attr:`saves` (the live view's)
        can never keep laps older than the count it stored, whichever thread reads.
        """
        with self._lock:
            return self.saves, json.loads(json.dumps(self._manifest["laps"]))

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
            try:
                atomic_write_json(self.path / MANIFEST, self._manifest)
            finally:
                # Counted after the write (the in-memory manifest changed either way): a reader
                # that sees the new count then finds the lock about to be free, not held
                # through an fsync.
                self.saves += 1

    def update(self, **fields: Any) -> None:
        """Set top-level manifest fields (``notes``, ``vehicle``, ``device``, ...) and save."""
        with self._lock:
            for key, value in fields.items():
                if key in ("format", "version", "laps", "gaps"):
                    raise InputError(f"manifest field {key!r} is managed by the session")
                self._manifest[key] = value
            self._save()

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
            if len(block) and self.resumed_after is not None:
                # no gap came with the first samples after a resume: the junction is one
                self.add_gap(self.resumed_after[1], float(block.t[0]), 0)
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
        writer_lock.refresh(self.path)

    def set_stats(self, stats: dict) -> None:
        """Keep the link statistics for the manifest (saved with the next progress save)."""
        with self._lock:
            self._manifest["stats"] = dict(stats)

    def _fail(self, exc: OSError) -> None:
        self._close_files()
        if is_enospc(exc):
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
            else:
                writer_lock.release(self.path)
        if error is not None:
            self._fail(error)

    # -- reading ------------------------------------------------------------------------------
    def _file(self, base: str) -> Path | None:
        for candidate in (self.path / name for name in data_files(base)):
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
        return select_samples(block, mask)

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
            with open_read(raw_path) as fh:
                for chunk in iter(lambda: fh.read(1 << 20), b""):
                    blocks.append(decoder.feed(chunk))
        except (EOFError, lzma.LZMAError):
            # Start again on what decompresses (the stream decoder kept no partial state).
            decoder = FrameDecoder(range_g=range_g, wait_for_config=True, max_wait_s=1e9,
                                   restart_outages_s=outages)
            blocks = [decoder.feed(read_partial(raw_path))]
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
        columns; return the number of rows. Written to a temp file, then renamed (see
        :func:`tuktuk_tui.recording.export.export_csv`)."""
        return export_csv(self, out, lap=lap, segment=segment)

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
