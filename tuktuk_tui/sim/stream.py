"""The firmware's byte stream for a virtual tuk-tuk, with fault injection.

:class:`FirmwareStream` turns the samples into exactly the firmware's bytes (a text hello,
a config frame at start and every 2 s of device time, one sample frame per period; seq
counts every sample, micros at the read) and injects faults: byte corruption, dropouts
(frames lost on the radio) and link losses. :func:`write_stream` writes it to a file as fast
as possible.

Examples
--------
>>> from tuktuk_tui.sim.vehicle import VirtualTukTuk
>>> stream = FirmwareStream(VirtualTukTuk(seed=1))
>>> data = stream.next_bytes(250)
>>> stream.counters.sent, data.count(0) >= 250
(250, True)
"""

from __future__ import annotations

import sys
from dataclasses import dataclass, field
from pathlib import Path
from typing import Sequence

import numpy as np

from tuktuk_tui.device.protocol import (FLAG_TX_DROPPED, encode_config_frame,
                                        encode_sample_frames, encode_text_frame)
from tuktuk_tui.errors import InputError
from tuktuk_tui.sim.faults import Fault
from tuktuk_tui.sim.rates import FW_VERSION, check_rate, smplrt_div
from tuktuk_tui.sim.vehicle import VirtualTukTuk

__all__ = ["StreamCounters", "FirmwareStream", "write_stream"]

_CONFIG_PERIOD_US = 2_000_000
_BOOT_US = 1_873_000  # micros() when the sample clock starts (setup + 50 ms MPU start-up)


@dataclass
class StreamCounters:
    """What the stream did, for exact checks: every sample generated is sent or counted lost."""

    generated: int = 0
    sent: int = 0
    dropped_dropout: int = 0
    dropped_link: int = 0
    dropped_tx: int = 0
    dropped_unread: int = 0
    configs: int = 0
    texts: int = 0
    corrupted_bytes: int = 0
    first_seq: int = 0
    last_seq: int = -1
    #: ``[first_seq, last_seq, cause]`` of every run of frames not sent (merged runs).
    dropped_ranges: list = field(default_factory=list)

    def as_dict(self) -> dict:
        """Plain dict (the summary line)."""
        d = dict(self.__dict__)
        d["dropped_ranges"] = [list(r) for r in self.dropped_ranges]
        return d

    def _add_ranges(self, seq: np.ndarray, mask: np.ndarray, cause: str) -> None:
        if not mask.any():
            return
        idx = np.flatnonzero(mask)
        breaks = np.flatnonzero(np.diff(idx) > 1)
        starts = np.r_[idx[0], idx[breaks + 1]]
        ends = np.r_[idx[breaks], idx[-1]]
        for a, b in zip(seq[starts].tolist(), seq[ends].tolist()):
            last = self.dropped_ranges[-1] if self.dropped_ranges else None
            if last is not None and last[2] == cause and last[1] == a - 1:
                last[1] = b
            else:
                self.dropped_ranges.append([a, b, cause])


