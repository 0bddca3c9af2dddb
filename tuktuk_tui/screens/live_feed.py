"""The live screen's data side: owns the acquisition, the session and the live evaluation.

Not a widget: the producer thread (:class:`tuktuk_tui.acquisition.Acquisition`) fills a ring
buffer and reports rare events through a callback, which this class turns into Textual messages
with ``post_message`` (thread-safe, never blocks the reader; STYLE.md forbids
``call_from_thread`` in the hot loop). The screen's timer calls :meth:`LiveFeed.view`, which
takes a snapshot and asks ``analysis`` for the numbers: the streaming Wk evaluator
(:class:`analysis.iso2631.LiveEvaluator`) on the samples that arrived since the last tick, and
the sprung/unsprung peaks (:func:`analysis.spectra.natural_frequency_peaks`) at most once a
second.
"""

from __future__ import annotations

import time
from dataclasses import dataclass
from pathlib import Path
from typing import Callable

import numpy as np
from textual.message import Message

from tuktuk_tui.errors import InputError
from tuktuk_tui.widgets.comfort_gauge import ComfortReading
from tuktuk_tui.widgets.link_health import LinkReading
from tuktuk_tui.widgets.recording_status import RecordingReading

__all__ = ["LiveFeed", "LiveView", "SpectrumView", "BUFFER_S", "SPECTRUM_S"]

#: Seconds kept in the ring buffer (the traces show ``window_s`` of it, the spectrum more).
BUFFER_S = 30.0
#: Seconds of data per live spectrum and how often it is recomputed.
SPECTRUM_S = 20.0
SPECTRUM_EVERY_S = 1.0
_DEFAULT_FS = 250.0


@dataclass(frozen=True)
class SpectrumView:
    """A live spectrum: PSD of seat z and differential z, and the two peaks (Hz)."""

    frequency_hz: np.ndarray
    seat: np.ndarray
    diff: np.ndarray
    sprung_hz: float | None
    unsprung_hz: float | None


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


