"""The acquisition: one producer thread that owns the port (link → decoder → recorder → ring).

:class:`Acquisition` opens the link, reads with a short timeout (so :meth:`Acquisition.stop`
is noticed within ≈0.1 s), decodes, appends raw bytes and samples to the session being
recorded, and fills the :class:`~tuktuk_tui.acquire.ring.RingBuffer` the screen reads on its
own timer. It reports only *rare* events through a callback — ``opened``, ``lost``,
``reconnected``, ``gap``, ``stats`` (about once per second), ``format``, ``text``,
``config``, ``sensor_warning``, ``disk_full``, ``record_error``, ``stopped`` — never one per
sample (STYLE.md). The
callback runs on the producer thread: keep it short (Textual: ``post_message``, never
``call_from_thread``).

A lost link (error or silence) is closed and reopened with back-off; the session stays the
same, and the gap — from the last sample before to the first sample after, with the number
of frames the device counted in between — is written to the manifest. Sequence gaps of at
least ``gap_min_s`` without a link loss (radio fades, firmware TX drops) are recorded too;
shorter ones are counted in the statistics and visible in samples.csv's ``seq`` column.

Examples
--------
>>> events = []
>>> acq = Acquisition("loop://", on_event=events.append)
>>> acq.start(); acq.stop()
>>> [e.kind for e in events][0], events[-1].kind
('opened', 'stopped')
"""

from __future__ import annotations

import threading
import time
from dataclasses import dataclass, field
from typing import Callable

from tuktuk_tui.device.decoder import RESTART_REASON, SampleBlock
from tuktuk_tui.errors import InputError
from tuktuk_tui.device.link import Backoff, LinkError, LinkLost, SerialLink
from tuktuk_tui.device.protocol import BAUD_RATE, WHOAMI_MPU6050
from tuktuk_tui.acquire.ring import RingBuffer
from tuktuk_tui.recording.session import DiskFullError, Session
from tuktuk_tui.device.text_decoder import AutoDecoder

__all__ = ["AcquisitionEvent", "Acquisition"]


@dataclass(frozen=True)
class AcquisitionEvent:
    """A rare state change of the acquisition.

    ``kind`` is one of ``opened``, ``lost``, ``reconnected``, ``open_failed``, ``gap``,
    ``stats``, ``format``, ``config``, ``sensor_warning``, ``text``, ``disk_full``,
    ``record_error``, ``error`` (the reader itself failed), ``stopped``.
    ``data`` carries the figures (a stats snapshot, a gap's bounds, ...).
    """

    kind: str
    detail: str = ""
    data: dict = field(default_factory=dict)
    host_time: float = field(default_factory=time.time)


