"""The decoder's scalar small path (live Bluetooth bursts) against its vectorised path.

:func:`tuktuk_tui.device.small_path.feed_small` decodes feeds of up to a few kB with bytes primitives
(split, translate, ``binascii.crc_hqx``) instead of numpy, because numpy's per-call overhead
dominates a 230-byte burst. Its results must be identical to the vectorised path's
for any stream and any chunking: these tests feed the same random, damaged streams, cut the
same random way, to a decoder with the small path and to one without it (``_small_max = 0``),
and compare every block, every counter and the latest config; and they compare both to one
feed of the whole stream.
"""

from __future__ import annotations

import numpy as np
from hypothesis import given, settings, strategies as st

from tuktuk_tui.device import protocol as P
from tuktuk_tui.device.decoder import FrameDecoder, SampleBlock


class _CountingDecoder(FrameDecoder):
    """A real decoder that records whether each small-path attempt decoded its buffer."""

    def __init__(self, **kwargs):
        super().__init__(**kwargs)
        self.small_taken = 0
        self.small_declined = 0

    def _feed_small(self, buf):
        block = super()._feed_small(buf)
        if block is None:
            self.small_declined += 1
        else:
            self.small_taken += 1
        return block


def _vectorised_only(**kwargs) -> FrameDecoder:
    dec = FrameDecoder(**kwargs)
    dec._small_max = 0  # every feed takes the vectorised path
    return dec


def _assert_same_block(a: SampleBlock, b: SampleBlock) -> None:
    assert type(a) is type(b) and vars(a).keys() == vars(b).keys()
    for name in ("seq", "t", "seat", "diff", "flags", "counts"):
        x, y = getattr(a, name), getattr(b, name)
        assert x.dtype == y.dtype and x.shape == y.shape, name
        assert np.array_equal(x, y), name  # exact: the same float64 steps on both paths
    assert a.texts == b.texts
    assert a.gaps == b.gaps


def _foreign_frame(rng: np.random.Generator) -> bytes:
    """A frame with a valid CRC but a type the decoder does not know (or a sample type of the
    wrong length); type 0 with a second 0 byte puts a COBS code where the type byte goes."""
    kind = int(rng.integers(0, 4))
    if kind == 0:
        payload = b"\x00\x00" + bytes(rng.integers(0, 256, 18).tolist())
    elif kind == 1:
        payload = bytes([int(rng.integers(4, 256))]) + bytes(rng.integers(0, 256, 19).tolist())
    else:  # a sample type byte with a payload too short or too long
        payload = b"\x01" + bytes(rng.integers(0, 256, int(rng.choice([10, 21]))).tolist())
    crc = P.crc16_mcrf4xx(payload)
    return P.cobs_encode(payload + crc.to_bytes(2, "little")) + b"\x00"


def _build_stream(rng: np.random.Generator, n: int, start_seq: int, start_t: int,
                  events: dict[str, float]) -> bytes:
    """Sample frames with drops, jitter, zero-rich counts, odd flags, config, text and foreign
    frames, duplicates, long silences (u16 aliasing), restarts; ``events`` gives each
    per-frame rate."""
    seq, t_us = start_seq, start_t
    pieces = []
    p_small = rng.choice([0.0, 0.3, 1.0])  # small counts: 0x00 bytes, the COBS chain path
    for _ in range(n):
        r = rng.random(8)
        if r[0] < events["drop"]:
            k = int(rng.integers(1, 5))
            seq, t_us = seq + k, t_us + 4000 * k
        if r[1] < events["silence"]:
            if rng.random() < 0.5:
                seq, t_us = seq + 70_000, t_us + 70_000 * 4000  # > one u16 wrap
            else:  # the clock jumps alone (the u16 wrap guess from device time kicks in)
                t_us += int(rng.choice([20_000, 40_000, 100_000, 600_000])) * 4000
        if r[2] < events["restart"]:
            seq, t_us = int(rng.integers(0, 3)), int(rng.integers(0, 20_000))
        if r[3] < events["config"]:
            pieces.append(P.encode_config_frame(
                seq, t_us, rate_hz=int(rng.choice([250, 100, 500, 5, 0])),  # 0: keep the rate
                range_g=int(rng.choice([2, 4, 8, 16, 3])),  # 3 g: a config the decoder rejects
                tx_dropped_total=int(rng.integers(0, 100))))
        if r[4] < events["text"]:
            length = int(rng.choice([1, 19, 64, int(rng.integers(1, 65))]))  # 19: a 23-byte frame
            pieces.append(P.encode_text_frame(bytes(rng.integers(32, 127, length).tolist())))
        if r[4] < events["foreign"]:
            pieces.append(_foreign_frame(rng))
        small = rng.random() < p_small
        counts = rng.integers(-300, 300, 6) if small else rng.integers(-32768, 32768, 6)
        flags = 3 if r[5] < 0.9 else int(rng.integers(0, 64))
        frame = P.encode_sample_frame(seq, t_us, counts[:3], counts[3:], flags)
        pieces.append(frame)
        if r[6] < events["duplicate"]:
            pieces.append(frame)
        seq += 1
        t_us += 4000 + (int(rng.integers(-40, 41)) if r[7] < 0.3 else 0)
    return b"".join(pieces)


