"""The acquisition: one producer thread that owns the port (link → decoder → recorder → ring).

:class:`Acquisition` opens the link, reads with a short timeout (so :meth:`Acquisition.stop`
is noticed within ≈0.1 s), decodes, appends raw bytes and samples to the session being
recorded, and fills the :class:`~tuktuk_tui.acquire.ring.RingBuffer` the screen reads on its
own timer. It reports only *rare* events through a callback, never one per sample: the
dataclasses of :mod:`tuktuk_tui.acquire.events` (link opened, lost, reconnected, a gap
recorded, statistics about once a second, format, device text, config, a sensor warning, a
lost-frame count capped by the device time, a recording that failed, stopped). The callback
runs on the producer thread: keep it short (Textual: ``post_message``, never
``call_from_thread``, which blocks the reader until the event loop answers).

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
>>> type(events[0]).__name__, type(events[-1]).__name__
('LinkOpened', 'Stopped')
"""

from __future__ import annotations

import threading
import time
from typing import Callable

import numpy as np

from tuktuk_tui.acquire import events as ev
from tuktuk_tui.acquire.events import AcquisitionEvent, AcquisitionStats, LinkState
from tuktuk_tui.acquire.rig_window import RigWindow
from tuktuk_tui.acquire.ring import RingBuffer
from tuktuk_tui.device.decoder import RESTART_REASON, SampleBlock
from tuktuk_tui.device.link import Backoff, LinkError, SerialLink
from tuktuk_tui.device.link import LinkLost as LinkLostError
from tuktuk_tui.device.protocol import BAUD_RATE, WHOAMI_MPU6050
from tuktuk_tui.device.text_decoder import AutoDecoder
from tuktuk_tui.errors import InputError
from tuktuk_tui.recording.folder import DiskFullError
from tuktuk_tui.recording.session import Session

__all__ = ["AcquisitionEvent", "Acquisition"]


