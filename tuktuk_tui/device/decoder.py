"""Streaming decoder: serial bytes in, validated sample frames out as numpy arrays in m/s².

:class:`FrameDecoder` accepts the byte stream in any chunking (one byte, a Bluetooth burst,
megabytes of a raw log) and returns a :class:`SampleBlock` per call. Large feeds are
vectorised: delimiter positions with numpy, a vectorised COBS decode of the fixed 23-byte
encoding of sample/config frames, and a table CRC evaluated column by column over all frames
at once (acquisition.md, "A wire format that fits"). Text frames and damaged segments, which
are rare, go through the scalar path. Small feeds (a live HC-05 burst is ~230 bytes every
~20 ms), where numpy's per-call overhead would dominate, take a small path built on C-level
bytes primitives (``split``, ``translate``, ``binascii.crc_hqx``) when the burst is healthy,
and the vectorised path otherwise; both give identical results (issue 3, "Decoder").

Robustness (issue 3, "Decoder"): after garbage the decoder re-locks on the next 0x00
delimiter, so at most the frame that the garbage touched is lost; a segment whose length,
COBS structure or CRC is wrong is rejected and counted; sequence gaps are counted as lost
frames and reported as :class:`SeqGap`; the u16 sequence number and u32 ``micros()`` are
unwrapped (and a long silence is disambiguated with the elapsed device time).

Examples
--------
>>> from tuktuk_tui.device.protocol import encode_config_frame, encode_sample_frame
>>> stream = encode_config_frame(0, 0) + encode_sample_frame(0, 4000, (0, 0, 16384), (0, 0, 16384))
>>> dec = FrameDecoder()
>>> block = dec.feed(stream[:10])
>>> block = dec.feed(stream[10:])
>>> len(block), round(float(block.seat[0, 2]), 5), float(block.t[0])
(1, 9.80665, 0.004)
"""

from __future__ import annotations

import binascii
import operator
from dataclasses import dataclass, field, fields, replace
from itertools import accumulate, repeat
from typing import Iterable

import numpy as np
from numpy.lib.stride_tricks import sliding_window_view

from tuktuk_tui.device.protocol import (
    ENCODED_LEN,
    FLAG_DIFF_FIFO_OVERFLOW,
    FLAG_DIFF_OK,
    FLAG_DUPLICATE,
    FLAG_I2C_TIMEOUT,
    FLAG_SATURATED,
    FLAG_SEAT_FIFO_OVERFLOW,
    FLAG_SEAT_OK,
    FRAME_CONFIG,
    FRAME_LEN,
    FRAME_SAMPLE,
    FRAME_SENSOR,
    FRAME_TEXT,
    G0,
    PAYLOAD_LEN,
    SAMPLE_DTYPE,
    TEXT_MAX,
    DeviceConfig,
    cobs_decode,
    crc16_mcrf4xx,
    crc16_rows,
    parse_config_payload,
)
from tuktuk_tui.device.sensor_frame import SensorConfig, parse_sensor_payload

__all__ = ["SampleBlock", "SeqGap", "DecoderStats", "FrameDecoder", "decode_bytes",
           "RESTART_REASON"]

#: Reason of a manifest gap where the device restarted; :meth:`Session.redecode` replays
#: these outages (in order) so a re-decoded log gets the same time axis as the live one.
RESTART_REASON = ("device restarted (seq and micros reset): lost frames unknown, "
                  "outage measured by the host clock")

#: A text frame on the wire: type + 1..64 bytes + CRC, COBS adds one byte.
_TEXT_MIN_ENCODED = 1 + 1 + 2 + 1
_TEXT_MAX_ENCODED = 1 + TEXT_MAX + 2 + 1
#: No valid frame is longer than this; a longer run without a delimiter is garbage.
_MAX_PENDING = 1024
_DEFAULT_RATE_HZ = 250
_DEFAULT_RANGE_G = 2
#: Feeds up to this many bytes (pending tail included) take the scalar small path: below it
#: numpy's per-call overhead (~100 µs a feed) costs more than a Python loop over the frames.
#: Measured crossover (2-core CI box, 230 B .. 8 kB feeds of the bench stream): about 5-6 kB.
_SMALL_MAX = 5120


def _reverse_bits(byte: int) -> int:
    return int(f"{byte:08b}"[::-1], 2)


