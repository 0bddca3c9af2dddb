"""Decoder throughput: MB/s and frames/s, against the 115200-baud line and a per-frame loop.

DESIGN.md quality bar: the decoder runs at >= 1000x the 115200-baud line rate (11,520 B/s)
on one core. The baseline is what one would write first: split on 0x00, COBS-decode,
CRC-check and ``struct.unpack`` each frame in Python. Run:

    .venv/bin/python bench/bench_decoder.py
"""

from __future__ import annotations

import struct
import time

import numpy as np

from tuktuk_tui import protocol as P
from tuktuk_tui.decoder import FrameDecoder

LINE_BPS = P.LINE_RATE_BPS  # 11,520 B/s


def _stream(n: int, seed: int = 0) -> bytes:
    rng = np.random.default_rng(seed)
    counts = rng.normal(0, 400, (n, 6)).astype(np.int16)
    counts[:, 2] += 8192
    counts[:, 5] += 8192
    seq = np.arange(n)
    body = P.encode_sample_frames(seq, 1_000_000 + seq * 4000, counts, 3)
    return P.encode_config_frame(0, 0, range_g=4) + body


def _baseline(data: bytes) -> int:
    """A straightforward per-frame loop (scalar COBS, table CRC, struct.unpack)."""
    unpack = struct.Struct("<BHI6hB").unpack
    n = 0
    out = []
    for segment in data.split(b"\x00"):
        if len(segment) != P.ENCODED_LEN:
            continue
        try:
            frame = P.cobs_decode(segment)
        except ValueError:
            continue
        if P.crc16_mcrf4xx(frame[:20]) != frame[20] | (frame[21] << 8):
            continue
        if frame[0] != P.FRAME_SAMPLE:
            continue
        fields = unpack(frame[:20])
        out.append([v * (P.G0 * 4 / 32768) for v in fields[3:9]])
        n += 1
    return n


def _best(fn, repeat: int = 5) -> float:
    best = float("inf")
    for _ in range(repeat):
        t0 = time.perf_counter()
        fn()
        best = min(best, time.perf_counter() - t0)
    return best


def main() -> None:
    n = 400_000  # 9.6 MB, 27 minutes at 250 Hz
    data = _stream(n)
    mb = len(data) / 1e6
    print(f"stream: {n} sample frames, {mb:.1f} MB")

    def whole():
        FrameDecoder().feed(data)

    t = _best(whole)
    rate = len(data) / t
    print(f"vectorised, one feed      : {rate / 1e6:7.1f} MB/s  {n / t / 1e3:8.0f} kframes/s  "
          f"{rate / LINE_BPS:7.0f}x line rate")
    for chunk in (65536, 4096, 230):
        part = data[: min(len(data), chunk * 4000)]

        def chunked(part=part, chunk=chunk):
            dec = FrameDecoder()
            for i in range(0, len(part), chunk):
                dec.feed(part[i : i + chunk])

        t = _best(chunked, 3)
        rate = len(part) / t
        print(f"vectorised, {chunk:>5} B chunks: {rate / 1e6:7.1f} MB/s  "
              f"{len(part) / 24 / t / 1e3:8.0f} kframes/s  {rate / LINE_BPS:7.0f}x line rate")
    part = data[:240_000]
    t_base = _best(lambda: _baseline(part), 3)
    t_vec = _best(lambda: FrameDecoder().feed(part), 5)
    base_rate = len(part) / t_base
    print(f"per-frame struct.unpack   : {base_rate / 1e6:7.2f} MB/s  "
          f"{len(part) / 24 / t_base / 1e3:8.0f} kframes/s  {base_rate / LINE_BPS:7.0f}x line rate")
    print(f"vectorised / per-frame loop (same 240 kB): {t_base / t_vec:.0f}x")
    # The live path: one HC-05 burst (~230 B) at a time, per-call overhead.
    dec = FrameDecoder()
    burst = data[:230 * 2000]
    t = _best(lambda: [dec.feed(burst[i : i + 230]) for i in range(0, len(burst), 230)], 3)
    print(f"per 230-byte feed call    : {t / 2000 * 1e6:7.1f} µs "
          f"(the line delivers one every {230 / LINE_BPS * 1e3:.0f} ms)")


if __name__ == "__main__":
    main()