class LiveFeed:
    """One connection: acquisition + (optional) recording session + live evaluation."""

    class LinkChanged(Message):
        """The link opened, was lost, reconnected or went silent (posted from the reader)."""

        def __init__(self, state: str, detail: str = "") -> None:
            super().__init__()
            self.state = state
            self.detail = detail

    class RecordingStopped(Message):
        """Recording stopped by itself (disk full, write error); the live view goes on."""

        def __init__(self, reason: str) -> None:
            super().__init__()
            self.reason = reason

    def __init__(self, port: str, *, baud: int = 115200, target=None,
                 recordings_dir: Path = Path("recordings"), vehicle: str = "tuktuk",
                 window_s: float = 10.0, disk_free: Callable[[Path], int] | None = None,
                 acquisition=None, ring=None, session_name: str = "field") -> None:
        from tuktuk_tui.ringbuffer import RingBuffer

        self.port = port
        self.baud = baud
        self.target = target
        self.recordings_dir = Path(recordings_dir)
        self.vehicle = vehicle
        self.window_s = window_s
        self.disk_free = disk_free
        self.session_name = session_name
        self.ring = ring if ring is not None else RingBuffer(BUFFER_S, 1000.0)
        self.acquisition = acquisition
        self.session = None
        self.link_state = "connecting"
        self.link_detail = ""
        self.stopped_reason = ""
        self._evaluator = None
        self._fs = _DEFAULT_FS
        self._consumed = 0
        self._comfort = ComfortReading(None, None, "", (), 0)
        self._spectrum: SpectrumView | None = None
        self._spectrum_at = -1e9
        self._free_at = -1e9
        self._free: int | None = None

    # -- lifecycle ---------------------------------------------------------------------------
    def start(self) -> None:
        """Open the port in the producer thread (errors arrive as events, not exceptions)."""
        if self.acquisition is None:
            from tuktuk_tui.acquisition import Acquisition

            self.acquisition = Acquisition(self.port, baud=self.baud, ring=self.ring,
                                           on_event=self._on_event)
        self.acquisition.start()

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

    def _on_event(self, kind: str, **info) -> None:
        """Acquisition callback (runs in the reader thread): only cheap work and post_message."""
        detail = str(info.get("detail", info.get("message", "")))
        if kind in ("opened", "reconnected"):
            self.link_state, self.link_detail = "streaming", detail
            self._post(self.LinkChanged("streaming", detail))
        elif kind in ("lost", "closed_error"):
            self.link_state, self.link_detail = "reconnecting", detail
            self._post(self.LinkChanged("reconnecting", detail))
        elif kind == "silent":
            self.link_state, self.link_detail = "silent", detail
            self._post(self.LinkChanged("silent", detail))
        elif kind in ("disk_full", "write_error", "recording_stopped"):
            self.stopped_reason = detail or "disk full"
            self._post(self.RecordingStopped(self.stopped_reason))

    # -- time and laps -------------------------------------------------------------------------
    def latest_t(self) -> float:
        """Device time (s) of the newest sample; InputError before the first one."""
        t = self.ring.latest_t()
        if t is None:
            raise InputError("no data from the sensor yet; wait for the link (see link panel)")
        return t

    def laps(self) -> list[dict]:
        """The session's laps (empty when not recording)."""
        return self.session.laps if self.session is not None else []

    def open_lap(self) -> dict | None:
        """The lap in progress."""
        return self.session.open_lap() if self.session is not None else None

    def start_lap(self, speed_kmh: float, run: int, distance_m: float) -> int:
        """Start a lap now (recording starts first if needed); a_w restarts."""
        t = self.latest_t()
        if self.session is None:
            self.start_recording()
        lap_id = self.session.start_lap(speed_kmh, run, t, distance_m=distance_m)
        if self._evaluator is not None:
            self._evaluator.reset()
        self._lap_started = True
        return lap_id

    def end_lap(self) -> dict:
        """End the lap now."""
        if self.session is None:
            raise InputError("no lap is running")
        return self.session.end_lap(max(self.latest_t(), float(self.open_lap()["t_start"])))

    def mark_segment(self, name: str) -> None:
        """The open lap enters ``name`` now (saved at once by the session)."""
        self.session.mark_segment(name, self.latest_t())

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
        from tuktuk_tui.session import Session

        free = self._disk_free()
        if free is not None and free < 1 << 20:
            raise InputError(f"less than 1 MB free under {self.recordings_dir}; free space first")
        self.session = Session.create(self.recordings_dir, self.session_name,
                                      vehicle=self.vehicle, port=self.port)
        self.stopped_reason = ""
        self.acquisition.start_recording(self.session)
        return self.session.path.name

    def stop_recording(self) -> None:
        """Stop writing and close the session."""
        session, self.session = self.session, None
        if session is None:
            return
        if self.acquisition is not None:
            self.acquisition.stop_recording()
        session.close()

    def _disk_free(self) -> int | None:
        if self.disk_free is None:
            return None
        now = time.monotonic()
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
        block = self.ring.snapshot()
        self._update_comfort(block)
        if spectrum:
            self._update_spectrum(block)
        window = block.t >= (block.t[-1] - self.window_s) if len(block) else slice(0, 0)
        return LiveView(block.t[window], block.seat[window], block.diff[window],
                        self._spectrum, self._comfort, self._link_reading(),
                        self._recording_reading())

    def _update_comfort(self, block) -> None:
        from analysis.iso2631 import COMFORT_BANDS, LiveEvaluator, comfort_reaction

        total = self.ring.total
        new = min(total - self._consumed, len(block))
        self._consumed = total
        if new <= 0:
            return
        if self._evaluator is None:
            self._fs = self._rate()
            self._evaluator = LiveEvaluator(self._fs)
        state = self._evaluator.update(block.seat[-new:, 2])
        in_lap = self.open_lap() is not None
        value = state.weighted_rms if in_lap else state.running_rms
        reaction = comfort_reaction(value)
        names = [band[0] for band in COMFORT_BANDS]
        self._comfort = ComfortReading(
            state.running_rms, state.weighted_rms if in_lap else None, reaction.label,
            reaction.bands, names.index(reaction.label) if reaction.label in names else 0)

    def _update_spectrum(self, block) -> None:
        from analysis.spectra import natural_frequency_peaks

        now = time.monotonic()
        if now - self._spectrum_at < SPECTRUM_EVERY_S:
            return
        keep = block.t >= block.t[-1] - SPECTRUM_S if len(block) else None
        if keep is None or keep.sum() < 4 * self._fs:
            return
        self._spectrum_at = now
        fs = self._rate()
        seat = natural_frequency_peaks(block.seat[keep, 2], fs, resolution_hz=0.25)
        diff = natural_frequency_peaks(block.diff[keep, 2], fs, resolution_hz=0.25)
        self._spectrum = SpectrumView(
            seat.spectrum.frequency_hz, seat.spectrum.psd, diff.spectrum.psd,
            seat.sprung.frequency_hz if seat.sprung else None,
            diff.unsprung.frequency_hz if diff.unsprung else None)

    def _rate(self) -> float:
        stats = self._stats()
        rate = stats.get("rate_hz") or stats.get("config_rate_hz")
        return float(rate) if rate else _DEFAULT_FS

    def _stats(self) -> dict:
        if self.acquisition is None:
            return {}
        stats = self.acquisition.stats()
        return stats if isinstance(stats, dict) else dict(vars(stats))

    def _link_reading(self) -> LinkReading:
        s = self._stats()
        frames = float(s.get("frames", 0) or 0)
        lost = float(s.get("lost_frames", 0) or 0)
        return LinkReading(
            state=str(s.get("state", self.link_state)),
            frames_per_s=float(s.get("frames_per_s", 0.0) or 0.0),
            lost_percent=100.0 * lost / (frames + lost) if frames + lost else 0.0,
            crc_errors=int(s.get("crc_errors", 0) or 0),
            reconnects=int(s.get("reconnects", 0) or 0),
            silence_s=float(s.get("silence_s", 0.0) or 0.0),
            port=self.port, detail=self.link_detail)

    def _recording_reading(self) -> RecordingReading:
        return RecordingReading(self.session is not None,
                                self.session.path.name if self.session is not None else "",
                                self._disk_free(), self.stopped_reason)
