"""The live lost-frame count is bounded by the device time: a sequence counter that steps back
(or is reset without its clock) counts what the clock allows, with one capped gap."""

from __future__ import annotations

import numpy as np
import pytest

from analysis.frame_loss import cap_lost_frames
from tuktuk_tui.device import protocol as P
from tuktuk_tui.device.decoder import FrameDecoder, SampleBlock

FS = 250
PERIOD_US = 4000


def stepped_back_stream(seconds: float = 15.0, back_at_s: float = 7.0, lost_at_s: float = 3.0,
                        lost: int = 10) -> bytes:
    """Wire bytes: a config frame, then ``seconds`` of samples with ``lost`` frames missing at
    ``lost_at_s`` and the u16 counter stepping back by 300 at ``back_at_s`` (the device clock
    runs on evenly throughout)."""
    n = int(seconds * FS)
    idx = np.arange(n)
    seq16 = idx.copy()
    seq16[int(back_at_s * FS):] += 65536 - 300
    keep = np.ones(n, bool)
    keep[int(lost_at_s * FS):int(lost_at_s * FS) + lost] = False
    counts = np.zeros((n, 6), np.int16)
    counts[:, 2] = counts[:, 5] = 16384
    return P.encode_config_frame(0, 0) + P.encode_sample_frames(
        seq16[keep] & 0xFFFF, idx[keep] * PERIOD_US, counts[keep], 3)


def _decode(data: bytes, chunk: int) -> tuple[SampleBlock, FrameDecoder]:
    dec = FrameDecoder(wait_for_config=True)
    blocks = [dec.feed(data[i:i + chunk]) for i in range(0, len(data), chunk)]
    return SampleBlock.concat(blocks + [dec.flush()]), dec


@pytest.mark.parametrize("chunk", [1 << 20, 230, 23])
def test_a_counter_stepping_back_counts_what_the_device_time_allows(chunk):
    # One feed (vectorised path), live HC-05 bursts (small path) and odd pieces agree.
    block, dec = _decode(stepped_back_stream(), chunk)
    assert dec.stats.lost_frames == 10  # the real loss only, not 10 + 65,236
    assert dec.stats.seq_jumps_capped == 1 and dec.stats.lost_frames_over_clock == 65236
    assert block.lost_frames == 10
    capped = [g for g in block.gaps if g.capped]
    assert len(capped) == 1
    gap = capped[0]
    assert (gap.claimed, gap.lost_frames) == (65236, 0)
    assert gap.t_before == pytest.approx(6.996) and gap.t_after == pytest.approx(7.0)
    # The unwrapped sequence follows the clock: every step is the periods elapsed.
    steps = np.rint(np.diff(block.t) * FS).astype(int)
    assert np.array_equal(np.diff(block.seq), steps)
    assert [g.lost_frames for g in block.gaps if not g.capped] == [10]


def test_a_counter_jumping_forward_in_one_period_is_capped_too():
    seq = np.r_[0:100, 1100:1200]
    t_us = np.r_[0:200] * PERIOD_US  # the clock says no frame is missing
    data = P.encode_config_frame(0, 0) + P.encode_sample_frames(seq, t_us, np.zeros((200, 6)), 3)
    block, dec = _decode(data, 1 << 20)
    assert dec.stats.lost_frames == 0
    assert [(g.claimed, g.lost_frames) for g in block.gaps] == [(1000, 0)]


def test_real_losses_and_long_silences_are_not_capped():
    # 15 frames lost with 16 periods between, and a silence of 70,000 frames (past a u16 wrap).
    seq = np.r_[0:40, 55:100, 70100:70110]
    data = P.encode_config_frame(0, 0) + P.encode_sample_frames(
        seq, seq * PERIOD_US, np.zeros((seq.size, 6)), 3)
    block, dec = _decode(data, 230)
    assert dec.stats.lost_frames == 15 + 70000
    assert dec.stats.seq_jumps_capped == 0 and not any(g.capped for g in block.gaps)


def test_one_frame_of_slack_as_in_the_recordings_data_quality():
    # 1.49 periods: the clock rounds to no frame lost, the counter's one is kept.
    lost, capped = cap_lost_frames([1, 2], [1.49 * PERIOD_US, 1.49 * PERIOD_US], PERIOD_US)
    assert lost.tolist() == [1, 0] and capped.tolist() == [False, True]
