"""What the acquisition reports: typed events, the link's state and a statistics snapshot.

The producer thread (:class:`tuktuk_tui.acquire.reader.Acquisition`) reports only rare state
changes, never one per sample: each is one frozen dataclass below, named in the past tense
for what happened. Receivers dispatch on the class (``isinstance`` or ``match``), never on a
string. Every event has :attr:`AcquisitionEvent.detail`, one line for people (the text the
``record`` command prints after the event's :attr:`~AcquisitionEvent.label`).

Examples
--------
>>> event = GapRecorded(t_start=70.5, t_end=74.0, lost_frames=855, reason="frames missing")
>>> event.label, event.short
('gap', '70.5–74.0 s (3.5 s): 855 frames missing')
>>> LinkState.STREAMING == "streaming"
True
"""

from __future__ import annotations

import time
from dataclasses import asdict, dataclass, field
from enum import Enum
from typing import ClassVar

__all__ = [
    "LinkState", "AcquisitionStats", "AcquisitionEvent", "LinkOpened", "LinkReconnected",
    "OpenFailed", "LinkLost", "GapRecorded", "LostFramesCapped", "StatsUpdated", "FormatDetected", "ConfigReceived",
    "SensorWarned", "TextReceived", "RecordingFailed", "DiskFull", "ReaderFailed", "Stopped",
]


class LinkState(str, Enum):
    """Where the link stands; a ``str`` so that manifests and JSON carry its plain value."""

    def __str__(self) -> str:
        return self.value

    def __format__(self, spec: str) -> str:
        return format(self.value, spec)

    IDLE = "idle"
    OPENING = "opening"
    STREAMING = "streaming"
    RECONNECTING = "reconnecting"
    STOPPED = "stopped"


@dataclass(frozen=True)
class AcquisitionStats:
    """One snapshot of the acquisition's figures (about once a second, and on request).

    The decoder's counters (``frames``, ``lost_frames``, ``crc_errors`` ...) are in
    ``decoder``, keyed as :meth:`tuktuk_tui.device.decoder.DecoderStats.as_dict` names them;
    :meth:`as_dict` flattens them beside the acquisition's own for the manifest.
    """

    state: LinkState
    port: str
    format: str | None
    bytes_per_s: float
    frames_per_s: float
    reconnects: int
    losses: int
    gaps: int
    recording: bool
    latest_t: float | None
    decoder: dict = field(default_factory=dict)
    device: dict | None = None

    @property
    def frames(self) -> int:
        """Sample frames decoded so far."""
        return int(self.decoder.get("frames", 0) or 0)

    @property
    def lost_frames(self) -> int:
        """Frames the sequence numbers say were lost."""
        return int(self.decoder.get("lost_frames", 0) or 0)

    @property
    def crc_errors(self) -> int:
        """Frames refused for a wrong CRC."""
        return int(self.decoder.get("crc_errors", 0) or 0)

    @property
    def rate_hz(self) -> float | None:
        """The device's sample rate from its config frame (or the text decoder's guess)."""
        rate = (self.device or {}).get("rate_hz") or self.decoder.get("rate_hz")
        return float(rate) if rate else None

    def as_dict(self) -> dict:
        """Plain dict for the manifest and JSON: decoder counters, then the acquisition's."""
        out = dict(self.decoder)
        own = asdict(self)
        del own["decoder"]
        if own["device"] is None:
            del own["device"]
        own["state"] = str(self.state)
        out.update(own)
        return out


@dataclass(frozen=True, kw_only=True)
class AcquisitionEvent:
    """Base of every acquisition event: when it happened on the host clock."""

    label: ClassVar[str] = "event"
    """A short word for the event in ``record``'s output (``lost: ...``)."""
    host_time: float = field(default_factory=time.time)

    @property
    def detail(self) -> str:
        """One line about the event for people."""
        return ""


@dataclass(frozen=True)
class LinkOpened(AcquisitionEvent):
    """The port opened for the first time."""

    label: ClassVar[str] = "opened"
    url: str

    @property
    def detail(self) -> str:
        """The port's URL."""
        return self.url


@dataclass(frozen=True)
class LinkReconnected(AcquisitionEvent):
    """The port opened again after a loss (this says nothing yet of samples flowing)."""

    label: ClassVar[str] = "reconnected"
    url: str

    @property
    def detail(self) -> str:
        """The port's URL."""
        return self.url


@dataclass(frozen=True)
class OpenFailed(AcquisitionEvent):
    """The port could not be opened (reported once per run of failures)."""

    label: ClassVar[str] = "open failed"
    reason: str

    @property
    def detail(self) -> str:
        """Why the port did not open."""
        return self.reason


@dataclass(frozen=True)
class LinkLost(AcquisitionEvent):
    """The link failed or went silent; the reader reopens it with back-off."""

    label: ClassVar[str] = "lost"
    reason: str
    last_t: float | None = None

    @property
    def detail(self) -> str:
        """The port's error or the silence."""
        return self.reason