#: Byte bit-reversal table for ``bytes.translate``. CRC-16/MCRF4XX is the reflected form of
#: the CCITT polynomial with init 0xFFFF and no final xor, so over bit-reversed bytes it is
#: ``binascii.crc_hqx`` (CCITT, not reflected) with its result bit-reversed. Reversal maps
#: 0x00 to 0x00, so a valid frame's register after payload + CRC is 0 in both forms.
_BIT_REVERSED = bytes(_reverse_bits(b) for b in range(256))


def _crc_hqx_preimage(byte: int, target: int) -> int:
    """The register ``r`` with ``crc_hqx(bytes([byte]), r) == target``.

    One CRC step with a fixed byte is a bijection of the register: the low byte of the result
    is the low byte of the table entry ``T[x]`` (``x`` = high byte of ``r`` xor ``byte``), and
    the high byte is the low byte of ``r`` xor the high byte of ``T[x]``.
    """
    for x in range(256):
        entry = binascii.crc_hqx(bytes([x]), 0)  # T[x]
        if entry & 0xFF == target & 0xFF:
            r = ((x ^ byte) << 8) | ((target >> 8) ^ (entry >> 8))
            if binascii.crc_hqx(bytes([byte]), r) == target:
                return r
    raise AssertionError("a CRC step is a bijection")  # pragma: no cover


#: A sample frame with no zero byte encodes as ``0x17`` + the 22 frame bytes. Starting
#: ``crc_hqx`` from this register, the (reversed) 0x17 code byte brings it to 0xFFFF, the
#: MCRF4XX init: the CRC of the whole encoded segment, without slicing the code byte off,
#: is 0 exactly when the frame's CRC is right.
_CRC_INIT_AFTER_CODE = _crc_hqx_preimage(_BIT_REVERSED[ENCODED_LEN], 0xFFFF)

