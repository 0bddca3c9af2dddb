"""Protocol and streaming decoder: CRC, COBS, any chunking, corruption, unwrapping, scaling."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings, strategies as st

from tuktuk_tui.device import protocol as P
from tuktuk_tui.device.decoder import FrameDecoder, SampleBlock, decode_bytes


def _stream(n, seed=0, start_seq=0, start_t=0, period_us=4000, range_g=2):
    rng = np.random.default_rng(seed)
    counts = rng.normal(0, 300, (n, 6)).astype(np.int16)
    counts[:, 2] += 16384 // (range_g // 2)
    seq = start_seq + np.arange(n)
    t_us = start_t + np.arange(n) * period_us
    flags = np.full(n, P.FLAG_SEAT_OK | P.FLAG_DIFF_OK, np.uint8)
    return seq, t_us, counts, flags, P.encode_sample_frames(seq, t_us, counts, flags)


def test_crc_check_value_and_not_xmodem():
    import binascii

    assert P.crc16_mcrf4xx(b"123456789") == 0x6F91
    assert binascii.crc_hqx(b"123456789", 0xFFFF) != 0x6F91
    rows = np.frombuffer(b"123456789" * 3, np.uint8).reshape(3, 9)
    assert (P.crc16_rows(rows) == 0x6F91).all()


@given(st.binary(max_size=600))
def test_cobs_roundtrip_has_no_zero(data):
    enc = P.cobs_encode(data)
    assert 0 not in enc
    assert P.cobs_decode(enc) == data


def test_sample_frame_layout():
    frame = P.encode_sample_frame(0x1234, 0xDEADBEEF, (1, -2, 16384), (-32768, 32767, 0), 0x23)
    assert len(frame) == P.WIRE_LEN == 24 and frame[-1] == 0 and 0 not in frame[:-1]
    raw = P.cobs_decode(frame[:-1])
    assert len(raw) == 22
    assert raw[0] == 1 and raw[1:3] == b"\x34\x12" and raw[3:7] == b"\xef\xbe\xad\xde"
    assert raw[19] == 0x23
    assert int.from_bytes(raw[20:22], "little") == P.crc16_mcrf4xx(raw[:20])


@settings(max_examples=60, deadline=None)
@given(
    st.lists(
        st.tuples(
            st.integers(0, 0xFFFF), st.integers(0, 0xFFFFFFFF),
            st.lists(st.integers(-32768, 32767), min_size=6, max_size=6), st.integers(0, 255),
        ),
        min_size=1, max_size=20,
    )
)
def test_vectorised_encoder_matches_scalar(rows):
    seq = np.array([r[0] for r in rows])
    t_us = np.array([r[1] for r in rows])
    counts = np.array([r[2] for r in rows], np.int16)
    flags = np.array([r[3] for r in rows], np.uint8)
    scalar = b"".join(P.encode_sample_frame(*r[:2], r[2][:3], r[2][3:], r[3]) for r in rows)
    assert P.encode_sample_frames(seq, t_us, counts, flags) == scalar


@settings(max_examples=40, deadline=None)
@given(st.lists(st.integers(1, 200), min_size=1, max_size=60), st.integers(0, 2**31))
def test_any_chunking_gives_the_same_frames(chunks, seed):
    seq, t_us, counts, _, data = _stream(300, seed=seed % 1000)
    data = P.encode_config_frame(0, 0) + data + P.encode_text_frame("hello")
    dec = FrameDecoder()
    pos, blocks, i = 0, [], 0
    while pos < len(data):
        size = chunks[i % len(chunks)]
        blocks.append(dec.feed(data[pos : pos + size]))
        pos += size
        i += 1
    block = SampleBlock.concat(blocks)
    assert np.array_equal(block.seq, seq) and np.array_equal(block.counts, counts)
    np.testing.assert_allclose(block.t, t_us / 1e6)
    assert block.texts == ("hello",)
    assert dec.stats.crc_errors == dec.stats.resyncs == dec.stats.lost_frames == 0


def test_one_byte_at_a_time():
    seq, _, counts, _, data = _stream(100)
    dec = FrameDecoder()
    block = SampleBlock.concat(dec.feed(data[i : i + 1]) for i in range(len(data)))
    assert np.array_equal(block.counts, counts)


@settings(max_examples=200, deadline=None)
@given(st.binary(max_size=400), st.integers(0, 40))
def test_garbage_never_raises_and_resyncs_within_one_frame(garbage, cut):
    _, _, counts, _, data = _stream(6)
    dec = FrameDecoder()
    block = SampleBlock.concat([dec.feed(data[:48]), dec.feed(garbage), dec.feed(data[48:])])
    # Frames 0 and 1 came before the garbage; the garbage can spoil only frame 2 (it sticks to
    # its start when the garbage has no delimiter). Frames 3.. always decode.
    got = {tuple(r) for r in block.counts.tolist()}
    for k in (0, 1, 3, 4, 5):
        assert tuple(counts[k].tolist()) in got
    assert dec.stats.frames == len(block)


def _corrupt(data: bytes, rate: float, seed: int):
    """Bit flips, drops and insertions at ``rate`` per byte; returns new bytes and the
    indices of the original bytes that were touched (an insertion touches the byte before)."""
    rng = np.random.default_rng(seed)
    hit = np.flatnonzero(rng.random(len(data)) < rate)
    out = bytearray()
    touched = set()
    prev = 0
    for i in hit.tolist():
        out += data[prev:i]
        op = rng.integers(3)
        touched.add(i)
        if op == 0:
            out.append(data[i] ^ (1 << int(rng.integers(8))))
        elif op == 1:
            pass  # drop
        else:
            out.append(data[i])
            out.append(int(rng.integers(256)))
        prev = i + 1
    out += data[prev:]
    return bytes(out), touched


@pytest.mark.parametrize("seed", [1, 2, 3])
def test_corrupted_stream_accepts_nothing_wrong_and_recovers_intact(seed):
    n = 40000
    seq, t_us, counts, flags, data = _stream(n, seed=seed, start_seq=65000, start_t=2**32 - 10**6)
    bad, touched = _corrupt(data, 1e-3, seed)
    dec = FrameDecoder()
    rng = np.random.default_rng(seed)
    cuts = np.sort(rng.integers(0, len(bad), 2000))
    blocks = [dec.feed(bad[a:b]) for a, b in zip(np.r_[0, cuts], np.r_[cuts, len(bad)])]
    block = SampleBlock.concat(blocks)
    # Every accepted frame is exactly one that was sent (seq unwrapped past 65535, t past 2^32).
    idx = block.seq - 65000
    assert idx.min() >= 0 and idx.max() < n and np.all(np.diff(idx) > 0)
    assert np.array_equal(block.counts, counts[idx])
    assert np.array_equal(block.flags, flags[idx])
    np.testing.assert_allclose(block.t, t_us[idx] / 1e6)
    # A frame is intact when its 24 bytes and the delimiter before it were untouched.
    touched_frames = {i // 24 for i in touched} | {i // 24 + 1 for i in touched if i % 24 == 23}
    intact = set(range(n)) - touched_frames
    recovered = set(idx.tolist())
    assert len(intact & recovered) >= 0.999 * len(intact)
    # (Frames the bookkeeping calls touched may still arrive whole: an inserted byte after the
    # delimiter, or an inserted 0x00. Their content was checked equal above.)
    assert dec.stats.lost_frames == (idx[-1] - idx[0] + 1) - len(idx)
    assert dec.stats.resyncs > 0 and dec.stats.bytes_discarded > 0


def test_seq_gap_is_counted_and_reported():
    seq, t_us, counts, flags, _ = _stream(100)
    keep = np.r_[0:40, 55:100]
    data = P.encode_sample_frames(seq[keep], t_us[keep], counts[keep], flags[keep])
    block, dec = decode_bytes(data)
    assert dec.stats.lost_frames == 15
    assert len(block.gaps) == 1 and block.gaps[0].lost_frames == 15
    assert block.gaps[0].seq_before == 39 and block.gaps[0].seq_after == 55


def test_long_silence_beyond_seq_wrap_uses_device_time():
    # 70,000 samples (280 s at 250 Hz) missing: more than one u16 wrap.
    seq = np.array([0, 1, 70002, 70003])
    t_us = seq * 4000
    data = P.encode_sample_frames(seq, t_us, np.zeros((4, 6), np.int16), 3)
    block, dec = decode_bytes(P.encode_config_frame(0, 0) + data)
    assert block.seq.tolist() == [0, 1, 70002, 70003]
    assert dec.stats.lost_frames == 70000


def test_config_frame_scales_following_samples_in_same_chunk():
    c = np.array([[0, 0, 16384, 0, 0, 8192]] * 2, np.int16)
    data = (
        P.encode_sample_frames([0], [0], c[:1], 3)
        + P.encode_config_frame(1, 10, range_g=4, rate_hz=100)
        + P.encode_sample_frames([1], [10000], c[1:], 3)
    )
    dec = FrameDecoder()  # not waiting: the default ±2 g applies until the config frame
    block = dec.feed(data)
    np.testing.assert_allclose(block.seat[:, 2], [P.G0, 2 * P.G0])
    np.testing.assert_allclose(block.diff[:, 2], [P.G0 / 2, P.G0])
    assert dec.config.range_g == 4 and dec.config.rate_hz == 100 and dec.stats.config_frames == 1
    # A whole log: the first config frame scales the samples before it too.
    block, _ = decode_bytes(data)
    np.testing.assert_allclose(block.seat[:, 2], [2 * P.G0, 2 * P.G0])


def test_wait_for_config_holds_samples_until_the_range_is_known():
    seq = np.arange(1000)
    c = np.tile(np.array([0, 0, 8192, 0, 0, 8192], np.int16), (1000, 1))
    samples = P.encode_sample_frames(seq, seq * 4000, c, 3)
    dec = FrameDecoder(wait_for_config=True)
    assert len(dec.feed(samples[: 100 * 24])) == 0  # held: the range is not known yet
    cfg = P.encode_config_frame(100, 400_000, range_g=4)
    block = SampleBlock.concat([dec.feed(cfg), dec.feed(samples[100 * 24 :])])
    assert len(block) == 1000 and np.array_equal(block.seq, seq)
    np.testing.assert_allclose(block.seat[:, 2], P.G0)  # all at ±4 g
    # No config at all: released after max_wait_s of device time with the assumed range.
    dec = FrameDecoder(wait_for_config=True, max_wait_s=1.0)
    got = SampleBlock.concat(dec.feed(samples[i : i + 240]) for i in range(0, len(samples), 240))
    assert len(got) == 1000 and dec.stats.assumed_range_frames >= 250
    dec = FrameDecoder(wait_for_config=True)
    assert len(dec.feed(samples[:240])) == 0 and len(dec.flush()) == 10


def test_bad_crc_and_length_rejected_and_counted():
    _, _, _, _, data = _stream(3)
    frame = bytearray(data[24:48])
    frame[10] ^= 0x01 if frame[10] != 1 else 0x02
    short = data[:10] + b"\x00"
    block, dec = decode_bytes(data[:24] + bytes(frame) + short + data[48:])
    assert block.seq.tolist() == [0, 2]
    assert dec.stats.crc_errors + dec.stats.length_errors == 2
    assert dec.stats.resyncs == 2 and dec.stats.lost_frames == 1


def test_duplicates_and_restart():
    seq, t_us, counts, flags, data = _stream(10, start_t=5_000_000)
    restart = P.encode_sample_frames(np.arange(5), 1000 + np.arange(5) * 4000, counts[:5], flags[:5])
    block, dec = decode_bytes(data + data[-24:] + restart)
    assert dec.stats.duplicates == 1 and dec.stats.restarts == 1
    assert np.all(np.diff(block.t) > 0) and np.all(np.diff(block.seq) == 1)


@pytest.mark.parametrize("module", ["device.protocol", "device.decoder", "device.text_decoder", "acquire.ring", "recording.session",
                                    "device.link", "acquire.reader", "sim.vehicle",
                                    "sim.rates", "sim.course", "sim.faults", "sim.stream",
                                    "device.samples", "acquire.events", "fieldtest.field_test",
                                    "device.cobs_rows"])
def test_docstring_examples_run(module):
    import doctest
    import importlib

    mod = importlib.import_module(f"tuktuk_tui.{module}")
    result = doctest.testmod(mod)
    assert result.attempted > 0 and result.failed == 0


@settings(max_examples=300, deadline=None)
@given(st.lists(st.tuples(st.integers(0, 50 * 24 - 1), st.integers(0, 2), st.integers(0, 255)),
                max_size=8, unique_by=lambda op: op[0]),
       st.integers(1, 97))
def test_every_untouched_frame_survives_any_damage(ops, chunk):
    n = 50
    seq, t_us, counts, _, data = _stream(n, seed=len(ops))
    out, prev, affected = bytearray(), 0, set()
    for pos, op, value in sorted(ops):
        out += data[prev:pos]
        k, off = divmod(pos, 24)
        if op == 0:  # bit flip
            out.append(data[pos] ^ (1 << (value % 8)))
        elif op == 2:  # insertion after pos
            out += bytes([data[pos], value])
        prev = pos + 1
        if off < 23 or op != 2:
            affected.add(k)  # its content or its own delimiter
        if off == 23:
            affected.add(k + 1)  # the next frame starts right after this delimiter
    out += data[prev:]
    dec = FrameDecoder()
    block = SampleBlock.concat(dec.feed(bytes(out[i : i + chunk])) for i in range(0, len(out), chunk))
    got = block.seq.tolist()
    # Accepted frames are exactly frames that were sent ...
    assert np.array_equal(block.counts, counts[block.seq])
    assert got == sorted(set(got))
    # ... and every frame the damage did not touch is among them.
    assert set(range(n)) - affected <= set(got)


def test_flag_statistics():
    flags = np.array([3, 1, 2, 3 | P.FLAG_SEAT_FIFO_OVERFLOW, 3 | P.FLAG_I2C_TIMEOUT, 0], np.uint8)
    data = P.encode_sample_frames(np.arange(6), np.arange(6) * 4000, np.zeros((6, 6)), flags)
    block, dec = decode_bytes(data)
    assert block.flags.tolist() == flags.tolist()
    st_ = dec.stats
    assert (st_.seat_missing, st_.diff_missing, st_.fifo_overflows, st_.i2c_timeouts) == (2, 2, 1, 1)


def test_each_restart_in_one_feed_takes_its_recorded_outage():
    # A re-decoded log (Session.redecode: 1 MB feeds) replays the outages the live decoder
    # measured, one per restart in order, however many restarts one feed holds.
    _, _, counts, flags, _ = _stream(6)
    parts = [P.encode_sample_frames(np.arange(2), 5_000_000 + np.arange(2) * 4000, counts[:2],
                                    flags[:2]) for _ in range(3)]  # the device restarts twice
    one = FrameDecoder(restart_outages_s=(1.5, 0.2))
    block = one.feed(b"".join(parts))
    chunked = FrameDecoder(restart_outages_s=(1.5, 0.2))
    blocks = SampleBlock.concat(chunked.feed(p) for p in parts)
    assert one.stats.restarts == 2
    assert [round(g.t_after - g.t_before, 6) for g in block.gaps if g.restart] == [1.5, 0.2]
    np.testing.assert_array_equal(block.t, blocks.t)


def test_a_config_without_a_rate_keeps_the_rate_in_force_in_one_feed_too():
    # The restart's dt is one sample period of the rate in force: 100 Hz from the first
    # config; the second announces no rate (0) and must not bring back the default 250 Hz.
    c = np.zeros((2, 6), np.int16)
    data = (P.encode_config_frame(0, 0, rate_hz=100)
            + P.encode_sample_frames([0, 1], [5_000_000, 5_010_000], c, 3)
            + P.encode_config_frame(2, 5_020_000, rate_hz=0)
            + P.encode_sample_frames([0], [1000], c[:1], 3))  # the device restarted
    for chunks in ([data], [data[:24], data[24:]], [data[i : i + 24] for i in range(0, 120, 24)]):
        dec = FrameDecoder()
        block = SampleBlock.concat(dec.feed(ch) for ch in chunks)
        (gap,) = block.gaps
        assert gap.restart and round(gap.t_after - gap.t_before, 6) == 0.01, len(chunks)