@dataclass(frozen=True)
class GapRecorded(AcquisitionEvent):
    """A stretch without samples was written to the gap list (device times, seconds)."""

    label: ClassVar[str] = "gap"
    t_start: float
    t_end: float
    lost_frames: int
    reason: str

    @property
    def link_dropped(self) -> bool:
        """Whether the link itself was lost (not only frames on a live link)."""
        return self.reason.startswith("link lost")

    @property
    def device_restarted(self) -> bool:
        """Whether the device restarted meanwhile (its count of lost frames is unknown)."""
        return "device restarted" in self.reason

    @property
    def detail(self) -> str:
        """The gap with its full reason (the port's error text)."""
        return (f"{self.lost_frames} frames lost between {self.t_start:.3f} s and "
                f"{self.t_end:.3f} s ({self.reason})")

    @property
    def short(self) -> str:
        """The gap in few words, for one message line of 80 columns after "link gap "."""
        if self.device_restarted:
            what = "device restarted, frames lost unknown"
        elif self.link_dropped:
            what = f"{self.lost_frames} frames lost, link dropped"
        else:
            what = f"{self.lost_frames} frames missing"
        return (f"{self.t_start:.1f}–{self.t_end:.1f} s ({self.t_end - self.t_start:.1f} s): "
                f"{what}")

    def as_dict(self) -> dict:
        """The manifest's gap entry."""
        return {"t_start": self.t_start, "t_end": self.t_end, "lost_frames": self.lost_frames,
                "reason": self.reason}


@dataclass(frozen=True)
class LostFramesCapped(AcquisitionEvent):
    """The sequence numbers claimed more lost frames than the device time allows (a counter
    that stepped back, or was reset without its clock): the clock's figure was counted.

    One event per place; device times in seconds.
    """

    label: ClassVar[str] = "lost_frames_capped"
    t_before: float
    t_after: float
    claimed: int
    counted: int

    @property
    def detail(self) -> str:
        """Both counts and the device time between them."""
        ms = 1e3 * (self.t_after - self.t_before)
        return (f"the sequence numbers claim {self.claimed} frames lost between "
                f"{self.t_before:.3f} s and {self.t_after:.3f} s, where {ms:.0f} ms of device "
                f"time allow {self.counted}: {self.counted} counted (the counter stepped back "
                "or was reset)")

    @property
    def short(self) -> str:
        """The warning in few words, for one message line of 80 columns."""
        return (f"lost frames capped at {self.t_before:.1f} s: seq claims {self.claimed}, "
                f"device time allows {self.counted}")


@dataclass(frozen=True)
class StatsUpdated(AcquisitionEvent):
    """The once-a-second statistics snapshot."""

    label: ClassVar[str] = "stats"
    stats: AcquisitionStats


@dataclass(frozen=True)
class FormatDetected(AcquisitionEvent):
    """The decoder recognised the stream's format (binary frames or a text format)."""

    label: ClassVar[str] = "format"
    format: str | None

    @property
    def detail(self) -> str:
        """The format's name."""
        return self.format


@dataclass(frozen=True)
class ConfigReceived(AcquisitionEvent):
    """A config frame with a new rate or range (``config`` is a device-config dict)."""

    label: ClassVar[str] = "config"
    rate_hz: float
    range_g: int
    firmware: str
    config: dict = field(default_factory=dict)

    @property
    def detail(self) -> str:
        """Rate, range and firmware version."""
        return f"{self.rate_hz} Hz ±{self.range_g} g fw {self.firmware}"


@dataclass(frozen=True)
class SensorWarned(AcquisitionEvent):
    """A sensor answered unexpectedly (a clone's WHO_AM_I); its data is kept."""

    label: ClassVar[str] = "sensor_warning"
    message: str

    @property
    def detail(self) -> str:
        """The warning."""
        return self.message


@dataclass(frozen=True)
class TextReceived(AcquisitionEvent):
    """A text frame from the device (its hello, an error message); device text is data."""

    label: ClassVar[str] = "text"
    text: str

    @property
    def detail(self) -> str:
        """The device's text as received (escape it before showing it)."""
        return self.text


@dataclass(frozen=True)
class RecordingFailed(AcquisitionEvent):
    """Writing the recording failed; the reader closed the session, the live view goes on."""

    label: ClassVar[str] = "record_error"
    reason: str
    session_path: str = ""
    close_error: str = ""

    @property
    def detail(self) -> str:
        """What failed."""
        return self.reason


@dataclass(frozen=True)
class DiskFull(RecordingFailed):
    """The recording stopped because the disk is full."""

    label: ClassVar[str] = "disk_full"


@dataclass(frozen=True)
class ReaderFailed(AcquisitionEvent):
    """The reader thread itself failed (a bug): it says so, then stops."""

    label: ClassVar[str] = "error"
    error: str

    @property
    def detail(self) -> str:
        """The error."""
        return self.error


@dataclass(frozen=True)
class Stopped(AcquisitionEvent):
    """The reader thread ended (``error`` says why when it was not asked to)."""

    label: ClassVar[str] = "stopped"
    error: str = ""

    @property
    def detail(self) -> str:
        """Why, when not asked to stop."""
        return self.error
