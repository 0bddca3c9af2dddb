"""The decoder's small path: a healthy live burst decoded with C-level bytes primitives.

A live HC-05 burst is ~230 bytes every ~20 ms; there numpy's per-call overhead (~100 µs a
feed) would cost more than the frames. :func:`feed_small` decodes such a burst with
``split``, ``translate``, ``binascii.crc_hqx`` and extended slices, for
:class:`~tuktuk_tui.device.decoder.FrameDecoder` (whose state it reads and, only when every
check passed, commits).

Only the healthy steady state is decoded here: every delimited segment is a valid sample or
config frame, the decoder is synced and holds no samples, and no sample is a duplicate, a
restart or a sequence step beyond what the device time allows. Anything else returns ``None``
*before any state changed* and the caller runs the vectorised path on the same buffer (a
text frame, a damaged burst: rare), so there both paths agree by construction. The
arithmetic repeats the vectorised path's operation for operation (the same float64 steps,
the same round-half-even), so the healthy case agrees too.

Everything is checked on the bit-reversed stream: CRC-16/MCRF4XX is ``crc_hqx`` there (see
``_BIT_REVERSED``), 0x00 stays 0x00 so the delimiters and COBS zeros are at the same places,
and one ``translate`` of the accepted rows gives the payloads back.
"""

from __future__ import annotations

import binascii
import operator
from itertools import accumulate, repeat

import numpy as np

from analysis.frame_loss import cap_lost_frames
from tuktuk_tui.device.protocol import (
    ENCODED_LEN,
    FRAME_CONFIG,
    FRAME_SAMPLE,
    G0,
    PAYLOAD_LEN,
    SAMPLE_DTYPE,
    DeviceConfig,
    parse_config_payload,
)
from tuktuk_tui.device.samples import SampleBlock, SeqGap

__all__ = ["SMALL_MAX", "feed_small"]

