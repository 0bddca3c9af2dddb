"""Vectorised COBS decode of the fixed-length frames (sample, config, sensor) of a feed.

Every such frame encodes to 23 bytes; :func:`cobs_decode_rows` decodes all of a feed's rows
at once, for the decoder's vectorised path.

Examples
--------
>>> import numpy as np
>>> from tuktuk_tui.device.protocol import encode_sample_frame
>>> row = np.frombuffer(encode_sample_frame(1, 4000, (0, 0, 16384), (0, 0, 16384))[:-1], np.uint8)
>>> frames, ok = cobs_decode_rows(row[None, :])
>>> frames.shape, bool(ok[0])
((1, 22), True)
"""

from __future__ import annotations

import numpy as np

from tuktuk_tui.device.protocol import ENCODED_LEN

__all__ = ["cobs_decode_rows"]


def cobs_decode_rows(mat: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Vectorised COBS decode of ``(n, 23)`` encoded rows into ``(n, 22)`` frames.

    The chain of code bytes is followed for all rows at once; the loop runs once per zero
    in the longest row (at most 22 times). A row is valid when its chain lands exactly on
    the end. Codes are never 0xFF here: a 22-byte frame has no 254-byte run.
    """
    out = mat[:, 1:].copy()
    pos = mat[:, 0].astype(np.int64)
    rows = np.flatnonzero(pos < ENCODED_LEN)
    while rows.size:
        p = pos[rows]
        out[rows, p - 1] = 0
        p = p + mat[rows, p]
        pos[rows] = p
        rows = rows[p < ENCODED_LEN]
    ok = pos == ENCODED_LEN
    return out, ok
