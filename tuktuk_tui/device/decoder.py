"""Streaming decoder: serial bytes in, validated sample frames out as numpy arrays in m/s².

:class:`FrameDecoder` accepts the byte stream in any chunking (one byte, a Bluetooth burst,
megabytes of a raw log) and returns a :class:`SampleBlock` per call. Large feeds are
vectorised: delimiter positions with numpy, a vectorised COBS decode of the fixed 23-byte
encoding of sample/config frames, and a table CRC evaluated column by column over all frames
at once. Text frames and damaged segments, which are rare, go through the scalar path. Small
feeds (a live HC-05 burst is ~230 bytes every ~20 ms), where numpy's per-call overhead would
dominate, take a small path built on C-level bytes primitives (``split``, ``translate``,
``binascii.crc_hqx``) when the burst is healthy, and the vectorised path otherwise
(:mod:`tuktuk_tui.device.small_path`); both give identical results.

Robustness: after garbage the decoder re-locks on the next 0x00 delimiter, so at most the
frame that the garbage touched is lost; a segment whose length, COBS structure or CRC is wrong
is rejected and counted; sequence gaps are counted as lost frames and reported as
:class:`SeqGap`; the u16 sequence number and u32 ``micros()`` are unwrapped (and a long
silence is disambiguated with the elapsed device time); a sequence step claiming more lost
frames than the elapsed device time allows (a counter that stepped back) counts the clock's
figure and is reported as a capped :class:`SeqGap` (``claimed``).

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

from dataclasses import replace

import numpy as np
from numpy.lib.stride_tricks import sliding_window_view

from analysis.frame_loss import cap_lost_frames
from tuktuk_tui.device.protocol import (
    ENCODED_LEN, FRAME_CONFIG, FRAME_LEN, FRAME_SAMPLE, FRAME_SENSOR, FRAME_TEXT, DEFAULT_RATE_HZ,
    G0, PAYLOAD_LEN, SAMPLE_DTYPE, TEXT_MAX, DeviceConfig, cobs_decode, crc16_mcrf4xx,
    crc16_rows, parse_config_payload)
from tuktuk_tui.device.cobs_rows import cobs_decode_rows
from tuktuk_tui.device.samples import DecoderStats, SampleBlock, SeqGap
from tuktuk_tui.device.sensor_frame import SensorConfig, parse_sensor_payload
from tuktuk_tui.device.small_path import SMALL_MAX, feed_small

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
_DEFAULT_RANGE_G = 2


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

    def __init__(self, range_g: int = _DEFAULT_RANGE_G, rate_hz: float = DEFAULT_RATE_HZ,
                 wait_for_config: bool = False, max_wait_s: float = 2.5,
                 restart_outages_s: tuple[float, ...] | list[float] = ()):
        self.stats = DecoderStats()
        # A restarted device resets seq and micros: its time axis cannot say how long it was
        # away. The host's estimate (note_outage, or, re-decoding a log, the outages recorded
        # in the manifest, in order) keeps that stretch a gap in time instead of a splice:
        # gaps are never papered over.
        self._outage_s = 0.0
        self._restart_outages = [float(s) for s in restart_outages_s]
        # Joining a stream between two config frames (every 2 s), the range is unknown:
        # with ``wait_for_config`` samples are held until the first config frame scales them,
        # or for at most ``max_wait_s`` of device time (then the assumed ``range_g`` is used,
        # counted in ``stats.assumed_range_frames``). ``flush()`` releases them at the end.
        self._waiting, self._max_wait_us = bool(wait_for_config), int(max_wait_s * 1e6)
        self._held: list[np.ndarray] = []
        #: Latest config frame (``None`` until one arrives).
        self.config: DeviceConfig | None = None
        self._range_g = int(range_g)
        self._rate_hz = float(rate_hz)
        # The differential's own range from its sensor frame (None: the config frame's).
        # Compiled into the firmware, so it holds for the whole stream it arrives in.
        self._diff_range_g: int | None = None
        self._sensors: dict[int, SensorConfig] = {}
        self._pending = b""
        self._synced = False
        self._last_seq16: int | None = None
        self._last_t32 = self._last_seq = self._last_t_us = 0
        # Per instance so a test can force the vectorised path (0) and compare the two.
        self._small_max = SMALL_MAX

    @property
    def range_g(self) -> int:
        """Full-scale range currently used for scaling."""
        return self._range_g

    def diff_scale(self, scale):
        """The differential's m/s² per count: its own range once its sensor frame came, else
        the seat's ``scale`` (the config frame's range)."""
        if self._diff_range_g is None:
            return scale
        return G0 * float(self._diff_range_g) / 32768.0

    def continue_after(self, seq: int, t_s: float, outage_s: float) -> None:
        """Go on from a recording's last sample: the junction is a gap, time never runs back."""
        self._last_seq, self._last_seq16 = int(seq), int(seq) & 0xFFFF
        self._last_t_us = t_us = int(round(float(t_s) * 1e6))
        self._last_t32 = t_us & 0xFFFFFFFF
        self.note_outage(outage_s)  # used if the device restarted meanwhile (seq, micros reset)

    def frames_decoded(self) -> int:
        """Sample frames decoded so far: given out (``stats.frames``) or held for a config."""
        return self.stats.frames + sum(len(h) for h in self._held)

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
        """The small path (:mod:`tuktuk_tui.device.small_path`) for a healthy small burst;
        ``None`` (nothing changed) sends the buffer down the vectorised path."""
        return feed_small(self, buf)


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
            frames, cobs_ok = cobs_decode_rows(mat)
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
        texts, configs = self._scalar_segments(buf, frames, fixed, starts, lengths, valid_kind,
                                               first_unsynced)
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
            released = self._release_held(rec, sample_segs, configs)
            if released is None:
                return replace(SampleBlock.empty(), texts=tuple(t for _, t in texts))
            rec, sample_segs = released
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

    def _scalar_segments(self, buf, frames, fixed, starts, lengths, valid_kind,
                         first_unsynced) -> tuple[list, list]:
        """The scalar path over text, config and rejected segments (rare on a healthy link):
        ``(texts, configs)``, each as ``(segment index, value)``; rejects are counted."""
        stats = self.stats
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
        return texts, configs

    def _release_held(self, rec, sample_segs, configs):
        """Hold samples until a config frame gives their range (at most ``max_wait_s``);
        ``None`` while still waiting, else the samples with the held ones before them."""
        if not configs:
            self._held.append(rec)
            first = self._held[0]["t_us"][0]
            if (int(rec["t_us"][-1]) - int(first)) & 0xFFFFFFFF <= self._max_wait_us:
                return None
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
        return rec, sample_segs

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

    def _time_restarts(self, restart: np.ndarray, dseq: np.ndarray, dt: np.ndarray,
                       period_us: np.ndarray) -> None:
        """Give each device restart one sample step, or the outage the host measured."""
        self.stats.restarts += int(restart.sum())
        dt[restart] = np.rint(period_us[restart]).astype(np.int64)
        dseq[restart] = 1
        # Each restart takes the next recorded outage, so a log decoded in one feed gets the
        # same time axis as the live chunks did (the host's note applies only to the first
        # restart after it).
        for k, i0 in enumerate(np.flatnonzero(restart).tolist()):
            outage = self._outage_s if k == 0 else 0.0
            if not outage and self._restart_outages:
                outage = self._restart_outages.pop(0)
            if outage:
                dt[i0] = max(int(dt[i0]), int(round(outage * 1e6)))

    def _cap_by_clock(self, dseq: np.ndarray, dt: np.ndarray, period_us: np.ndarray
                      ) -> tuple[np.ndarray, np.ndarray]:
        """Sequence steps bounded by the device time, and the frames each capped step claimed
        lost (-1 where the counter and the clock agree).

        A counter that stepped back by 300 unwraps to a step of 65,237 in one sample period:
        counted as is, one glitch would add 65,236 lost frames to a 15 s recording. The clock
        allows ``rint(dt / period) - 1`` (:func:`analysis.frame_loss.cap_lost_frames`, the rule
        a recording's data-quality section applies too); the unwrapped ``seq`` follows it.
        A restart's step is 1 already, a duplicate's 0: neither is ever capped.
        """
        claimed = np.full(dseq.shape[0], -1, np.int64)
        steps = np.flatnonzero(dseq > 1)  # only a skipped number can claim too much
        if not steps.size:
            return dseq, claimed
        lost, capped = cap_lost_frames(dseq[steps] - 1, dt[steps], period_us[steps])
        if not capped.any():
            return dseq, claimed
        at = steps[capped]
        claimed[at] = dseq[at] - 1
        self.stats.seq_jumps_capped += int(at.size)
        self.stats.lost_frames_over_clock += int((claimed[at] - lost[capped]).sum())
        dseq = dseq.copy()
        dseq[at] = lost[capped] + 1
        return dseq, claimed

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
            self._time_restarts(restart, dseq, dt, period_us)
        self._outage_s = 0.0
        duplicate = (dseq == 0) & (dt == 0)
        # A silence longer than 65536 samples aliases the u16 counter: the device clock says
        # how many wraps happened (the firmware's seq counts every sample attempt, sent or
        # not).
        expected = dt / period_us
        wraps = np.rint((expected - dseq) / 65536.0)
        wraps[(wraps < 0) | restart] = 0  # a restart's dt is the host's, not the counter's
        dseq = dseq + (wraps.astype(np.int64) << 16)
        dseq, claimed = self._cap_by_clock(dseq, dt, period_us)
        if duplicate.any():
            stats.duplicates += int(duplicate.sum())
            keep = ~duplicate
            rec, ranges, dseq, dt = rec[keep], ranges[keep], dseq[keep], dt[keep]
            restart, claimed = restart[keep], claimed[keep]
            seq16, t32 = seq16[keep], t32[keep]
            n = int(keep.sum())
            if n == 0:
                return SampleBlock.empty()
        seq = self._last_seq + np.cumsum(dseq) if not first_ever else (
            seq16[0] + np.cumsum(dseq) - 1
        )
        t_us = (self._last_t_us if not first_ever else t32[0]) + np.cumsum(dt)
        gap_idx = np.flatnonzero((dseq > 1) | restart | (claimed >= 0))
        t = t_us / 1e6
        gaps = [SeqGap(int(seq[i] - dseq[i]), int(seq[i]),
                       float(t[i - 1]) if i > 0 else self._last_t_us / 1e6, float(t[i]),
                       bool(restart[i]), int(claimed[i]) if claimed[i] >= 0 else None)
                for i in gap_idx.tolist()]
        lost = int((dseq[gap_idx] - 1).sum())
        stats.lost_frames += lost
        stats.frames += n
        self._last_seq16 = int(seq16[-1])
        self._last_t32 = int(t32[-1])
        self._last_seq = int(seq[-1])
        self._last_t_us = int(t_us[-1])
        stats.count_flags(rec["flags"])
        counts = rec["counts"]
        scale = (G0 * ranges / 32768.0)[:, None]
        return SampleBlock(
            seq=seq.astype(np.int64),
            t=t,
            seat=counts[:, :3] * scale,
            diff=counts[:, 3:] * self.diff_scale(scale),
            flags=rec["flags"].copy(),
            counts=counts.copy(),
            gaps=tuple(gaps),
        )


def decode_bytes(data: bytes, range_g: int = _DEFAULT_RANGE_G) -> tuple[SampleBlock, FrameDecoder]:
    """Decode a whole byte log at once (e.g. a session's ``raw.bin``).

    The first config frame in the log scales the samples before it too (a log that starts
    between two config frames). Returns the samples and the decoder (``.stats``, ``.config``).
    """
    dec = FrameDecoder(range_g=range_g, wait_for_config=True, max_wait_s=1e9)
    block = SampleBlock.concat([dec.feed(data), dec.flush()])
    return block, dec
