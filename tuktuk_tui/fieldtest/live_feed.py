"""The live screen's data side: owns the acquisition, the session and the live evaluation.

The producer thread (:class:`tuktuk_tui.acquire.reader.Acquisition`) fills a ring buffer and
reports rare events through a callback, which this class turns into Textual messages with
``post_message`` (thread-safe, never blocks the reader, unlike ``call_from_thread``, which
waits for the event loop). The screen's timer calls :meth:`LiveFeed.view`, which
takes a snapshot and asks ``analysis`` for the numbers: the streaming seat total value a_v
(:class:`analysis.iso2631.LiveTotalValue`) on the samples that arrived since the last tick.
The sprung/unsprung peaks come at most once a second from :meth:`LiveFeed.spectrum`, which the
live screen calls in a thread worker (:class:`~tuktuk_tui.fieldtest.live_spectrum.LiveSpectrum`:
a running Welch average that bridges isolated lost frames for this view only).
"""

from __future__ import annotations

import threading
import time
from dataclasses import dataclass
from pathlib import Path
from typing import Callable

import numpy as np
from textual.message import Message

from tuktuk_tui.acquire import events as ev
from tuktuk_tui.acquire.events import AcquisitionStats, LinkState
from tuktuk_tui.device.protocol import DEFAULT_RATE_HZ
from tuktuk_tui.errors import InputError
from tuktuk_tui.fieldtest.live_shocks import LiveShocks
from tuktuk_tui.fieldtest.live_spectrum import SPECTRUM_S, LiveSpectrum, SpectrumView
from tuktuk_tui.ui.widgets.comfort_gauge import ComfortReading
from tuktuk_tui.ui.widgets.link_health import LinkReading
from tuktuk_tui.ui.widgets.recording_status import RecordingReading
from tuktuk_tui.ui.widgets.shock_counter import ShockReading

__all__ = ["LiveFeed", "LiveView", "SpectrumView", "BUFFER_S", "SPECTRUM_S"]

#: Seconds kept in the ring buffer (the traces show ``window_s`` of it).
BUFFER_S = 30.0
#: Silence after which the lap clock and marks run on the host clock (an outage): ten frame
#: periods of the slowest link burst (an HC-05 sends every ≈ 20 ms), far above jitter.
OUTAGE_S = 0.5
#: The note saved with a mark made while no samples arrive.
MARKED_IN_GAP = "marked during a gap"


@dataclass(frozen=True)
class LiveView:
    """Everything one redraw needs."""

    t: np.ndarray
    seat: np.ndarray
    diff: np.ndarray
    spectrum: SpectrumView | None
    comfort: ComfortReading
    link: LinkReading
    recording: RecordingReading
    shocks: ShockReading | None = None