class Acquisition:
    """Producer thread: reads a port, decodes, records, fills the ring buffer.

    Parameters
    ----------
    port : str
        Device path or pyserial URL.
    baudrate : int
        115200 for the tuktuk firmware.
    on_event : callable, optional
        Called with each :class:`AcquisitionEvent` on the producer thread.
    ring_seconds, ring_rate_hz : float
        Ring buffer window and the highest rate it must hold.
    silence_s : float
        No byte for this long means the link is lost.
    gap_min_s : float
        Sequence gaps at least this long are written to the session's gap list.
    reconnect : bool
        Reopen a lost link with back-off (default) or stop.
    link : SerialLink, optional
        A ready link object instead of one built from ``port`` (tests).
    """

    def __init__(
        self,
        port: str,
        *,
        baudrate: int = BAUD_RATE,
        on_event: Callable[[AcquisitionEvent], None] | None = None,
        ring_seconds: float = 30.0,
        ring_rate_hz: float = 2500.0,
        silence_s: float = 1.0,
        gap_min_s: float = 0.1,
        stats_every_s: float = 1.0,
        reconnect: bool = True,
        backoff: Backoff | None = None,
        link: SerialLink | None = None,
    ):
        self.port = port
        self.link = link or SerialLink(port, baudrate, silence_s=silence_s)
        self.decoder = AutoDecoder()
        self.ring = RingBuffer(ring_seconds, ring_rate_hz)
        self._on_event = on_event
        self._gap_min_s = float(gap_min_s)
        self._stats_every_s = float(stats_every_s)
        self._reconnect = reconnect
        self._backoff = backoff or Backoff()
        self._stop = threading.Event()
        self._thread: threading.Thread | None = None
        self._session: Session | None = None
        # Held by the producer while it writes one chunk to the session, and by start/stop:
        # a session is never closed under a write in progress.
        self._session_lock = threading.RLock()
        self._lost_since_sample = False
        self._lost_reason = ""
        # Host time of the last chunk, for the outage estimate a restarted device needs.
        self._last_data_host: float | None = None
        self._outage_noted = False
        self._last_t: float | None = None
        self._last_seq: int | None = None
        self._config_seen = None
        self._text_count = 0
        self.state = "idle"
        self.reconnects = 0
        self.losses = 0
        self.gaps: list[dict] = []
        self._rate_window: list[tuple[float, int, int]] = []
        self.error = ""

    # -- control ------------------------------------------------------------------------------
    def start(self) -> None:
        """Start the producer thread (returns at once)."""
        if self._thread is not None:
            raise RuntimeError("acquisition already started")
        self._stop.clear()
        self.state = "opening"
        self._thread = threading.Thread(target=self._run, name=f"acquisition {self.port}",
                                        daemon=True)
        self._thread.start()

    def stop(self, timeout: float = 3.0) -> None:
        """Ask the thread to stop, wait for it, close the port (the session stays open)."""
        self._stop.set()
        if self._thread is not None and self._thread is not threading.current_thread():
            self._thread.join(timeout)
        self._thread = None

    @property
    def running(self) -> bool:
        """Whether the producer thread is alive."""
        return self._thread is not None and self._thread.is_alive()

    def start_recording(self, session: Session) -> None:
        """Record into ``session`` (created with :meth:`Session.create`) from the next chunk."""
        if not session.recording:
            raise InputError(f"session {session.name} is not open for recording")
        with self._session_lock:
            if self._session is not None:
                raise InputError("already recording; stop the current recording first")
            cfg = self.decoder.config
            if cfg is not None:
                session.update(device=cfg.as_dict())
            self._session = session

    def stop_recording(self, status: str = "closed") -> Session | None:
        """Stop recording; close and return the session (``None`` if none)."""
        with self._session_lock:
            session, self._session = self._session, None
        if session is not None:
            session.set_stats(self.stats())
            session.close(status)
        return session

    @property
    def session(self) -> Session | None:
        """The session being recorded, if any."""
        return self._session

    def latest_t(self) -> float | None:
        """Device time of the newest sample (the time to stamp laps and marks with)."""
        return self._last_t

    def stats(self) -> dict:
        """Snapshot: decoder statistics, link state, rates, losses, reconnects."""
        snap = self.decoder.stats.as_dict()
        window = self._rate_window
        if len(window) >= 2 and window[-1][0] > window[0][0]:
            span = window[-1][0] - window[0][0]
            snap["bytes_per_s"] = (window[-1][1] - window[0][1]) / span
            snap["frames_per_s"] = (window[-1][2] - window[0][2]) / span
        else:
            snap["bytes_per_s"] = snap["frames_per_s"] = 0.0
        snap.update(state=self.state, port=self.port, format=self.decoder.format,
                    reconnects=self.reconnects, losses=self.losses, gaps=len(self.gaps),
                    recording=self._session is not None, latest_t=self._last_t)
        cfg = self.decoder.config
        if cfg is not None:
            snap["device"] = cfg.as_dict()
        return snap

    # -- the producer -------------------------------------------------------------------------
    def _emit(self, kind: str, detail: str = "", **data) -> None:
        if self._on_event is not None:
            self._on_event(AcquisitionEvent(kind, detail, data))

    def _run(self) -> None:
        link = self.link
        next_stats = time.monotonic() + self._stats_every_s
        ever_opened = False
        failed_reported = False
        try:
            while not self._stop.is_set():
                if not link.is_open:
                    try:
                        link.open()
                    except LinkError as exc:
                        if not self._reconnect and not ever_opened:
                            self.error = str(exc)
                            self._emit("open_failed", str(exc))
                            break
                        if not failed_reported:
                            self._emit("open_failed", str(exc))
                            failed_reported = True
                        self.state = "reconnecting" if ever_opened else "opening"
                        self._stop.wait(self._backoff.next())
                        continue
                    failed_reported = False
                    self._backoff.reset()
                    self.state = "streaming"
                    if ever_opened:
                        self.reconnects += 1
                        self._emit("reconnected", link.url)
                    else:
                        ever_opened = True
                        self._emit("opened", link.url)
                try:
                    data = link.read()
                except LinkLost as exc:
                    link.close()
                    self._sync_session(force=True)  # what came before the loss is on disk
                    self.losses += 1
                    self._lost_since_sample = True
                    self._outage_noted = False
                    self._lost_reason = str(exc)
                    self.state = "reconnecting"
                    self._emit("lost", str(exc), last_t=self._last_t)
                    if not self._reconnect:
                        break
                    continue
                if data:
                    with self._session_lock:
                        self._handle(data)
                now = time.monotonic()
                if now >= next_stats:
                    next_stats = now + self._stats_every_s
                    self._tick(now)
        except Exception as exc:
            # A bug must not vanish with a silent thread: say it, then stop (the UI shows it).
            self.error = f"reader stopped: {type(exc).__name__}: {exc}"
            self._emit("error", self.error)
        finally:
            link.close()
            held = self.decoder.flush()  # samples still waiting for a config frame
            if len(held):
                with self._session_lock:
                    self._store(held, self._session)
            self.state = "stopped"
            self._emit("stopped", self.error)

    def _tick(self, now: float) -> None:
        stats = self.decoder.stats
        self._rate_window.append((now, stats.bytes_in, stats.frames))
        if len(self._rate_window) > 5:
            del self._rate_window[0]
        snapshot = self.stats()
        session = self._session
        if session is not None:
            session.set_stats(snapshot)
        self._sync_session()
        self._emit("stats", "", **snapshot)

    def _sync_session(self, force: bool = False) -> None:
        """fsync the recording on the reader's clock, not only when samples arrive."""
        with self._session_lock:
            session = self._session
            if session is None:
                return
            try:
                session.sync(force)
            except InputError as exc:
                self._recording_failed(exc)

    def _handle(self, data: bytes) -> None:
        now = time.monotonic()
        if self._lost_since_sample and not self._outage_noted \
                and self._last_data_host is not None:
            # First bytes after a loss: if the device restarted meanwhile, its clock restarted
            # too; the host clock is the only measure of how long it was away.
            self.decoder.note_outage(now - self._last_data_host)
            self._outage_noted = True
        self._last_data_host = now
        session = self._session
        if session is not None:
            try:
                session.write_raw(data)
            except InputError as exc:
                self._recording_failed(exc)
                session = None
        mode_before = self.decoder.mode
        block = self.decoder.feed(data)
        if self.decoder.mode != mode_before:
            self._emit("format", self.decoder.format)
        cfg = self.decoder.config
        if cfg is not None and cfg != self._config_seen:
            changed = self._config_seen is None or (
                (cfg.rate_hz, cfg.range_g) != (self._config_seen.rate_hz, self._config_seen.range_g))
            self._config_seen = cfg
            if changed:
                self._emit("config", f"{cfg.rate_hz} Hz ±{cfg.range_g} g fw {cfg.firmware}",
                           **cfg.as_dict())
                # acquisition.md: clones may answer WHO_AM_I with 0x98 etc.: warn, don't refuse.
                for where, who in (("seat", cfg.whoami_seat), ("differential", cfg.whoami_diff)):
                    if who != WHOAMI_MPU6050:
                        self._emit("sensor_warning", f"{where} sensor WHO_AM_I 0x{who:02X} "
                                   "(not 0x68: a clone or no sensor); data kept")
                if session is not None:
                    try:
                        session.update(device=cfg.as_dict())
                    except InputError as exc:
                        self._recording_failed(exc)
                        session = None
        for text in block.texts:
            self._emit("text", text)
        if len(block):
            self._store(block, session)

    def _store(self, block: SampleBlock, session: Session | None) -> None:
        self._record_gaps(block, session)
        if session is not None:
            try:
                session.write_samples(block)
            except InputError as exc:
                self._recording_failed(exc)
        self.ring.append(block)
        self._last_t = float(block.t[-1])
        self._last_seq = int(block.seq[-1])

    def _record_gaps(self, block: SampleBlock, session: Session | None) -> None:
        gaps = list(block.gaps)
        first_after_loss = self._lost_since_sample
        self._lost_since_sample = False
        for k, gap in enumerate(gaps):
            after_loss = first_after_loss and k == 0 and gap.seq_after == int(block.seq[0])
            if not (after_loss or gap.restart) and gap.t_after - gap.t_before < self._gap_min_s:
                continue
            reason = "link lost: " + self._lost_reason if after_loss else "frames missing"
            if gap.restart:
                reason = ("link lost: " + self._lost_reason + "; " if after_loss else "") + \
                    RESTART_REASON
            self._add_gap(gap.t_before, gap.t_after, gap.lost_frames, reason, session)
        if first_after_loss and not (gaps and gaps[0].seq_after == int(block.seq[0])) \
                and self._last_t is not None:
            # The link dropped but no frame was lost (only silence): still a gap in time.
            self._add_gap(self._last_t, float(block.t[0]), 0,
                          "link lost: " + self._lost_reason, session)

    def _add_gap(self, t0: float, t1: float, lost: int, reason: str, session) -> None:
        entry = {"t_start": t0, "t_end": t1, "lost_frames": lost, "reason": reason}
        self.gaps.append(entry)
        self._emit("gap", f"{lost} frames lost between {t0:.3f} s and {t1:.3f} s ({reason})",
                   **entry)
        if session is not None:
            try:
                session.add_gap(t0, t1, lost, reason)
            except InputError as exc:
                self._recording_failed(exc)

    def _recording_failed(self, exc: InputError) -> None:
        with self._session_lock:
            session, self._session = self._session, None
        kind = "disk_full" if isinstance(exc, DiskFullError) else "record_error"
        close_error = ""
        if session is not None:
            try:
                session.close("interrupted")
            except InputError as again:
                # The disk is still full: the manifest keeps its last good version.
                close_error = str(again)
        self._emit(kind, str(exc), session=str(session.path) if session else "",
                   close_error=close_error)