def _damage(rng: np.random.Generator, data: bytes, n_ops: int) -> bytes:
    """Bit flips, drops, inserted bytes, inserted delimiters and garbage runs."""
    out = bytearray(data)
    for _ in range(n_ops):
        if not out:
            break
        pos = int(rng.integers(0, len(out)))
        op = int(rng.integers(0, 5))
        if op == 0:
            out[pos] ^= 1 << int(rng.integers(0, 8))
        elif op == 1:
            del out[pos]
        elif op == 2:
            out.insert(pos, int(rng.integers(0, 256)))
        elif op == 3:
            out.insert(pos, 0)
        else:  # a garbage run, sometimes longer than any frame and without a delimiter
            length = int(rng.choice([5, 40, 1100]))
            out[pos:pos] = bytes(rng.integers(1, 256, length).tolist())
    return bytes(out)


@settings(max_examples=300, deadline=None)
@given(
    seed=st.integers(0, 2**32 - 1),
    n=st.integers(1, 300),
    # Sequence numbers and micros with and without 0x00 bytes (COBS codes other than 0x17).
    start_seq=st.sampled_from([0, 200, 0x1234, 65_500]),
    start_t=st.sampled_from([0, 0x12345678, 2**32 - 500_000]),
    drop=st.sampled_from([0.0, 0.02, 0.2]),
    rare=st.sampled_from([0.0, 0.005, 0.03]),
    n_damage=st.sampled_from([0, 0, 1, 5, 20, 60]),
    chunks=st.lists(st.one_of(st.integers(1, 300), st.integers(300, 5000)), min_size=1,
                    max_size=12),
    wait=st.booleans(),
    outage_every=st.sampled_from([0, 3, 17]),
)
def test_small_path_matches_vectorised_on_random_damaged_streams(
        seed, n, start_seq, start_t, drop, rare, n_damage, chunks, wait, outage_every):
    rng = np.random.default_rng(seed)
    events = {"drop": drop, "silence": rare, "restart": rare, "config": 4 * rare,
              "text": 4 * rare, "duplicate": 4 * rare, "foreign": 4 * rare}
    data = _build_stream(rng, n, start_seq, start_t, events)
    data = _damage(rng, data, n_damage)
    kwargs = {"wait_for_config": wait, "restart_outages_s": (1.5, 0.2)}
    small, vector = _CountingDecoder(**kwargs), _vectorised_only(**kwargs)
    pos = i = 0
    blocks = []
    while pos < len(data):
        size = chunks[i % len(chunks)]
        piece = data[pos : pos + size]
        got, want = small.feed(piece), vector.feed(piece)
        _assert_same_block(got, want)
        blocks.append(got)
        if outage_every and i % outage_every == outage_every - 1:
            small.note_outage(2.0)
            vector.note_outage(2.0)
        pos += size
        i += 1
    _assert_same_block(small.flush(), vector.flush())
    assert small.stats.as_dict() == vector.stats.as_dict()
    assert small.config == vector.config and small.range_g == vector.range_g
    if not wait and not outage_every:
        # Any chunking gives what one feed of the whole stream gives.
        whole = _vectorised_only(restart_outages_s=(1.5, 0.2))
        _assert_same_block(SampleBlock.concat(blocks), whole.feed(data))
        assert small.stats.as_dict() == whole.stats.as_dict()