class LiveFeed:
    """One connection: acquisition + (optional) recording session + live evaluation."""

    class LinkChanged(Message):
        """The link opened, failed to open, was lost, reconnected, a gap was recorded, or a
        lost-frame count was capped by the device time.

        ``event`` is the acquisition's event (:mod:`tuktuk_tui.acquire.events`); receivers
        dispatch on its class.
        """

        def __init__(self, event: ev.AcquisitionEvent) -> None:
            super().__init__()
            self.event = event

    class RecordingStopped(Message):
        """Recording stopped by itself (disk full, write error); the live view goes on."""

        def __init__(self, reason: str) -> None:
            super().__init__()
            self.reason = reason

    def __init__(self, port: str, *, baud: int = 115200, target=None,
                 recordings_dir: Path = Path("recordings"), vehicle: str = "tuktuk",
                 window_s: float = 10.0, disk_free: Callable[[Path], int] | None = None,
                 acquisition=None, ring=None, session_name: str = "field",
                 clock: Callable[[], float] = time.monotonic) -> None:
        self.port = port
        self.clock = clock
        """Host clock for silence and rate limits (tests inject a fixed one)."""
        self.baud = baud
        self.target = target
        self.recordings_dir = Path(recordings_dir)
        self.vehicle = vehicle
        self.window_s = window_s
        self.disk_free = disk_free
        self.session_name = session_name
        self.session_folder: str | None = None
        """Exact folder name for the next recording (default ``<date>_<vehicle>_<name>``)."""
        self.resume_folder: Path | None = None
        """A recording this connection continues (recording/resume.py), set before start."""
        self.acquisition = acquisition
        self.ring = ring if ring is not None else getattr(acquisition, "ring", None)
        self.session = None
        self._laps: tuple[object, int, list[dict]] | None = None
        """``(session, saves, laps)`` as last read. Laps change only with a manifest save, so a
        redraw tick reads them again only when the session's save count moved, and need not
        take the session's lock (held by the reader thread while it saves with an fsync) on
        every tick. Keyed on the count rather than cleared by the actions: the spectrum worker
        reads the laps too, and a read of the old laps racing a lap start would otherwise
        stay cached after the lap began."""
        self.link_state = LinkState.OPENING
        self.link_detail = ""
        self.stopped_reason = ""
        self._evaluator = None
        self._fs = float(DEFAULT_RATE_HZ)
        self._consumed = 0
        self._comfort = ComfortReading(None, None, "")
        self._spectrum = LiveSpectrum()
        self._shocks = LiveShocks()
        self._analysis_ready = threading.Event()
        """Clear while :meth:`warm_up` imports ``analysis`` in a worker: the comfort evaluation
        waits meanwhile (its samples stay in the ring for it) instead of blocking the event
        loop on the import lock."""
        self._analysis_ready.set()
        self._free_at = -1e9
        self._free: int | None = None
        self._recording_failed = ""
        self._arrived_total = 0
        self._arrived_at = clock()

    # -- lifecycle ---------------------------------------------------------------------------
    def start(self) -> None:
        """Open the port in the producer thread (errors arrive as events, not exceptions)."""
        if self.acquisition is None:
            from tuktuk_tui.acquire.reader import Acquisition

            self.acquisition = Acquisition(self.port, baudrate=self.baud, on_event=self._on_event,
                                           ring_seconds=BUFFER_S)
            self.ring = self.acquisition.ring
        try:
            if self.resume_folder is not None:
                self._resume()
        finally:
            self.acquisition.start()  # live data even when the recording cannot go on

    def _resume(self) -> None:
        """Record into the recording to continue; the decoder goes on from its last sample."""
        from tuktuk_tui.recording.resume import resume_session

        folder, self.resume_folder = self.resume_folder, None
        session = resume_session(folder)
        decoder = getattr(self.acquisition, "decoder", None)  # a replay has none
        if session.resumed_after is not None and decoder is not None:
            decoder.continue_after(*session.resumed_after, session.resume_outage_s)
        self.session = session
        self.stopped_reason = self._recording_failed = ""
        self.acquisition.start_recording(session)

    def begin_warm_up(self) -> None:
        """Announce a :meth:`warm_up` about to run in a worker (call on the UI thread first)."""
        self._analysis_ready.clear()

    def warm_up(self, fs: float = float(DEFAULT_RATE_HZ)) -> None:
        """Import ``analysis`` (scipy, ≈ 1 s) and design the Wd and Wk filters at ``fs`` (≈ 50 ms,
        cached by ``analysis.weighting``) in the calling thread, then let comfort run."""
        try:
            from analysis.iso2631 import LiveTotalValue
            from analysis.spectral_peaks import spectrum_peaks  # noqa: F401  (scipy.signal, special)
            from scipy.special import fdtri  # noqa: F401

            LiveTotalValue(fs)
        finally:
            self._analysis_ready.set()

    def stop(self) -> None:
        """End a running lap, close the session, stop the producer thread."""
        try:
            if self.open_lap() is not None:
                self.end_lap()
        except InputError:
            pass  # nothing to end any more; the lap keeps its last mark
        try:
            if self.session is not None:
                self.stop_recording()
        finally:
            if self.acquisition is not None:
                self.acquisition.stop()

    # -- events from the producer thread -------------------------------------------------------
    def _post(self, message: Message) -> None:
        if self.target is not None:
            self.target.post_message(message)

    def _on_event(self, event: ev.AcquisitionEvent) -> None:
        """Acquisition callback (runs in the reader thread): only cheap work and post_message.

        Statistics (once a second) are ignored here: the redraw timer pulls them itself.
        """
        if isinstance(event, (ev.LinkOpened, ev.LinkReconnected)):
            self.link_state, self.link_detail = LinkState.STREAMING, ""
            self._post(self.LinkChanged(event))
        elif isinstance(event, ev.LinkLost):
            self.link_state, self.link_detail = LinkState.RECONNECTING, event.reason
            self._post(self.LinkChanged(event))
        elif isinstance(event, ev.OpenFailed):
            if self.link_state != LinkState.RECONNECTING:
                self.link_state = LinkState.OPENING
            self.link_detail = event.reason
            self._post(self.LinkChanged(event))
        elif isinstance(event, (ev.GapRecorded, ev.LostFramesCapped)):
            self._post(self.LinkChanged(event))
        elif isinstance(event, ev.RecordingFailed):
            # The acquisition has already closed the session; the UI thread forgets it.
            self._recording_failed = event.reason or event.label.replace("_", " ")
            self._post(self.RecordingStopped(self._recording_failed))

    # -- time and laps -------------------------------------------------------------------------
    def latest_t(self) -> float:
        """Device time (s) of the newest sample; InputError before the first one."""
        t = self.ring.latest_t() if self.ring is not None else None
        if t is None:
            raise InputError("no data from the sensor yet; wait for the link (see link panel)")
        return t

    def device_now(self) -> tuple[float, bool]:
        """Device time now and whether the link is in an outage.

        While samples flow this is the newest sample's time. After :data:`OUTAGE_S` without
        one, the host clock goes on from it (the link's clock mapping: device time of the
        newest sample + host time since it arrived), so a lap timer keeps running and a mark
        keeps the moment it was pressed; the device clock takes over again with the next
        sample (a device restart is bridged with the same host estimate by the decoder).
        Only a real acquisition has that mapping; a replay's time is its samples'.
        """
        t = self.latest_t()
        mapping = getattr(self.acquisition, "last_arrival", None)
        anchor = mapping() if callable(mapping) else None
        if anchor is None or anchor[0] != t:
            return t, False  # a replay has no real time; a newer sample is on its way
        silence = time.monotonic() - anchor[1]  # the reader's clock, whatever self.clock is
        return (t + silence, True) if silence > OUTAGE_S else (t, False)

    def _check_recording(self) -> None:
        """Forget a session the acquisition closed after a write failure (UI thread)."""
        if self._recording_failed and self.session is not None:
            self.stopped_reason = self._recording_failed
            self._stopped_session = self.session
            self.session = None

    def laps(self) -> list[dict]:
        """The session's laps (empty when not recording)."""
        self._check_recording()
        session = self.session
        if session is None:
            return []
        cached = self._laps
        if cached is None or cached[0] is not session or cached[1] != session.saves:
            saves, laps = session.laps_at()
            cached = self._laps = (session, saves, laps)
        return cached[2]

    def open_lap(self) -> dict | None:
        """The lap in progress."""
        laps = self.laps()
        return next((lap for lap in reversed(laps) if lap.get("t_end") is None), None)

    def start_lap(self, speed_kmh: float, run: int, distance_m: float) -> int:
        """Start a lap now (recording starts first if needed); a_w restarts."""
        t, _ = self.device_now()
        if self.session is None:
            self.start_recording()
        lap_id = self.session.start_lap(speed_kmh, run, t, distance_m=distance_m)
        if self._evaluator is not None:
            self._evaluator.reset()
        self._spectrum.restart()  # the spectrum shown during a lap is that lap's
        self._shocks.lap_started()  # and so are the shocks counted
        return lap_id

    def end_lap(self) -> dict:
        """End the lap now."""
        if self.session is None:
            raise InputError("no lap is running")
        t_start = float(self.open_lap()["t_start"])
        return self.session.end_lap(max(self.device_now()[0], t_start))

    def mark_segment(self, name: str) -> bool:
        """The open lap enters ``name`` now (saved at once by the session); returns whether
        it was marked during an outage (then flagged :data:`MARKED_IN_GAP`)."""
        t, outage = self.device_now()
        self.session.mark_segment(name, t, MARKED_IN_GAP if outage else None)
        return outage

    def undo_last_mark(self) -> None:
        """Remove the last mark of the open lap."""
        self.session.undo_last_mark()

    # -- recording -----------------------------------------------------------------------------
    @property
    def recording(self) -> bool:
        """Whether samples are being written to a session folder."""
        return self.session is not None

    def start_recording(self) -> str:
        """Create a session folder and hand it to the producer thread; returns its name."""
        from tuktuk_tui.recording.session import Session

        free = self._disk_free()
        if free is not None and free < 1 << 20:
            raise InputError(f"less than 1 MB free under {self.recordings_dir}; free space first")
        self.session = Session.create(self.recordings_dir, self.session_name,
                                      vehicle=self.vehicle, port=self.port,
                                      folder=self.session_folder)
        self.stopped_reason = self._recording_failed = ""
        self.acquisition.start_recording(self.session)
        return self.session.path.name

    def stop_recording(self) -> None:
        """Stop writing and close the session."""
        session, self.session = self.session, None
        if session is None:
            return
        if self.acquisition is not None:
            self.acquisition.stop_recording()  # closes the session (flush, fsync, manifest)
        session.close()  # idempotent; closes it when no acquisition did

    def _disk_free(self) -> int | None:
        if self.disk_free is None:
            return None
        now = self.clock()
        if now - self._free_at > 2.0:  # statvfs is cheap, but not per redraw
            self._free_at = now
            try:
                self._free = int(self.disk_free(self.recordings_dir))
            except OSError:
                self._free = None
        return self._free

    # -- the redraw's view ---------------------------------------------------------------------
    def view(self, axis: int = 2, *, spectrum: bool = True) -> LiveView:
        """Snapshot the ring, update comfort (new samples only) and, once a second, the spectrum."""
        self._check_recording()
        if self.ring is None:
            from tuktuk_tui.device.decoder import SampleBlock

            block = SampleBlock.empty()
        else:
            block = self.ring.snapshot()
        if self.ring is not None and self.ring.total != self._arrived_total:
            self._arrived_total, self._arrived_at = self.ring.total, self.clock()
        self._update_comfort(block)
        if spectrum:
            self._update_spectrum(block)
        window = block.t >= (block.t[-1] - self.window_s) if len(block) else slice(0, 0)
        return LiveView(block.t[window], block.seat[window], block.diff[window],
                        self._spectrum.view, self._comfort, self._link_reading(),
                        self._recording_reading(), self._shocks.reading)

    def spectrum(self) -> SpectrumView | None:
        """The live spectrum, recomputed when the last one is a second old.

        Thread-safe (the live screen calls it in a worker, tests on the event loop): the ring
        snapshot is locked by the ring, the running average by the feed.
        """
        if self.ring is not None:
            self._update_spectrum(self.ring.snapshot())
        return self._spectrum.view

    def spectrum_note(self) -> str:
        """What the spectrum shows, or why there is none yet, in one short line."""
        view = self._spectrum.view
        if view is not None:
            return view.note
        s = self._stats()
        frames, lost = (s.frames, s.lost_frames) if s is not None else (0, 0)
        percent = 100.0 * lost / (frames + lost) if frames + lost else 0.0
        if percent >= 0.05:
            return f"waiting for 4 s without gaps: link losing {percent:.1f} %"
        return "waiting for 4 s of samples" + (" of this lap" if self.open_lap() else "")

    def _update_comfort(self, block) -> None:
        if not self._analysis_ready.is_set():
            return  # warming up in a worker: these samples are evaluated at the next tick
        total = self.ring.total
        new = min(total - self._consumed, len(block))
        self._consumed = total
        if new <= 0:
            return
        # Imported at the first samples, not at the first tick: by then the screen's warm-up
        # worker has imported scipy (≈ 1 s) off the event loop.
        from analysis.iso2631 import COMFORT_BANDS, LiveTotalValue

        if self._evaluator is None:
            self._fs = self._rate()
            self._evaluator = LiveTotalValue(self._fs)
        # The seat's a_v (Wd x, Wd y, Wk z; k = 1) is the one basis of every comfort label,
        # here as in the reports (ISO 2631-1 8.2.3).
        total = self._evaluator.update(block.seat[-new:, :])
        self._shocks.feed(block.seat[-new:, 2], block.diff[-new:, 2], self._fs)
        in_lap = self.open_lap() is not None
        reaction = total.reaction if in_lap else total.running_reaction
        names = [band[0] for band in COMFORT_BANDS]
        self._comfort = ComfortReading(
            total.running_a_v, total.a_v if in_lap else None, reaction.label,
            reaction.bands, names.index(reaction.label) if reaction.label in names else 0,
            tuple(tuple(band) for band in COMFORT_BANDS))

    def _update_spectrum(self, block) -> None:
        self._spectrum.update(block, self._rate(), self.clock())

    def _rate(self) -> float:
        stats = self._stats()
        rate = stats.rate_hz if stats is not None else None
        return rate if rate else float(DEFAULT_RATE_HZ)

    def _stats(self) -> AcquisitionStats | None:
        return None if self.acquisition is None else self.acquisition.stats()

    def _link_reading(self) -> LinkReading:
        s = self._stats()
        silence = self.clock() - self._arrived_at
        if s is None:
            return LinkReading(str(self.link_state), 0.0, 0.0, 0, 0, silence, port=self.port,
                               detail=self.link_detail)
        frames, lost = s.frames, s.lost_frames
        state = "silent" if silence > 1.0 and s.state == LinkState.STREAMING else str(s.state)
        return LinkReading(
            state=state, frames_per_s=s.frames_per_s,
            lost_percent=100.0 * lost / (frames + lost) if frames + lost else 0.0,
            crc_errors=s.crc_errors, reconnects=s.reconnects, silence_s=silence,
            port=self.port, detail=self.link_detail, gaps=s.gaps)

    def _recording_reading(self) -> RecordingReading:
        return RecordingReading(self.session is not None,
                                self.session.path.name if self.session is not None else "",
                                self._disk_free(), self.stopped_reason)
