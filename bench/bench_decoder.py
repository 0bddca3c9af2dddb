"""Decoder throughput: MB/s and frames/s, against the 115200-baud line and a per-frame loop.

Quality bar: the decoder runs at >= 1000x the 115200-baud line rate (11,520 B/s)
on one core, also on the live case: the HC-05 delivers ~230-byte bursts every ~20 ms, so one
feed call must take <= 20 µs. Feeds up to ``small_path.SMALL_MAX`` bytes take the scalar small
path (bytes primitives, ``binascii.crc_hqx``); larger ones the vectorised numpy path; the
"vectorised only" rows force the latter (``_small_max = 0``) to show what the small path
saves. The baseline is what one would write first: split on 0x00, COBS-decode, CRC-check and
``struct.unpack`` each frame in Python. Run:

    .venv/bin/python bench/bench_decoder.py
"""

from __future__ import annotations

import struct
import time

import numpy as np

from tuktuk_tui.device import protocol as P
from tuktuk_tui.device.decoder import FrameDecoder
from tuktuk_tui.device.small_path import SMALL_MAX

LINE_BPS = P.LINE_RATE_BPS  # 11,520 B/s


def _stream(n: int, seed: int = 0) -> bytes:
    rng = np.random.default_rng(seed)
    counts = rng.normal(0, 400, (n, 6)).astype(np.int16)
    counts[:, 2] += 8192
    counts[:, 5] += 8192
    seq = np.arange(n)
    body = P.encode_sample_frames(seq, 1_000_000 + seq * 4000, counts, 3)
    return P.encode_config_frame(0, 0, range_g=4) + body


def _with_configs(data: bytes, every: int = 500) -> bytes:
    """The firmware's stream: a config frame after every ``every`` samples (2 s at 250 Hz)."""
    head, body = data[: P.WIRE_LEN], data[P.WIRE_LEN :]
    pieces = [head]
    step = every * P.WIRE_LEN
    for k in range(0, len(body), step):
        seq = k // P.WIRE_LEN + every
        pieces += [body[k : k + step], P.encode_config_frame(seq, 1_000_000 + seq * 4000,
                                                             range_g=4)]
    return b"".join(pieces)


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

    print(f"small path for feeds <= {SMALL_MAX} B (pending tail included)")

    def whole():
        FrameDecoder().feed(data)

    t = _best(whole)
    rate = len(data) / t
    print(f"one feed                        : {rate / 1e6:7.1f} MB/s  {n / t / 1e3:8.0f} kframes/s  "
          f"{rate / LINE_BPS:7.0f}x line rate")
    per_call = {}
    live = _with_configs(data[: 230 * 4000])
    for chunk, small, source in ((65536, True, data), (4096, True, data), (4096, False, data),
                                 (230, True, data), (230, False, data), (230, "cfg", live),
                                 (24, True, data)):
        part = source[: min(len(source), chunk * 4000)]

        def chunked(part=part, chunk=chunk, small=small):
            dec = FrameDecoder()
            if not small:
                dec._small_max = 0
            for i in range(0, len(part), chunk):
                dec.feed(part[i : i + chunk])

        t = _best(chunked, 3)
        rate = len(part) / t
        calls = -(-len(part) // chunk)
        per_call[chunk, small] = t / calls
        label = f"{chunk:>5} B chunks" + {True: "", False: ", vectorised only",
                                           "cfg": ", config every 2 s"}[small]
        print(f"{label:<32}: {rate / 1e6:7.1f} MB/s  {len(part) / 24 / t / 1e3:8.0f} kframes/s  "
              f"{rate / LINE_BPS:7.0f}x line rate  {t / calls * 1e6:7.1f} µs/call")
    print(f"small path / vectorised per call: 230 B "
          f"{per_call[230, False] / per_call[230, True]:.1f}x faster, 4096 B "
          f"{per_call[4096, False] / per_call[4096, True]:.1f}x faster")
    part = data[:240_000]
    t_base = _best(lambda: _baseline(part), 3)
    t_vec = _best(lambda: FrameDecoder().feed(part), 5)
    base_rate = len(part) / t_base
    print(f"per-frame struct.unpack         : {base_rate / 1e6:7.2f} MB/s  "
          f"{len(part) / 24 / t_base / 1e3:8.0f} kframes/s  {base_rate / LINE_BPS:7.0f}x line rate")
    print(f"one feed / per-frame loop (same 240 kB): {t_base / t_vec:.0f}x")
    small_loop = len(part) / 230 * per_call[230, True]
    print(f"230 B small path / per-frame loop (same 240 kB): {t_base / small_loop:.1f}x")
    # The live path: one HC-05 burst (~230 B) at a time, per-call overhead.
    budget = 230 / (1000 * LINE_BPS)
    print(f"per 230-byte feed call          : {per_call[230, True] * 1e6:7.1f} µs small path, "
          f"{per_call[230, False] * 1e6:.1f} µs vectorised only (1000x budget "
          f"{budget * 1e6:.1f} µs; the line delivers one every {230 / LINE_BPS * 1e3:.0f} ms)")


if __name__ == "__main__":
    main()