class Acquisition:
    """Producer thread: reads a port, decodes, records, fills the ring buffer.

    Parameters
    ----------
    port : str
        Device path or pyserial URL.
    baudrate : int
        115200 for the tuktuk firmware.
    on_event : callable, optional
        Called with each event (:mod:`tuktuk_tui.acquire.events`) on the producer thread.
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
        # Sample frames decoded when the link was lost: the first sample after the loss is the
        # next one (samples held for a config frame come out with the first block after the
        # reconnect, before it).
        self._frames_at_loss: int | None = None
        # Host time of the last chunk, for the outage estimate a restarted device needs.
        self._last_data_host: float | None = None
        self._outage_noted = False
        self._last_t: float | None = None
        self._last_sample_host: float | None = None
        self._last_seq: int | None = None
        self._config_seen = None
        self._text_count = 0
        self.state = LinkState.IDLE
        self.reconnects = 0
        self.losses = 0
        self.gaps: list[ev.GapRecorded] = []
        self._rate_window: list[tuple[float, int, int]] = []
        self._rig_window: RigWindow | None = None
        self.rig_verdict: dict | None = None
        """The last rig check's verdict (:meth:`analysis.rig_check.RigCheck.as_dict`): every
        session this acquisition records gets it in its manifest (key ``rig_check``)."""
        self.error = ""

    # -- control ------------------------------------------------------------------------------
    def start(self) -> None:
        """Start the producer thread (returns at once)."""
        if self._thread is not None:
            raise RuntimeError("acquisition already started")
        self._stop.clear()
        self.state = LinkState.OPENING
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
            if self.rig_verdict is not None:
                session.update(rig_check=self.rig_verdict)
            self._session = session

    def watch_rig(self, seconds: float) -> RigWindow:
        """Keep the blocks of the next ``seconds`` of device time for the rig check (a
        window already open is closed first); see :mod:`tuktuk_tui.acquire.rig_window`."""
        window = RigWindow(seconds, crc_errors_before=self.decoder.stats.crc_errors)
        old, self._rig_window = self._rig_window, window
        if old is not None:
            old.close()
        return window

    def set_rig_verdict(self, verdict: dict) -> None:
        """Keep ``verdict`` for the sessions to come and store it in the one being recorded
        (as ``tuktuk check --session`` does)."""
        with self._session_lock:
            self.rig_verdict = verdict
            session = self._session
            if session is not None:
                try:
                    session.update(rig_check=verdict)
                except InputError as exc:
                    self._recording_failed(exc)

    def stop_recording(self, status: str = "closed") -> Session | None:
        """Stop recording; close and return the session (``None`` if none)."""
        with self._session_lock:
            session, self._session = self._session, None
        if session is not None:
            session.set_stats(self.stats().as_dict())
            session.close(status)
        return session

    @property
    def session(self) -> Session | None:
        """The session being recorded, if any."""
        return self._session

    def latest_t(self) -> float | None:
        """Device time of the newest sample (the time to stamp laps and marks with)."""
        return self._last_t

    def last_arrival(self) -> tuple[float, float] | None:
        """The link's clock mapping: (device time of the newest sample, host
        ``time.monotonic()`` when it arrived); ``None`` before the first sample."""
        t, host = self._last_t, self._last_sample_host
        return None if t is None or host is None else (t, host)

    def stats(self) -> AcquisitionStats:
        """Snapshot: decoder statistics, link state, rates, losses, reconnects."""
        window = self._rate_window
        bytes_per_s = frames_per_s = 0.0
        if len(window) >= 2 and window[-1][0] > window[0][0]:
            span = window[-1][0] - window[0][0]
            bytes_per_s = (window[-1][1] - window[0][1]) / span
            frames_per_s = (window[-1][2] - window[0][2]) / span
        cfg = self.decoder.config
        return AcquisitionStats(
            state=self.state, port=self.port, format=self.decoder.format,
            bytes_per_s=bytes_per_s, frames_per_s=frames_per_s, reconnects=self.reconnects,
            losses=self.losses, gaps=len(self.gaps), recording=self._session is not None,
            latest_t=self._last_t, decoder=self.decoder.stats.as_dict(),
            device=cfg.as_dict() if cfg is not None else None)

    # -- the producer -------------------------------------------------------------------------
    def _emit(self, event: AcquisitionEvent) -> None:
        if self._on_event is not None:
            self._on_event(event)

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
                            self._emit(ev.OpenFailed(str(exc)))
                            break
                        if not failed_reported:
                            self._emit(ev.OpenFailed(str(exc)))
                            failed_reported = True
                        self.state = LinkState.RECONNECTING if ever_opened else LinkState.OPENING
                        self._stop.wait(self._backoff.next())
                        continue
                    failed_reported = False
                    self._backoff.reset()
                    self.state = LinkState.STREAMING
                    if ever_opened:
                        self.reconnects += 1
                        self._emit(ev.LinkReconnected(link.url))
                    else:
                        ever_opened = True
                        self._emit(ev.LinkOpened(link.url))
                try:
                    data = link.read()
                except LinkLostError as exc:
                    link.close()
                    self._sync_session(force=True)  # what came before the loss is on disk
                    self.losses += 1
                    if self._rig_window is not None:
                        self._rig_window.link_lost()
                    self._lost_since_sample = True
                    self._frames_at_loss = self.decoder.frames_decoded()
                    self._outage_noted = False
                    self._lost_reason = str(exc)
                    self.state = LinkState.RECONNECTING
                    self._emit(ev.LinkLost(str(exc), self._last_t))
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
            self._emit(ev.ReaderFailed(self.error))
        finally:
            link.close()
            held = self.decoder.flush()  # samples still waiting for a config frame
            if len(held):
                with self._session_lock:
                    self._store(held, self._session)
            self.state = LinkState.STOPPED
            self._emit(ev.Stopped(self.error))

    def _tick(self, now: float) -> None:
        stats = self.decoder.stats
        self._rate_window.append((now, stats.bytes_in, stats.frames))
        if len(self._rate_window) > 5:
            del self._rate_window[0]
        snapshot = self.stats()
        session = self._session
        if session is not None:
            session.set_stats(snapshot.as_dict())
        self._sync_session()
        self._emit(ev.StatsUpdated(snapshot))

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
        config_before = self.decoder.config
        block = self.decoder.feed(data)
        if self.decoder.mode != mode_before:
            self._emit(ev.FormatDetected(self.decoder.format))
        cfg = self.decoder.config
        if cfg is not None and cfg != self._config_seen:
            changed = self._config_seen is None or (
                (cfg.rate_hz, cfg.range_g) != (self._config_seen.rate_hz, self._config_seen.range_g))
            self._config_seen = cfg
            if changed:
                self._emit(ev.ConfigReceived(cfg.rate_hz, cfg.range_g, str(cfg.firmware),
                                             cfg.as_dict()))
                # Clone boards answer WHO_AM_I with 0x98, 0x70 ... and measure all the same:
                # warn, don't refuse.
                for where, who in (("seat", cfg.whoami_seat), ("differential", cfg.whoami_diff)):
                    if who != WHOAMI_MPU6050:
                        self._emit(ev.SensorWarned(
                            f"{where} sensor WHO_AM_I 0x{who:02X} "
                            "(not 0x68: a clone or no sensor); data kept"))
                if session is not None:
                    try:
                        session.update(device=cfg.as_dict())
                    except InputError as exc:
                        self._recording_failed(exc)
                        session = None
        for text in block.texts:
            self._emit(ev.TextReceived(text))
        if len(block):
            self._store(block, session)
            window = self._rig_window
            # The block the first config frame releases holds samples that waited for it:
            # their late arrival would fake a delivery delay, so the rig window skips it.
            if window is not None and (config_before is not None or cfg is None) \
                    and window.add(block, now, self.decoder) and self._rig_window is window:
                self._rig_window = None

    def _store(self, block: SampleBlock, session: Session | None) -> None:
        self._record_gaps(block, session)
        if session is not None:
            try:
                session.write_samples(block)
            except InputError as exc:
                self._recording_failed(exc)
        self.ring.append(block)
        self._last_sample_host = time.monotonic()
        self._last_t = float(block.t[-1])
        self._last_seq = int(block.seq[-1])

    def _record_gaps(self, block: SampleBlock, session: Session | None) -> None:
        gaps = list(block.gaps)
        first = self._first_after_loss(block) if self._lost_since_sample else None
        loss_gap = None
        if first is not None:
            self._lost_since_sample = False
            loss_gap = next((k for k, g in enumerate(gaps) if g.seq_after == int(block.seq[first])),
                            None)
        for k, gap in enumerate(gaps):
            if gap.capped:
                self._emit(ev.LostFramesCapped(t_before=gap.t_before, t_after=gap.t_after,
                                               claimed=gap.claimed, counted=gap.lost_frames))
            after_loss = k == loss_gap
            if not (after_loss or gap.restart) and gap.t_after - gap.t_before < self._gap_min_s:
                continue
            reason = "link lost: " + self._lost_reason if after_loss else "frames missing"
            if gap.restart:
                reason = ("link lost: " + self._lost_reason + "; " if after_loss else "") + \
                    RESTART_REASON
            self._add_gap(gap.t_before, gap.t_after, gap.lost_frames, reason, session)
        if first is not None and loss_gap is None:
            # The link dropped but no frame was lost (only silence): still a gap in time,
            # from the last sample before the loss to the first after it.
            before = float(block.t[first - 1]) if first > 0 else self._last_t
            if before is not None:
                self._add_gap(before, float(block.t[first]), 0,
                              "link lost: " + self._lost_reason, session)

    def _first_after_loss(self, block: SampleBlock) -> int | None:
        """Index in ``block`` of the first sample received after the link loss; ``None`` while
        the block holds only samples from before it (released late by the decoder)."""
        if self._frames_at_loss is None:
            return 0
        first = self._frames_at_loss - (self.decoder.stats.frames - len(block))
        if first >= len(block):
            return None
        return max(0, first)

    def _add_gap(self, t0: float, t1: float, lost: int, reason: str, session) -> None:
        gap = ev.GapRecorded(t_start=t0, t_end=t1, lost_frames=lost, reason=reason)
        self.gaps.append(gap)
        self._emit(gap)
        if session is not None:
            try:
                session.add_gap(t0, t1, lost, reason)
            except InputError as exc:
                self._recording_failed(exc)

    def _recording_failed(self, exc: InputError) -> None:
        with self._session_lock:
            session, self._session = self._session, None
        event_type = ev.DiskFull if isinstance(exc, DiskFullError) else ev.RecordingFailed
        close_error = ""
        if session is not None:
            try:
                session.close("interrupted")
            except InputError as again:
                # The disk is still full: the manifest keeps its last good version.
                close_error = str(again)
        self._emit(event_type(str(exc), str(session.path) if session else "", close_error))