#: The sample payload inside a 23-byte segment whose code byte is 0x17 (or was set to it):
#: one ``np.frombuffer`` over the joined segments parses them all.
_ENCODED_SAMPLE_DTYPE = np.dtype({
    "names": list(SAMPLE_DTYPE.names),
    "formats": [SAMPLE_DTYPE.fields[n][0] for n in SAMPLE_DTYPE.names],
    "offsets": [SAMPLE_DTYPE.fields[n][1] + 1 for n in SAMPLE_DTYPE.names],
    "itemsize": ENCODED_LEN,
})
#: The code byte of a zero-free sample frame and the sample type byte, bit-reversed.
_REV_CODE_NO_ZERO = _BIT_REVERSED[ENCODED_LEN]
_REV_FRAME_SAMPLE = _BIT_REVERSED[FRAME_SAMPLE]
_REV_FRAME_CONFIG = _BIT_REVERSED[FRAME_CONFIG]
#: The rows of a burst in the joined bytes, for a C-level ``map`` over them.
_ROW_SLICES = tuple(slice(k * ENCODED_LEN, (k + 1) * ENCODED_LEN)
                    for k in range(_SMALL_MAX // ENCODED_LEN + 1))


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

    @property
    def lost_frames(self) -> int:
        """Number of samples the device counted but the host never received."""
        return self.seq_after - self.seq_before - 1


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

    def as_dict(self) -> dict[str, int]:
        """Plain-dict copy (a snapshot, safe to hand to another thread)."""
        return {f.name: int(getattr(self, f.name)) for f in fields(self)}


class FrameDecoder:
    """Incremental decoder of the tuktuk binary protocol.

    Parameters
    ----------
    range_g : int
        Full-scale range used to scale counts until a config frame announces the real one.
    rate_hz : float
        Nominal sample rate used to disambiguate very long gaps until a config frame arrives.

    Notes
    -----
    Not thread-safe: one producer (the acquisition thread) feeds it. ``stats`` and
    ``config`` may be read from other threads as snapshots (``stats.as_dict()``).
    """

    def __init__(self, range_g: int = _DEFAULT_RANGE_G, rate_hz: float = _DEFAULT_RATE_HZ,
                 wait_for_config: bool = False, max_wait_s: float = 2.5,
                 restart_outages_s: tuple[float, ...] | list[float] = ()):
        self.stats = DecoderStats()
        # A restarted device resets seq and micros: its time axis cannot say how long it was
        # away. The host's estimate (note_outage, or, re-decoding a log, the outages recorded
        # in the manifest, in order) keeps that stretch a gap in time instead of a splice
        # (DESIGN.md "Time": gaps never papered over).
        self._outage_s = 0.0
        self._restart_outages = [float(s) for s in restart_outages_s]
        # Joining a stream between two config frames (every 2 s), the range is unknown:
        # with ``wait_for_config`` samples are held until the first config frame scales them,
        # or for at most ``max_wait_s`` of device time (then the assumed ``range_g`` is used,
        # counted in ``stats.assumed_range_frames``). ``flush()`` releases them at the end.
        self._waiting = bool(wait_for_config)
        self._max_wait_us = int(max_wait_s * 1e6)
        self._held: list[np.ndarray] = []
        #: Latest config frame (``None`` until one arrives).
        self.config: DeviceConfig | None = None
        self._range_g = int(range_g)
        self._rate_hz = float(rate_hz)
        # The differential's own range from its sensor frame (None: the config frame's).
        # Compiled into the firmware, so it holds for the whole stream it arrives in.
        self._diff_range_g: int | None = None
        self._sensors: dict[int, "SensorConfig"] = {}
        self._pending = b""
        self._synced = False
        self._last_seq16: int | None = None
        self._last_t32 = 0
        self._last_seq = 0
        self._last_t_us = 0
        # Per instance so a test can force the vectorised path (0) and compare the two.
        self._small_max = _SMALL_MAX

    @property
    def range_g(self) -> int:
        """Full-scale range currently used for scaling."""
        return self._range_g

    def note_outage(self, seconds: float) -> None:
        """Tell the decoder the link was down for about ``seconds`` (host clock).

        Used only if the next sample shows that the device restarted meanwhile (seq and
        micros reset): the device time then advances by this estimate instead of one sample
        period, so the outage stays visible as a gap. Forgotten at the next sample.
        """
        self._outage_s = max(0.0, float(seconds))

    def feed(self, data: bytes | bytearray | memoryview) -> SampleBlock:
        """Decode the next piece of the stream; return the samples it completed."""
        data = bytes(data)
        self.stats.bytes_in += len(data)
        if not data:
            return SampleBlock.empty()
        if 0 not in data:
            self._pending += data
            self._trim_pending()
            return SampleBlock.empty()
        buf = self._pending + data
        if len(buf) <= self._small_max:
            block = self._feed_small(buf)
            if block is not None:
                return block
        arr = np.frombuffer(buf, dtype=np.uint8)
        zeros = np.flatnonzero(arr == 0)
        self._pending = buf[int(zeros[-1]) + 1 :]
        starts = np.empty_like(zeros)
        starts[0] = 0
        starts[1:] = zeros[:-1] + 1
        lengths = zeros - starts
        first_unsynced = not self._synced
        self._synced = True
        return self._decode_segments(arr, buf, starts, lengths, first_unsynced)

    def flush(self) -> SampleBlock:
        """Release samples held while waiting for a config frame (end of a file or stream)."""
        self._waiting = False
        if not self._held:
            return SampleBlock.empty()
        rec = np.concatenate(self._held)
        self._held = []
        self.stats.assumed_range_frames += len(rec)
        n = len(rec)
        return self._samples(rec, np.full(n, float(self._range_g)), np.full(n, self._rate_hz))

    def _trim_pending(self) -> None:
        if len(self._pending) > _MAX_PENDING:
            # Keep a tail longer than any frame, so the segment still fails the length test.
            cut = len(self._pending) - (_TEXT_MAX_ENCODED + 1)
            self.stats.bytes_discarded += cut
            self._pending = self._pending[cut:]

    # -- the small path ---------------------------------------------------------------------
    def _feed_small(self, buf: bytes) -> SampleBlock | None:
        """Decode a small buffer (a live Bluetooth burst) with C-level bytes primitives.

        Only the healthy steady state is decoded here: every delimited segment is a valid
        sample or config frame, the decoder is synced and holds no samples, and no sample is
        a duplicate or a restart. Anything else returns ``None`` *before any state changed*
        and the caller runs the vectorised path on the same buffer (a text frame, a damaged
        burst: rare), so there both paths agree by construction. The arithmetic
        repeats :meth:`_samples` operation for operation (the same float64 steps, the same
        round-half-even), so the healthy case agrees too; tests/acquisition/
        test_decoder_small_path.py checks the two paths against each other on random
        damaged streams cut at random.

        Everything is checked on the bit-reversed stream: CRC-16/MCRF4XX is ``crc_hqx``
        there (see ``_BIT_REVERSED``), 0x00 stays 0x00 so the delimiters and COBS zeros are
        at the same places, and one ``translate`` of the accepted rows gives the payloads
        back. Per-frame work is done by ``map``, ``count`` and extended slices where it can
        be, so the Python loop runs only over the frames that contain a zero byte.
        """
        if not self._synced or self._waiting or self._last_seq16 is None or not self._rate_hz:
            return None  # (rate 0 from the caller: numpy's 1e6 / 0 = inf, not an exception)
        rev = _BIT_REVERSED
        segments = buf.translate(rev).split(b"\x00")
        segments.pop()  # the tail after the last delimiter (kept below, not reversed)
        n = len(segments)
        if list(map(len, segments)).count(ENCODED_LEN) != n:
            return None  # a text frame, an empty or a damaged segment
        joined = b"".join(segments)
        codes = joined[::ENCODED_LEN]
        if codes.count(_REV_CODE_NO_ZERO) == n:
            # No zero in any frame: COBS is the identity after the code byte.
            rows = joined
            crcs = map(binascii.crc_hqx, segments, repeat(_CRC_INIT_AFTER_CODE, n))
        else:
            rows = bytearray(joined)
            for k, code in enumerate(codes):
                if code == _REV_CODE_NO_ZERO:
                    continue
                # Follow the chain of codes as _cobs_decode_fixed does for all rows at once.
                # The code byte becomes 0x17 so the row CRCs and parses like a zero-free one.
                base = k * ENCODED_LEN
                rows[base] = _REV_CODE_NO_ZERO
                pos = rev[code]
                while pos < ENCODED_LEN:
                    nxt = pos + rev[joined[base + pos]]
                    rows[base + pos] = 0
                    pos = nxt
                if pos != ENCODED_LEN:
                    return None  # the chain does not land on the end: a length error
            # (More rows than _ROW_SLICES, with a raised _small_max, give fewer CRCs than
            # rows below: declined, never wrong.)
            crcs = map(binascii.crc_hqx, map(rows.__getitem__, _ROW_SLICES[:n]),
                       repeat(_CRC_INIT_AFTER_CODE, n))
        # The type byte of every decoded row (a code of 1 would have put a zero there), then
        # the CRC of every row from _CRC_INIT_AFTER_CODE: 0 exactly for a valid frame.
        types = rows[1::ENCODED_LEN]
        n_configs = types.count(_REV_FRAME_CONFIG)
        if types.count(_REV_FRAME_SAMPLE) + n_configs != n or list(crcs).count(0) != n:
            return None  # a text frame, a foreign type, or damage
        plain = rows.translate(rev)
        # A config frame (every 2 s) scales and times the samples after it, as in
        # _decode_segments: (index of the first sample after it, config).
        configs: list[tuple[int, DeviceConfig]] = []
        if n_configs:
            pieces = []
            start = 0
            k = types.find(_REV_FRAME_CONFIG)
            while k >= 0:
                base = k * ENCODED_LEN
                try:
                    cfg = parse_config_payload(plain[base + 1 : base + 1 + PAYLOAD_LEN])
                except ValueError:
                    return None  # a range no MPU-6050 has: the vectorised path counts it
                configs.append((k - len(configs), cfg))
                pieces.append(plain[start:base])
                start = base + ENCODED_LEN
                k = types.find(_REV_FRAME_CONFIG, k + 1)
            pieces.append(plain[start:])
            plain = b"".join(pieces)
            n -= n_configs
            if n == 0:
                self._pending = buf[buf.rfind(0) + 1 :]
                self.stats.config_frames += n_configs
                self._apply_configs(configs)
                return SampleBlock.empty()
        rec = np.frombuffer(plain, dtype=_ENCODED_SAMPLE_DTYPE)
        seq16 = rec["seq"].tolist()
        t32 = rec["t_us"].tolist()
        last16, last32 = self._last_seq16, self._last_t32
        last_seq, last_t = self._last_seq, self._last_t_us
        period_us = 1e6 / self._rate_hz
        # Below this dt the u16 wrap correction of _samples is 0 (|dt/period - dseq| is far
        # from 32768), so it need not be computed; at and above it, it is, the same way.
        # (Capped below 2**31, the restart test, for a device announcing a very low rate.)
        quiet_dt = min(16384 * period_us, float(1 << 31))
        dts = list(map(operator.sub, t32, [last32] + t32[:-1]))
        gaps = []
        lost = 0
        if (not configs and list(map(operator.sub, seq16, [last16] + seq16[:-1])).count(1) == n
                and min(dts) >= 0 and max(dts) < quiet_dt):
            # The usual burst: consecutive sequence numbers, no wrap, no long silence.
            times = list(accumulate(dts, initial=last_t))[1:]
            seq = np.arange(last_seq + 1, last_seq + n + 1, dtype=np.int64)
            last_seq += n
            last_t = times[-1]
        else:
            seqs = []
            times = []
            # The period after each config frame that announces a rate (_decode_segments).
            new_periods = {i: 1e6 / cfg.rate_hz for i, cfg in configs if cfg.rate_hz}
            for i, (s16, t) in enumerate(zip(seq16, t32)):
                if i in new_periods:
                    period_us = new_periods[i]
                    quiet_dt = min(16384 * period_us, float(1 << 31))
                dseq = (s16 - last16) & 0xFFFF
                dt = (t - last32) & 0xFFFFFFFF
                if dt >= quiet_dt or not dseq:
                    if dt >= 1 << 31 or (not dseq and not dt):
                        return None  # a restart or a duplicate: the vectorised path
                    # A silence longer than 65536 samples aliases the u16 counter (_samples).
                    wraps = round((dt / period_us - dseq) / 65536.0)
                    if wraps > 0:
                        dseq += wraps << 16
                if dseq > 1:
                    gaps.append(SeqGap(last_seq, last_seq + dseq, last_t / 1e6,
                                       (last_t + dt) / 1e6))
                    lost += dseq - 1
                last_seq += dseq
                last_t += dt
                seqs.append(last_seq)
                times.append(last_t)
                last16 = s16
                last32 = t
            seq = np.array(seqs, dtype=np.int64)
        # Every check passed: commit the state.
        stats = self.stats
        self._pending = buf[buf.rfind(0) + 1 :]
        self._outage_s = 0.0
        self._last_seq16, self._last_t32 = seq16[-1], t32[-1]
        self._last_seq, self._last_t_us = last_seq, last_t
        stats.lost_frames += lost
        stats.frames += n
        if configs:
            stats.config_frames += n_configs
            ranges = [float(self._range_g)] * n
            for i, cfg in configs:
                ranges[i:] = [float(cfg.range_g)] * (n - i)
            self._apply_configs(configs)
            # The same float64 steps as _samples: (G0 * range) / 32768, then count * scale.
            scale = (G0 * np.array(ranges) / 32768.0)[:, None]
        else:
            scale = G0 * float(self._range_g) / 32768.0
        dscale = scale if self._diff_range_g is None else G0 * float(self._diff_range_g) / 32768.0
        flags = rec["flags"].copy()
        if flags.tobytes().count(FLAG_SEAT_OK | FLAG_DIFF_OK) != n:
            flag_list = flags.tolist()
            stats.seat_missing += sum(1 for f in flag_list if not f & FLAG_SEAT_OK)
            stats.diff_missing += sum(1 for f in flag_list if not f & FLAG_DIFF_OK)
            stats.fifo_overflows += sum(
                1 for f in flag_list if f & (FLAG_SEAT_FIFO_OVERFLOW | FLAG_DIFF_FIFO_OVERFLOW))
            stats.i2c_timeouts += sum(1 for f in flag_list if f & FLAG_I2C_TIMEOUT)
            stats.duplicate_samples += sum(1 for f in flag_list if f & FLAG_DUPLICATE)
            stats.saturated_samples += sum(1 for f in flag_list if f & FLAG_SATURATED)
        counts = rec["counts"].copy()
        return SampleBlock._trusted(
            seq, np.array(times, dtype=np.float64) / 1e6,  # exact: times < 2**53 µs
            counts[:, :3] * scale, counts[:, 3:] * dscale, flags, counts, (), tuple(gaps))

    # -- the vectorised path --------------------------------------------------------------
    def _decode_segments(self, arr, buf, starts, lengths, first_unsynced) -> SampleBlock:
        stats = self.stats
        nseg = starts.shape[0]
        valid_kind = np.zeros(nseg, dtype=np.int8)  # 0 bad/empty, 1 sample, 2 config, 3 text
        fixed = np.flatnonzero(lengths == ENCODED_LEN)
        frames = np.zeros((0, FRAME_LEN), np.uint8)
        fixed_ok = np.zeros(0, bool)
        if fixed.size:
            # Row gather through a strided window view: one 23-byte copy per frame.
            mat = sliding_window_view(arr, ENCODED_LEN)[starts[fixed]]
            frames, cobs_ok = _cobs_decode_fixed(mat)
            crc_ok = crc16_rows(frames[:, :PAYLOAD_LEN]) == (
                frames[:, PAYLOAD_LEN].astype(np.uint16)
                | (frames[:, PAYLOAD_LEN + 1].astype(np.uint16) << 8)
            )
            fixed_ok = cobs_ok & crc_ok
            kinds = frames[:, 0]
            valid_kind[fixed[fixed_ok & (kinds == FRAME_SAMPLE)]] = 1
            valid_kind[fixed[fixed_ok & (kinds == FRAME_CONFIG)]] = 2
            valid_kind[fixed[fixed_ok & (kinds == FRAME_TEXT)]] = 3
            valid_kind[fixed[fixed_ok & (kinds == FRAME_SENSOR)]] = 4
        # Classify the rejects (the scalar path; rare on a healthy link).
        seg_bad = (valid_kind == 0) & (lengths > 0)
        texts: list[tuple[int, str]] = []
        configs: list[tuple[int, DeviceConfig]] = []
        for s in np.flatnonzero(seg_bad | (valid_kind >= 2)):
            s = int(s)
            row = int(np.searchsorted(fixed, s)) if fixed.size else 0
            fixed_row = row if row < fixed.size and int(fixed[row]) == s else None
            start, length = int(starts[s]), int(lengths[s])
            kind = int(valid_kind[s])
            if kind == 2:
                try:
                    configs.append((s, parse_config_payload(frames[fixed_row, :PAYLOAD_LEN].tobytes())))
                    continue
                except ValueError:
                    valid_kind[s] = 0
                    kind = 0
            elif kind == 3:
                texts.append((s, frames[fixed_row, 1:PAYLOAD_LEN].tobytes().decode("ascii", "replace")))
                stats.text_frames += 1
                continue
            elif kind == 4:
                try:
                    sensor = parse_sensor_payload(frames[fixed_row, :PAYLOAD_LEN].tobytes())
                except ValueError:
                    valid_kind[s] = 0
                    kind = 0
                else:
                    stats.sensor_frames += 1
                    self._sensors[sensor.index] = sensor
                    if sensor.index == 1:
                        self._diff_range_g = sensor.range_g
                    continue
            segment = buf[start : start + length]
            cause, frame = self._classify_reject(segment, length, fixed_row)
            if first_unsynced and s == 0 and cause != "text":
                # Bytes before the first delimiter seen: we joined mid-frame. Not an error.
                stats.bytes_discarded += length
                continue
            if cause == "text":
                texts.append((s, frame[1:-2].decode("ascii", "replace")))
                stats.text_frames += 1
                continue
            stats.resyncs += 1
            stats.bytes_discarded += length + 1
            if cause == "crc":
                stats.crc_errors += 1
            elif cause == "type":
                stats.unknown_type += 1
            else:
                stats.length_errors += 1
        stats.config_frames += len(configs)
        sample_segs = np.flatnonzero(valid_kind == 1)
        if sample_segs.size == 0:
            if self._waiting and configs and self._held:
                # The first config frame after samples we held: they get its range.
                self._range_g = configs[0][1].range_g
                self._rate_hz = float(configs[0][1].rate_hz or self._rate_hz)
                self._waiting = False
                rec = np.concatenate(self._held)
                self._held = []
                self._apply_configs(configs)
                n = len(rec)
                block = self._samples(rec, np.full(n, float(self._range_g)),
                                      np.full(n, self._rate_hz))
                return replace(block, texts=tuple(t for _, t in texts))
            self._apply_configs(configs)
            if texts:
                return replace(SampleBlock.empty(), texts=tuple(t for _, t in texts))
            return SampleBlock.empty()
        rows = np.searchsorted(fixed, sample_segs)
        payload = np.ascontiguousarray(frames[rows, :PAYLOAD_LEN])
        rec = payload.view(SAMPLE_DTYPE).reshape(-1)
        if self._waiting:
            if not configs:
                self._held.append(rec)
                first = self._held[0]["t_us"][0]
                if (int(rec["t_us"][-1]) - int(first)) & 0xFFFFFFFF <= self._max_wait_us:
                    return replace(SampleBlock.empty(), texts=tuple(t for _, t in texts))
            # Release: the first config (if any) scales what came before it too.
            self._waiting = False
            if configs:
                self._range_g = configs[0][1].range_g
                self._rate_hz = float(configs[0][1].rate_hz or self._rate_hz)
            else:
                self._held.pop()
                self.stats.assumed_range_frames += sum(len(h) for h in self._held) + len(rec)
            held = self._held
            self._held = []
            if held:
                n_held = sum(len(h) for h in held)
                rec = np.concatenate(held + [rec])
                sample_segs = np.r_[np.full(n_held, -1, sample_segs.dtype), sample_segs]
        # Scaling: a config frame applies to the samples after it (within this chunk too).
        ranges = np.full(sample_segs.shape[0], self._range_g, dtype=np.float64)
        rates = np.full(sample_segs.shape[0], self._rate_hz)
        for seg, cfg in configs:
            after = sample_segs > seg
            ranges[after] = cfg.range_g
            if cfg.rate_hz:  # a config without a rate keeps the one in force before it
                rates[after] = cfg.rate_hz
        self._apply_configs(configs)
        block = self._samples(rec, ranges, rates)
        if texts:
            block = replace(block, texts=tuple(t for _, t in texts))
        return block

    def _classify_reject(self, segment: bytes, length: int, fixed_row: int | None
                         ) -> tuple[str, bytes]:
        """Why a segment was not a valid fixed frame: ``"text"`` (a valid text frame, returned
        decoded), ``"crc"``, ``"type"`` or ``"length"`` (wrong length or COBS structure)."""
        if fixed_row is None and not _TEXT_MIN_ENCODED <= length <= _TEXT_MAX_ENCODED:
            return "length", b""
        try:
            frame = cobs_decode(segment)
        except ValueError:
            return "length", b""
        if len(frame) < 4 or (fixed_row is not None and len(frame) != FRAME_LEN):
            return "length", b""
        if crc16_mcrf4xx(frame[:-2]) != int.from_bytes(frame[-2:], "little"):
            return "crc", b""
        if frame[0] == FRAME_TEXT:
            return "text", frame
        if frame[0] not in (FRAME_SAMPLE, FRAME_CONFIG, FRAME_SENSOR):
            return "type", b""
        return "length", b""  # a sample/config type with a wrong length or bad contents

    def _apply_configs(self, configs: list[tuple[int, DeviceConfig]]) -> None:
        if configs:
            self._waiting = False  # the range is known from now on
        for _, cfg in configs:
            if self._sensors:
                cfg = replace(cfg, sensors=tuple(self._sensors[i] for i in sorted(self._sensors)))
            self.config = cfg
            self._range_g = cfg.range_g
            if cfg.rate_hz:
                self._rate_hz = float(cfg.rate_hz)
            self.stats.tx_dropped_total = cfg.tx_dropped_total

    def _samples(self, rec: np.ndarray, ranges: np.ndarray, rates: np.ndarray) -> SampleBlock:
        stats = self.stats
        seq16 = rec["seq"].astype(np.int64)
        t32 = rec["t_us"].astype(np.int64)
        n = seq16.shape[0]
        prev_seq16 = np.empty(n, np.int64)
        prev_t32 = np.empty(n, np.int64)
        prev_seq16[1:] = seq16[:-1]
        prev_t32[1:] = t32[:-1]
        first_ever = self._last_seq16 is None
        if first_ever:
            prev_seq16[0] = seq16[0] - 1
            prev_t32[0] = t32[0]
        else:
            prev_seq16[0] = self._last_seq16
            prev_t32[0] = self._last_t32
        dseq = (seq16 - prev_seq16) & 0xFFFF
        dt = (t32 - prev_t32) & 0xFFFFFFFF
        period_us = 1e6 / rates
        # Time running backwards by more than half the u32 range: the device restarted.
        restart = dt >= (1 << 31)
        if first_ever:
            dt[0] = 0
            dseq[0] = 1
        if restart.any():
            stats.restarts += int(restart.sum())
            dt[restart] = np.rint(period_us[restart]).astype(np.int64)
            dseq[restart] = 1
            # Each restart takes the next recorded outage, so a log decoded in one feed gets
            # the same time axis as the live chunks did (the host's note applies only to the
            # first restart after it).
            for k, i0 in enumerate(np.flatnonzero(restart).tolist()):
                outage = self._outage_s if k == 0 else 0.0
                if not outage and self._restart_outages:
                    outage = self._restart_outages.pop(0)
                if outage:
                    dt[i0] = max(int(dt[i0]), int(round(outage * 1e6)))
        self._outage_s = 0.0
        duplicate = (dseq == 0) & (dt == 0)
        # A silence longer than 65536 samples aliases the u16 counter: the device clock says
        # how many wraps happened (acquisition.md: seq counts every sample attempt).
        expected = dt / period_us
        wraps = np.rint((expected - dseq) / 65536.0)
        wraps[(wraps < 0) | restart] = 0  # a restart's dt is the host's, not the counter's
        dseq = dseq + (wraps.astype(np.int64) << 16)
        if duplicate.any():
            stats.duplicates += int(duplicate.sum())
            keep = ~duplicate
            rec, ranges, dseq, dt = rec[keep], ranges[keep], dseq[keep], dt[keep]
            restart = restart[keep]
            seq16, t32 = seq16[keep], t32[keep]
            n = int(keep.sum())
            if n == 0:
                return SampleBlock.empty()
        seq = self._last_seq + np.cumsum(dseq) if not first_ever else (
            seq16[0] + np.cumsum(dseq) - 1
        )
        t_us = (self._last_t_us if not first_ever else t32[0]) + np.cumsum(dt)
        gap_idx = np.flatnonzero((dseq > 1) | restart)
        gaps = []
        t = t_us / 1e6
        for i in gap_idx:
            i = int(i)
            before_seq = int(seq[i] - dseq[i])
            before_t = float(t[i - 1]) if i > 0 else self._last_t_us / 1e6
            gaps.append(SeqGap(before_seq, int(seq[i]), before_t, float(t[i]), bool(restart[i])))
        lost = int((dseq[gap_idx] - 1).sum())
        stats.lost_frames += lost
        stats.frames += n
        self._last_seq16 = int(seq16[-1])
        self._last_t32 = int(t32[-1])
        self._last_seq = int(seq[-1])
        self._last_t_us = int(t_us[-1])
        flags = rec["flags"]
        if not np.all(flags == (FLAG_SEAT_OK | FLAG_DIFF_OK)):
            stats.seat_missing += int(np.count_nonzero((flags & FLAG_SEAT_OK) == 0))
            stats.diff_missing += int(np.count_nonzero((flags & FLAG_DIFF_OK) == 0))
            stats.fifo_overflows += int(np.count_nonzero(
                flags & (FLAG_SEAT_FIFO_OVERFLOW | FLAG_DIFF_FIFO_OVERFLOW)))
            stats.i2c_timeouts += int(np.count_nonzero(flags & FLAG_I2C_TIMEOUT))
            stats.duplicate_samples += int(np.count_nonzero(flags & FLAG_DUPLICATE))
            stats.saturated_samples += int(np.count_nonzero(flags & FLAG_SATURATED))
        counts = rec["counts"]
        scale = (G0 * ranges / 32768.0)[:, None]
        dscale = scale if self._diff_range_g is None else G0 * float(self._diff_range_g) / 32768.0
        return SampleBlock(
            seq=seq.astype(np.int64),
            t=t,
            seat=counts[:, :3] * scale,
            diff=counts[:, 3:] * dscale,
            flags=rec["flags"].copy(),
            counts=counts.copy(),
            gaps=tuple(gaps),
        )


def _cobs_decode_fixed(mat: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Vectorised COBS decode of ``(n, 23)`` encoded rows into ``(n, 22)`` frames.

    The chain of code bytes is followed for all rows at once; the loop runs once per zero
    in the longest row (at most 22 times). A row is valid when its chain lands exactly on
    the end. Codes are never 0xFF here: a 22-byte frame has no 254-byte run.
    """
    out = mat[:, 1:].copy()
    pos = mat[:, 0].astype(np.int64)
    rows = np.flatnonzero(pos < ENCODED_LEN)
    while rows.size:
        p = pos[rows]
        out[rows, p - 1] = 0
        p = p + mat[rows, p]
        pos[rows] = p
        rows = rows[p < ENCODED_LEN]
    ok = pos == ENCODED_LEN
    return out, ok


def decode_bytes(data: bytes, range_g: int = _DEFAULT_RANGE_G) -> tuple[SampleBlock, FrameDecoder]:
    """Decode a whole byte log at once (e.g. a session's ``raw.bin``).

    The first config frame in the log scales the samples before it too (a log that starts
    between two config frames). Returns the samples and the decoder (``.stats``, ``.config``).
    """
    dec = FrameDecoder(range_g=range_g, wait_for_config=True, max_wait_s=1e9)
    block = SampleBlock.concat([dec.feed(data), dec.flush()])
    return block, dec
