"""The decoder's output: blocks of samples in m/s², the gaps between them, the counters.

Examples
--------
>>> block = SampleBlock.empty()
>>> len(block), block.seat.shape
(0, (0, 3))
"""

from __future__ import annotations

from dataclasses import dataclass, field, fields
from typing import Iterable

import numpy as np

from tuktuk_tui.device.protocol import (FLAG_DIFF_FIFO_OVERFLOW, FLAG_DIFF_OK, FLAG_DUPLICATE,
                                        FLAG_I2C_TIMEOUT, FLAG_SATURATED,
                                        FLAG_SEAT_FIFO_OVERFLOW, FLAG_SEAT_OK)

__all__ = ["SeqGap", "SampleBlock", "DecoderStats"]


@dataclass(frozen=True)
class SeqGap:
    """Frames missing between two received samples (found from the sequence numbers)."""

    seq_before: int
    seq_after: int
    t_before: float
    t_after: float
    #: The device restarted between the two samples (seq and micros reset): the number of
    #: frames lost is unknown (0 here) and ``t_after - t_before`` is the host clock's
    #: estimate of the outage (:meth:`FrameDecoder.note_outage`), or one sample period.
    restart: bool = False
    #: Frames the sequence numbers alone claim were lost, where that is more than the device
    #: time across the gap allows (a counter that stepped back or was reset without its
    #: clock): ``seq_after`` then follows the clock (:func:`analysis.frame_loss.cap_lost_frames`)
    #: and :attr:`lost_frames` is the clock's figure. ``None`` where the two agree.
    claimed: int | None = None

    @property
    def lost_frames(self) -> int:
        """Number of samples the device counted but the host never received."""
        return self.seq_after - self.seq_before - 1

    @property
    def capped(self) -> bool:
        """Whether the counter claimed more lost frames than the device time allows."""
        return self.claimed is not None


@dataclass(frozen=True)
class SampleBlock:
    """Decoded samples in arrival order.

    Attributes
    ----------
    seq : (n,) int64
        Unwrapped sequence numbers.
    t : (n,) float64
        Device time in seconds (unwrapped ``micros()`` / 1e6).
    seat, diff : (n, 3) float64
        Seat (sprung) and differential (unsprung) acceleration x, y, z in m/s²; z up reads
        +1 g at rest.
    flags : (n,) uint8
        Frame flags (protocol.FLAG_*).
    counts : (n, 6) int16
        The raw counts (seat xyz, diff xyz) as sent.
    texts : tuple of str
        Text frames received in this chunk.
    gaps : tuple of SeqGap
        Sequence gaps inside this chunk or at its start (against the previous chunk).
    """

    seq: np.ndarray
    t: np.ndarray
    seat: np.ndarray
    diff: np.ndarray
    flags: np.ndarray
    counts: np.ndarray = field(default_factory=lambda: np.zeros((0, 6), np.int16))
    texts: tuple[str, ...] = ()
    gaps: tuple[SeqGap, ...] = ()

    def __len__(self) -> int:
        return int(self.seq.shape[0])

    @property
    def lost_frames(self) -> int:
        """Frames lost inside this block (sum over its gaps)."""
        return sum(g.lost_frames for g in self.gaps)

    @classmethod
    def _trusted(cls, seq, t, seat, diff, flags, counts, texts, gaps) -> "SampleBlock":
        """A block from arrays the decoder built, all fields given, in field order.

        Skips the frozen dataclass ``__init__`` (one ``object.__setattr__`` per field, about
        1.5 µs, 8 % of a 230-byte live feed on the small path); the result is the same object
        (tests/acquisition/test_decoder_small_path.py compares ``vars()`` of both).
        """
        block = object.__new__(cls)
        block.__dict__.update(seq=seq, t=t, seat=seat, diff=diff, flags=flags, counts=counts,
                              texts=texts, gaps=gaps)
        return block

    @classmethod
    def empty(cls) -> "SampleBlock":
        """A block with no samples."""
        return cls(
            np.zeros(0, np.int64), np.zeros(0), np.zeros((0, 3)), np.zeros((0, 3)),
            np.zeros(0, np.uint8),
        )

    @classmethod
    def concat(cls, blocks: Iterable["SampleBlock"]) -> "SampleBlock":
        """Join blocks in order (texts and gaps concatenated too)."""
        blocks = list(blocks)
        if not blocks:
            return cls.empty()
        return cls(
            np.concatenate([b.seq for b in blocks]),
            np.concatenate([b.t for b in blocks]),
            np.concatenate([b.seat for b in blocks]),
            np.concatenate([b.diff for b in blocks]),
            np.concatenate([b.flags for b in blocks]),
            np.concatenate([b.counts for b in blocks]),
            tuple(t for b in blocks for t in b.texts),
            tuple(g for b in blocks for g in b.gaps),
        )


@dataclass
class DecoderStats:
    """Link statistics, cumulative since the decoder was created.

    ``resyncs`` counts the damaged segments after which the decoder re-locked on the next
    delimiter; each is also counted by its cause (``crc_errors``, ``length_errors`` for a
    wrong length or COBS structure, ``unknown_type``).
    """

    bytes_in: int = 0
    frames: int = 0
    config_frames: int = 0
    text_frames: int = 0
    crc_errors: int = 0
    length_errors: int = 0
    unknown_type: int = 0
    resyncs: int = 0
    bytes_discarded: int = 0
    lost_frames: int = 0
    #: Places where the sequence numbers claimed more lost frames than the device time
    #: allows, and the frames claimed beyond it there (not in ``lost_frames``).
    seq_jumps_capped: int = 0
    lost_frames_over_clock: int = 0
    duplicates: int = 0
    restarts: int = 0
    tx_dropped_total: int = 0
    assumed_range_frames: int = 0
    #: Frames whose flags say a sensor did not answer (bit0/bit1 clear).
    seat_missing: int = 0
    diff_missing: int = 0
    #: Frames flagged with a FIFO overflow (either sensor) or an I2C timeout.
    fifo_overflows: int = 0
    i2c_timeouts: int = 0
    #: Sensor frames; frames flagged as repeating a sensor's previous sample, or clipped.
    sensor_frames: int = 0
    duplicate_samples: int = 0
    saturated_samples: int = 0

    def count_flags(self, flags: np.ndarray) -> None:
        """Count the sensor flags of decoded samples (missing sensor, FIFO overflow, I2C,
        a repeated sample, a clipped one)."""
        ok = FLAG_SEAT_OK | FLAG_DIFF_OK
        if flags.tobytes().count(ok) == flags.shape[0]:
            return  # the healthy case: every sample has both sensors and no fault bit
        self.seat_missing += int(np.count_nonzero((flags & FLAG_SEAT_OK) == 0))
        self.diff_missing += int(np.count_nonzero((flags & FLAG_DIFF_OK) == 0))
        self.fifo_overflows += int(np.count_nonzero(
            flags & (FLAG_SEAT_FIFO_OVERFLOW | FLAG_DIFF_FIFO_OVERFLOW)))
        self.i2c_timeouts += int(np.count_nonzero(flags & FLAG_I2C_TIMEOUT))
        self.duplicate_samples += int(np.count_nonzero(flags & FLAG_DUPLICATE))
        self.saturated_samples += int(np.count_nonzero(flags & FLAG_SATURATED))

    def as_dict(self) -> dict[str, int]:
        """Plain-dict copy (a snapshot, safe to hand to another thread)."""
        return {f.name: int(getattr(self, f.name)) for f in fields(self)}