class FirmwareStream:
    """Exactly the firmware's byte stream for a :class:`VirtualTukTuk`, with fault injection.

    Parameters
    ----------
    model : VirtualTukTuk
    corrupt : float
        Probability per byte of a bit flip, a dropped byte or an inserted byte (equal shares).
    dropouts : sequence of Fault
        Frames lost on the radio (the firmware keeps counting seq).
    link_losses : sequence of Fault
        The link goes away (the pty runner closes the port) and returns.
    start_us, start_seq : int
        micros() and seq of the first sample (to exercise wrapping).
    """

    def __init__(self, model: VirtualTukTuk, *, corrupt: float = 0.0,
                 dropouts: Sequence[Fault] = (), link_losses: Sequence[Fault] = (),
                 start_us: int = _BOOT_US, start_seq: int = 0, seed: int | None = None,
                 hello: bool = True):
        if not 0 <= corrupt < 0.5:
            raise InputError(f"--corrupt {corrupt}: give a byte error rate in [0, 0.5)")
        check_rate(model.rate_hz, what="rate")  # the 115200-baud line: 480 frames/s at most
        self.model = model
        self.corrupt = float(corrupt)
        self.dropouts = tuple(dropouts)
        self.link_losses = tuple(link_losses)
        self.period_us = 1e6 / model.rate_hz
        self.start_us = int(start_us)
        self.seq = int(start_seq)
        self.counters = StreamCounters(first_seq=int(start_seq), last_seq=int(start_seq) - 1)
        self._rng = np.random.default_rng([model.seed, 115200])
        self._next_config_us = self.start_us
        self._hello = hello
        self._tx_dropped_pending = False
        self._k = 0  # samples generated

    def stream_time(self, k: int | None = None) -> float:
        """Seconds since the first sample of sample number ``k`` (default: the next one)."""
        return (self._k if k is None else k) / self.model.rate_hz

    def link_down(self, t: float | None = None) -> bool:
        """Whether a link-loss window covers stream time ``t`` (default now)."""
        t = self.stream_time() if t is None else t
        return any(bool(f.active(np.array([t]))[0]) for f in self.link_losses)

    def link_run(self, n: int) -> int:
        """How many of the next ``n`` samples share the link state of the next one (1..n).

        The pty runner generates in such runs, so that the port is closed for exactly the
        samples of a link-loss window even when it was late and has many periods to catch up
        (a loaded machine): a late catch-up must not send the samples after a window on the
        port that should have been closed across it.
        """
        if n <= 1 or not self.link_losses:
            return max(1, n) if n > 0 else 0
        t = (self._k + np.arange(n)) / self.model.rate_hz
        down = np.zeros(n, bool)
        for f in self.link_losses:
            down |= f.active(t)
        change = np.flatnonzero(down != down[0])
        return int(change[0]) if change.size else n

    def next_bytes(self, n: int, tx_blocked: bool = False, unread: bool = False) -> bytes:
        """The bytes of the next ``n`` sample periods (configs interleaved, faults applied).

        ``tx_blocked``: the serial TX buffer is full: the firmware drops these frames, counts
        them, and flags the next frame it sends. ``unread``: nobody reads the port (no
        Bluetooth connection): the HC-05 discards them, the firmware does not know.
        """
        c = self.counters
        out = bytearray()
        if self._hello:
            self._hello = False
            text = (f"tuktuk fw {'.'.join(map(str, FW_VERSION))} rate {self.model.rate_hz} Hz "
                    f"range {self.model.range_g} g dlpf {self.model.dlpf_cfg}")
            out += encode_text_frame(text)
            c.texts += 1
        if n <= 0:
            return bytes(out)
        counts, flags = self.model.counts(n)
        k = self._k + np.arange(n)
        t_us = self.start_us + np.rint(k * self.period_us).astype(np.int64)
        seq = self.seq + np.arange(n)
        t_rel = k / self.model.rate_hz
        sent = self._losses(seq, t_rel, flags, tx_blocked, unread)
        # Config frames go out before the first sample at or after each 2 s mark.
        idx = np.flatnonzero(sent)
        pieces = []
        start = 0
        while True:
            due = np.flatnonzero(t_us[idx[start:]] >= self._next_config_us) if idx.size else []
            if len(due) == 0:
                break
            j = start + int(due[0])
            pieces.append(idx[start:j])
            i = int(idx[j])
            pieces.append(("config", int(seq[i]), int(t_us[i]) - 150))
            self._next_config_us += _CONFIG_PERIOD_US
            while self._next_config_us <= int(t_us[i]):
                self._next_config_us += _CONFIG_PERIOD_US
            start = j
        pieces.append(idx[start:])
        for piece in pieces:
            if isinstance(piece, tuple):
                out += encode_config_frame(
                    piece[1], piece[2], self.model.rate_hz, self.model.range_g,
                    self.model.dlpf_cfg, smplrt_div(self.model.rate_hz), FW_VERSION,
                    tx_dropped_total=c.dropped_tx, whoami_seat=self.model.whoami["seat"],
                    whoami_diff=self.model.whoami["diff"])
                c.configs += 1
            elif len(piece):
                out += encode_sample_frames(seq[piece], t_us[piece], counts[piece], flags[piece])
        c.generated += n
        c.sent += int(sent.sum())
        c.last_seq = int(seq[-1])
        self.seq += n
        self._k += n
        data = bytes(out)
        if self.corrupt > 0 and data:
            data = self._corrupt(data)
        return data

    def _losses(self, seq: np.ndarray, t_rel: np.ndarray, flags: np.ndarray, tx_blocked: bool,
                unread: bool) -> np.ndarray:
        """Which samples are sent; the others are counted by cause (dropout, link, tx, unread).

        TX drops are known to the firmware: the first frame sent after them gets
        ``FLAG_TX_DROPPED`` (``flags`` is changed in place).
        """
        c = self.counters
        n = seq.shape[0]
        lost_dropout = np.zeros(n, bool)
        for f in self.dropouts:
            lost_dropout |= f.active(t_rel)
        lost_link = np.zeros(n, bool)
        for f in self.link_losses:
            lost_link |= f.active(t_rel)
        lost_link &= ~lost_dropout
        lost_tx = np.full(n, bool(tx_blocked)) & ~lost_dropout & ~lost_link
        lost_unread = np.full(n, bool(unread)) & ~lost_dropout & ~lost_link & ~lost_tx
        sent = ~(lost_dropout | lost_link | lost_tx | lost_unread)
        if self._tx_dropped_pending or lost_tx.any():
            pending = self._tx_dropped_pending
            for i in range(n):
                if lost_tx[i]:
                    pending = True
                elif sent[i] and pending:
                    flags[i] |= FLAG_TX_DROPPED
                    pending = False
            self._tx_dropped_pending = pending
        c.dropped_tx += int(lost_tx.sum())
        c.dropped_dropout += int(lost_dropout.sum())
        c.dropped_link += int(lost_link.sum())
        c.dropped_unread += int(lost_unread.sum())
        for mask, cause in ((lost_dropout, "dropout"), (lost_link, "link"), (lost_tx, "tx"),
                            (lost_unread, "unread")):
            c._add_ranges(seq, mask, cause)
        return sent

    def _corrupt(self, data: bytes) -> bytes:
        hits = np.flatnonzero(self._rng.random(len(data)) < self.corrupt)
        if hits.size == 0:
            return data
        self.counters.corrupted_bytes += int(hits.size)
        out = bytearray()
        prev = 0
        ops = self._rng.integers(0, 3, hits.size)
        bits = self._rng.integers(0, 8, hits.size)
        extra = self._rng.integers(0, 256, hits.size)
        for i, op, bit, byte in zip(hits.tolist(), ops.tolist(), bits.tolist(), extra.tolist()):
            out += data[prev:i]
            if op == 0:
                out.append(data[i] ^ (1 << bit))
            elif op == 2:
                out.append(data[i])
                out.append(byte)
            prev = i + 1
        out += data[prev:]
        return bytes(out)


def write_stream(out: str | Path, duration_s: float, stream: FirmwareStream,
                 chunk_s: float = 10.0) -> StreamCounters:
    """Write ``duration_s`` of the stream to a file (``-`` = stdout) as fast as possible.

    Link-loss windows lose their frames like dropouts do (there is no port to close).
    """
    rate = stream.model.rate_hz
    total = int(round(duration_s * rate))
    chunk = max(1, int(chunk_s * rate))
    target = sys.stdout.buffer if str(out) == "-" else None
    try:
        fh = target or open(out, "wb")
    except OSError as exc:
        raise InputError(f"cannot write {out}: {exc.strerror}") from exc
    try:
        done = 0
        while done < total:
            n = min(chunk, total - done)
            fh.write(stream.next_bytes(n))
            done += n
        fh.flush()
    finally:
        if target is None:
            fh.close()
    return stream.counters
