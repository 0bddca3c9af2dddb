"""Benchmark of the app's rig check: its cost on the reader thread and in its worker.

Times
  add      - RigWindow.add per decoded chunk (what the acquisition thread pays while the
             window is open: a lock, two list appends; the block itself is not copied),
  decode   - FrameDecoder.feed of the same 10-frame chunk, for scale,
  check    - the worker's part: rig_samples (joining 4 s of blocks) + check_rig,
and prints each with the share of a 40 ms HC-05 burst period the reader spends on ``add``.

Run: .venv/bin/python bench/bench_rig_check.py
"""

from __future__ import annotations

import time

import numpy as np

from analysis.rig_check import check_rig
from tuktuk_tui.acquire.rig_window import RigWindow
from tuktuk_tui.device.decoder import FrameDecoder
from tuktuk_tui.device.protocol import encode_config_frame, encode_sample_frames
from tuktuk_tui.device.rig_check import rig_samples

FS = 250
CHUNK = 10  # frames per HC-05 burst (≈ 40 ms)


def _chunks(seconds: float):
    n = int(seconds * FS)
    rng = np.random.default_rng(0)
    counts = np.zeros((n, 6))
    counts[:, [2, 5]] = 8192  # +1 g at ±4 g
    counts += rng.normal(0, 30, (n, 6))
    idx = np.arange(n)
    frames = encode_sample_frames(idx, idx * 4000, counts.astype(np.int16), 3)
    size = len(frames) // n
    decoder = FrameDecoder(range_g=4)
    decoder.feed(encode_config_frame(0, 0, range_g=4))
    blocks = []
    t0 = time.perf_counter()
    for k in range(0, n, CHUNK):
        blocks.append(decoder.feed(frames[k * size:(k + CHUNK) * size]))
    decode_s = (time.perf_counter() - t0) / len(blocks)
    return blocks, decoder, decode_s


def main() -> None:
    blocks, decoder, decode_s = _chunks(4.0)
    repeats = 200
    t0 = time.perf_counter()
    for _ in range(repeats):
        window = RigWindow(1e9)
        for k, block in enumerate(blocks):
            window.add(block, k * 0.04, decoder)
    add_s = (time.perf_counter() - t0) / (repeats * len(blocks))
    contents = window.contents()
    t0 = time.perf_counter()
    for _ in range(20):
        check = check_rig(rig_samples(contents.blocks, contents.arrivals, decoder.config, 0,
                                      expected_rate_hz=FS, requested_s=4.0))
    check_s = (time.perf_counter() - t0) / 20
    print(f"chunks of {CHUNK} frames: {len(blocks)} in 4 s")
    print(f"add     {add_s * 1e6:8.2f} us per chunk "
          f"({add_s / 0.04:.4%} of a 40 ms burst period)")
    print(f"decode  {decode_s * 1e6:8.2f} us per chunk (for scale)")
    print(f"check   {check_s * 1e3:8.2f} ms in the worker ({check.samples} samples): "
          f"{check.verdict()}")


if __name__ == "__main__":
    main()
