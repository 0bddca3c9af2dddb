"""Builders of real session folders on disk."""

from __future__ import annotations

import numpy as np

__all__ = ["session_with_samples"]


def session_with_samples(root, name: str, t, seat, diff=None, *, keep=None, rate_hz: int = 250,
                         range_g: int = 4):
    """A real session folder ``root/name`` holding these samples (both sensors flagged ok).

    ``diff`` defaults to a copy of ``seat``; ``keep`` is a mask of the rows that arrived (the
    others are lost: their sequence numbers are skipped, as on the radio). The session is
    returned open: the test adds laps, gaps or closes it.
    """
    from tuktuk_tui.device.decoder import SampleBlock
    from tuktuk_tui.recording.session import Session

    t = np.asarray(t, dtype=float)
    seat = np.asarray(seat, dtype=float)
    diff = seat.copy() if diff is None else np.asarray(diff, dtype=float)
    seq = np.arange(t.size, dtype=np.int64)
    if keep is not None:
        seq, t, seat, diff = seq[keep], t[keep], seat[keep], diff[keep]
    s = Session.create(root, name, created="2026-01-05T10:00:00Z",
                       device={"rate_hz": rate_hz, "range_g": range_g})
    s.write_samples(SampleBlock(seq, t, seat, diff, np.full(t.size, 0x03, np.uint8)))
    return s