def _healthy_stream(n: int) -> tuple[bytes, np.ndarray, np.ndarray]:
    """Seq and micros wrapping, drops, a > 65536-sample silence, small counts (many COBS
    zeros), odd flags: everything the small path decodes itself."""
    rng = np.random.default_rng(7)
    seq = 65_400 + np.arange(n)
    seq[n // 3 :] += 5  # five frames lost
    seq[2 * n // 3 :] += 70_000  # a silence longer than one u16 wrap
    t_us = 2**32 - 600_000 + (seq - seq[0]) * 4000
    counts = rng.integers(-200, 200, (n, 6))
    flags = np.where(rng.random(n) < 0.95, 3, rng.integers(0, 64, n))
    return P.encode_sample_frames(seq, t_us, counts, flags), seq, counts


def test_small_path_decodes_healthy_bursts_itself():
    data, seq, counts = _healthy_stream(900)
    config = P.encode_config_frame(int(seq[0]), 0, range_g=4)
    small, vector = _CountingDecoder(), _vectorised_only()
    got = []
    bursts = range(24, len(data), 230)
    for dec in (small, vector):
        first = dec.feed(config + data[:24])  # the first feed ever (unsynced): vectorised
        got.append(SampleBlock.concat([first] + [dec.feed(data[i : i + 230]) for i in bursts]))
    # Every 230-byte burst after the first went through the small path, none declined.
    assert small.small_declined == 1 and small.small_taken == len(bursts)
    _assert_same_block(got[0], got[1])
    assert small.stats.as_dict() == vector.stats.as_dict()
    assert np.array_equal(got[0].seq, seq) and np.array_equal(got[0].counts, counts)
    assert small.stats.lost_frames == 5 + 70_000 and len(got[0].gaps) == 2
    np.testing.assert_allclose(got[0].seat, counts[:, :3] * (P.G0 * 4 / 32768))


def test_small_path_declines_what_it_does_not_decode():
    data, seq, _ = _healthy_stream(30)
    dec = _CountingDecoder()
    dec.feed(data[:48])  # the first feed ever (unsynced): vectorised
    assert dec.small_declined == 1 and dec.small_taken == 0
    damaged = bytearray(data[48:240])
    damaged[30] ^= 0x10
    dec.feed(bytes(damaged))  # one damaged frame: vectorised, one resync
    assert dec.small_declined == 2 and dec.stats.resyncs == 1
    dec.feed(data[216:264])  # a duplicate of frame 9, then frame 10
    assert dec.small_declined == 3 and dec.stats.duplicates == 1
    dec.feed(data[264:288])
    assert dec.small_taken == 1 and dec.stats.frames == 11
    # Type 0 with a valid CRC, its second byte 0 too: COBS puts a code (1) where the type
    # byte of a sample sits. Not a sample frame: declined, counted as an unknown type.
    payload = b"\x00\x00" + bytes(range(1, 19))
    foreign = P.cobs_encode(payload + P.crc16_mcrf4xx(payload).to_bytes(2, "little")) + b"\x00"
    assert foreign[1] == 1 and len(foreign) == P.WIRE_LEN
    block = dec.feed(foreign + data[288:312])
    assert dec.small_declined == 4 and dec.stats.unknown_type == 1
    assert len(block) == 1 and dec.stats.frames == 12


def test_a_noted_outage_is_forgotten_after_a_healthy_burst():
    # note_outage applies to the next sample only: if that sample shows no restart, a later
    # restart gets one sample period, on the small path as on the vectorised one.
    data, _, counts = _healthy_stream(40)
    restart = P.encode_sample_frames([0, 1], [100, 4100], counts[:2], 3)
    results = []
    for dec in (_CountingDecoder(), _vectorised_only()):
        blocks = [dec.feed(data[:240])]
        dec.note_outage(30.0)
        blocks.append(dec.feed(data[240:]))  # healthy: the small path forgets the outage
        blocks.append(dec.feed(restart))
        results.append((SampleBlock.concat(blocks), dec))
    (small, small_dec), (vector, _) = results
    assert small_dec.small_taken >= 1
    _assert_same_block(small, vector)
    (gap,) = [g for g in small.gaps if g.restart]
    assert gap.t_after - gap.t_before < 0.01  # one period, not the 30 s noted before


def _zero_free_frames(n: int) -> list[bytes]:
    """``n`` consecutive sample frames whose encoding has no 0x00 but the delimiter (code
    byte 0x17), and which are followed and preceded by frames with zeros."""
    rng = np.random.default_rng(3)
    frames, seq = [], 0x1234
    while len(frames) < n:
        c = rng.integers(1000, 20000, 6)
        frame = P.encode_sample_frame(seq, 0x12345678 + seq * 4000, c[:3], c[3:])
        if frame[0] == P.ENCODED_LEN:
            frames.append(frame)
            seq += 1
    return frames


def _with_zeros(seq: int) -> bytes:
    return P.encode_sample_frame(seq, 0x12345678 + seq * 4000, (0, 1, 2), (3, 4, 5))


def test_small_path_rejects_every_kind_of_damaged_frame_by_its_crc():
    clean = _zero_free_frames(20)
    first = 0x1234  # seq of clean[0]
    # Damage one byte (never to 0x00): in a zero-free burst, in a zero-free frame of a mixed
    # burst, and in a frame with zeros of a mixed burst.
    cases = {
        "zero-free burst": clean[1:10],
        "mixed, damaged zero-free": [_with_zeros(first + 1)] + clean[2:10],
        "mixed, damaged with zeros": clean[1:5] + [_with_zeros(first + 5)] + clean[6:10],
    }
    damaged_index = {"zero-free burst": 4, "mixed, damaged zero-free": 3,
                     "mixed, damaged with zeros": 4}
    for name, frames in cases.items():
        burst = bytearray(b"".join(frames))
        at = damaged_index[name] * P.WIRE_LEN + 12
        burst[at] = burst[at] ^ 0x01 if burst[at] != 0x01 else 0x03
        results = []
        for dec in (_CountingDecoder(), _vectorised_only()):
            dec.feed(clean[0])
            results.append((dec.feed(bytes(burst)), dec))
        (got, small), (want, vector) = results
        assert small.small_declined == 2 and small.small_taken == 0, name
        assert small.stats.crc_errors == 1 and len(got) == 8, name
        _assert_same_block(got, want)
        assert small.stats.as_dict() == vector.stats.as_dict()


def test_small_path_decodes_a_burst_with_a_config_frame_itself():
    # The firmware sends a config frame every 2 s: a burst holding one (here switching to
    # ±8 g and 500 Hz mid-burst) stays on the small path; the samples after it get its range.
    data, seq, counts = _healthy_stream(40)
    cut = 5 * P.WIRE_LEN
    config = P.encode_config_frame(int(seq[15]), 0, range_g=8, rate_hz=500, tx_dropped_total=7)
    small, vector = _CountingDecoder(), _vectorised_only()
    got = []
    for dec in (small, vector):
        first = dec.feed(data[:240])
        burst = data[240 : 240 + cut] + config + data[240 + cut : 480]
        got.append(SampleBlock.concat([first, dec.feed(burst), dec.feed(data[480:])]))
    assert small.small_declined == 1 and small.small_taken == 2
    _assert_same_block(got[0], got[1])
    assert small.stats.as_dict() == vector.stats.as_dict() and small.config == vector.config
    assert small.stats.config_frames == 1 and small.stats.tx_dropped_total == 7
    assert small.range_g == 8 and small.config.rate_hz == 500
    scale = np.where(np.arange(40) < 15, 2, 8)[:, None] * (P.G0 / 32768)
    np.testing.assert_allclose(got[0].seat, counts[:, :3] * scale)


def test_small_path_times_samples_with_the_rate_in_force_after_a_config_frame():
    # A config announcing no rate (0) keeps 100 Hz; the clock then jumps 65537 periods with the
    # u16 counter +1: the wrap guess from device time (period 10 ms) says 65536 frames lost
    # (at 250 Hz it would say 131072, more than the clock allows).
    c = np.zeros((3, 6), np.int16)
    start = P.encode_config_frame(0, 0, rate_hz=100) + P.encode_sample_frames([0], [0], c[:1], 3)
    burst = (P.encode_config_frame(1, 10_000, rate_hz=0)
             + P.encode_sample_frames([1, 2], [10_000, 10_000 + 65_537 * 10_000], c[1:], 3))
    results = []
    for dec in (_CountingDecoder(), _vectorised_only()):
        results.append((SampleBlock.concat([dec.feed(start), dec.feed(burst)]), dec))
    (got, small), (want, vector) = results
    assert small.small_taken == 1
    _assert_same_block(got, want)
    assert small.stats.as_dict() == vector.stats.as_dict()
    assert got.seq.tolist() == [0, 1, 65538] and small.stats.lost_frames == 65536
