"""Listen to the rig for a few seconds at rest and check it (``tuktuk check``).

Reads the port through the same :class:`~tuktuk_tui.device.link.SerialLink` and
:class:`~tuktuk_tui.device.decoder.FrameDecoder` as a recording, waits for the first config
frame (it scales the counts and names the sensors), then collects ``seconds`` of device time
and hands the arrays to :func:`analysis.rig_check.check_rig`. A link lost on the way is
reopened once and counted; the check then goes on with what arrived.
"""

from __future__ import annotations

import time

import numpy as np

from analysis.rig_check import RigCheck, RigSamples, check_rig
from tuktuk_tui.device.decoder import FrameDecoder, SampleBlock
from tuktuk_tui.device.link import LinkError, LinkLost, SerialLink
from tuktuk_tui.device.protocol import BAUD_RATE, FLAG_DIFF_OK, FLAG_SEAT_OK

__all__ = ["listen", "rig_samples", "samples_for_check"]

#: Grace beyond the requested seconds before giving up (config wait, a reconnect).
_GRACE_S = 6.0


def samples_for_check(blocks: list[SampleBlock], arrivals: list[float], decoder: FrameDecoder,
                      *, expected_rate_hz: int, link_drops: int = 0,
                      requested_s: float | None = None) -> RigSamples:
    """Join decoded blocks (each with its laptop arrival time) into :class:`RigSamples`."""
    return rig_samples(blocks, arrivals, decoder.config, int(decoder.stats.crc_errors),
                       expected_rate_hz=expected_rate_hz, link_drops=link_drops,
                       requested_s=requested_s)


def rig_samples(blocks, arrivals, config, crc_errors: int, *, expected_rate_hz: int,
                link_drops: int = 0, requested_s: float | None = None) -> RigSamples:
    """:func:`samples_for_check` from the parts: ``config`` is the device's
    :class:`~tuktuk_tui.device.protocol.DeviceConfig` (``None``: none arrived) and
    ``crc_errors`` the damaged frames over the same window."""
    kept = [(b, a) for b, a in zip(blocks, arrivals) if len(b)]
    if kept:
        block = SampleBlock.concat(b for b, _ in kept)
        arrival = np.concatenate([np.full(len(b), a) for b, a in kept])
    else:
        block, arrival = SampleBlock.empty(), np.zeros(0)
    cfg = config
    flags = block.flags.astype(np.uint8)
    span = int(block.seq[-1] - block.seq[0] + 1) if len(block) else 0
    return RigSamples(
        t=block.t, seat=block.seat, diff=block.diff, seq_span=span,
        host_s=(float(arrival[0]), float(arrival[-1])) if arrival.size else (0.0, 0.0),
        arrival_s=arrival, rate_hz=cfg.rate_hz if cfg else None,
        expected_rate_hz=int(expected_rate_hz), dlpf_cfg=cfg.dlpf_cfg if cfg else None,
        whoami_seat=cfg.whoami_seat if cfg else None, whoami_diff=cfg.whoami_diff if cfg else None,
        crc_errors=int(crc_errors),
        sensor_missing=(int(np.count_nonzero(~flags & FLAG_SEAT_OK)),
                        int(np.count_nonzero(~flags & FLAG_DIFF_OK))),
        link_drops=link_drops, requested_s=requested_s)


def listen(port: str, seconds: float = 5.0, *, baud: int = BAUD_RATE,
           expected_rate_hz: int = 250, silence_s: float = 2.0) -> RigCheck:
    """Check the rig on ``port``: ``seconds`` of samples after the first config frame.

    Raises :class:`~tuktuk_tui.device.link.LinkError` when the port cannot be opened at all.
    """
    link = SerialLink(port, baud, silence_s=silence_s)
    link.open()
    decoder = FrameDecoder(wait_for_config=True)
    blocks: list[SampleBlock] = []
    arrivals: list[float] = []
    drops = 0
    first_t: float | None = None
    held_dropped = False
    deadline = time.monotonic() + seconds + _GRACE_S
    try:
        while time.monotonic() < deadline:
            try:
                data = link.read()
            except LinkLost:
                drops += 1
                try:
                    link.open()
                except LinkError:
                    break
                continue
            now = time.monotonic()
            block = decoder.feed(data) if data else SampleBlock.empty()
            if not len(block):
                continue
            if not held_dropped:
                # the samples held until the first config frame arrive in one block, long
                # after they were sent: they would fake a delivery delay; start after them
                held_dropped = True
                continue
            blocks.append(block)
            arrivals.append(now)
            first_t = float(block.t[0]) if first_t is None else first_t
            if float(block.t[-1]) - first_t >= seconds:
                break
    finally:
        link.close()
    return check_rig(samples_for_check(blocks, arrivals, decoder,
                                       expected_rate_hz=expected_rate_hz, link_drops=drops,
                                       requested_s=seconds))