#: Feeds up to this many bytes (pending tail included) take the scalar small path: below it
#: numpy's per-call overhead (~100 µs a feed) costs more than a Python loop over the frames.
#: Measured crossover (2-core CI box, 230 B .. 8 kB feeds of the bench stream): about 5-6 kB.
SMALL_MAX = 5120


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
                    for k in range(SMALL_MAX // ENCODED_LEN + 1))


def feed_small(dec, buf: bytes) -> SampleBlock | None:
    """Decode a small healthy buffer for the decoder ``dec``, or ``None`` (nothing changed)."""
    if not dec._synced or dec._waiting or dec._last_seq16 is None or not dec._rate_hz:
        return None  # (rate 0 from the caller: numpy's 1e6 / 0 = inf, not an exception)
    frames = _frames(buf)
    if frames is None:
        return None
    plain, configs, n_configs, n = frames
    if n == 0:
        dec._pending = buf[buf.rfind(0) + 1 :]
        dec.stats.config_frames += n_configs
        dec._apply_configs(configs)
        return SampleBlock.empty()
    rec = np.frombuffer(plain, dtype=_ENCODED_SAMPLE_DTYPE)
    seq16 = rec["seq"].tolist()
    t32 = rec["t_us"].tolist()
    timed = _sequence(dec, seq16, t32, configs, n)
    if timed is None:
        return None
    seq, times, gaps, lost, last_seq, last_t = timed
    # Every check passed: commit the state.
    stats = dec.stats
    dec._pending = buf[buf.rfind(0) + 1 :]
    dec._outage_s = 0.0
    dec._last_seq16, dec._last_t32 = seq16[-1], t32[-1]
    dec._last_seq, dec._last_t_us = last_seq, last_t
    stats.lost_frames += lost
    stats.frames += n
    if configs:
        stats.config_frames += n_configs
        ranges = [float(dec._range_g)] * n
        for i, cfg in configs:
            ranges[i:] = [float(cfg.range_g)] * (n - i)
        dec._apply_configs(configs)
        # The same float64 steps as the vectorised path: (G0 * range) / 32768, then count *
        # scale.
        scale = (G0 * np.array(ranges) / 32768.0)[:, None]
    else:
        scale = G0 * float(dec._range_g) / 32768.0
    flags = rec["flags"].copy()
    stats.count_flags(flags)
    counts = rec["counts"].copy()
    return SampleBlock._trusted(
        seq, np.array(times, dtype=np.float64) / 1e6,  # exact: times < 2**53 µs
        counts[:, :3] * scale, counts[:, 3:] * dec.diff_scale(scale), flags, counts, (), tuple(gaps))


def _frames(buf: bytes):
    """The sample payloads of a burst of valid frames: (plain, configs, n_configs, n_samples).

    ``None`` when any segment is not a valid sample or config frame. Per-frame work is done
    by ``map``, ``count`` and extended slices where it can be, so the Python loop runs only
    over the frames that contain a zero byte.
    """
    rev = _BIT_REVERSED
    segments = buf.translate(rev).split(b"\x00")
    segments.pop()  # the tail after the last delimiter (kept by the caller, not reversed)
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
            # Follow the chain of codes as the vectorised COBS decode does for all rows at
            # once. The code byte becomes 0x17 so the row CRCs and parses like a zero-free one.
            base = k * ENCODED_LEN
            rows[base] = _REV_CODE_NO_ZERO
            pos = rev[code]
            while pos < ENCODED_LEN:
                nxt = pos + rev[joined[base + pos]]
                rows[base + pos] = 0
                pos = nxt
            if pos != ENCODED_LEN:
                return None  # the chain does not land on the end: a length error
        # (More rows than _ROW_SLICES, with a raised small_max, give fewer CRCs than rows
        # below: declined, never wrong.)
        crcs = map(binascii.crc_hqx, map(rows.__getitem__, _ROW_SLICES[:n]),
                   repeat(_CRC_INIT_AFTER_CODE, n))
    # The type byte of every decoded row (a code of 1 would have put a zero there), then
    # the CRC of every row from _CRC_INIT_AFTER_CODE: 0 exactly for a valid frame.
    types = rows[1::ENCODED_LEN]
    n_configs = types.count(_REV_FRAME_CONFIG)
    if types.count(_REV_FRAME_SAMPLE) + n_configs != n or list(crcs).count(0) != n:
        return None  # a text frame, a foreign type, or damage
    plain = rows.translate(rev)
    # A config frame (every 2 s) scales and times the samples after it, as in the vectorised
    # path: (index of the first sample after it, config).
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
    return plain, configs, n_configs, n - n_configs


def _sequence(dec, seq16: list, t32: list, configs: list, n: int):
    """Unwrapped seq and device times of the burst: (seq, times, gaps, lost, last_seq, last_t).

    ``None`` for a restart, a duplicate or a step the device time caps (the vectorised path
    handles them).
    """
    last16, last32 = dec._last_seq16, dec._last_t32
    last_seq, last_t = dec._last_seq, dec._last_t_us
    period_us = 1e6 / dec._rate_hz
    # Below this dt the u16 wrap correction is 0 (|dt/period - dseq| is far from 32768), so
    # it need not be computed; at and above it, it is, the same way as the vectorised path.
    # (Capped below 2**31, the restart test, for a device announcing a very low rate.)
    quiet_dt = min(16384 * period_us, float(1 << 31))
    dts = list(map(operator.sub, t32, [last32] + t32[:-1]))
    if (not configs and list(map(operator.sub, seq16, [last16] + seq16[:-1])).count(1) == n
            and min(dts) >= 0 and max(dts) < quiet_dt):
        # The usual burst: consecutive sequence numbers, no wrap, no long silence.
        times = list(accumulate(dts, initial=last_t))[1:]
        seq = np.arange(last_seq + 1, last_seq + n + 1, dtype=np.int64)
        return seq, times, [], 0, last_seq + n, times[-1]
    seqs, times, gaps = [], [], []
    lost = 0
    # The period after each config frame that announces a rate.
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
            # A silence longer than 65536 samples aliases the u16 counter.
            wraps = round((dt / period_us - dseq) / 65536.0)
            if wraps > 0:
                dseq += wraps << 16
        if dseq > 1:
            if cap_lost_frames(dseq - 1, dt, period_us)[1]:
                return None  # more frames than the device time allows: the vectorised path
            gaps.append(SeqGap(last_seq, last_seq + dseq, last_t / 1e6, (last_t + dt) / 1e6))
            lost += dseq - 1
        last_seq += dseq
        last_t += dt
        seqs.append(last_seq)
        times.append(last_t)
        last16 = s16
        last32 = t
    return np.array(seqs, dtype=np.int64), times, gaps, lost, last_seq, last_t
