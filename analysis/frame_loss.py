"""Lost frames bounded by the device clock: the one rule for the live decoder and the report.

A sequence counter says how many frames were lost between two received ones; the device's
sample clock says how many *can* have been: an interval of ``dt`` holds ``rint(dt / period)``
sample periods, so at most one less frame is missing. A counter that stepped back or was
reset without its clock (a 16-bit counter stepping back by 300 unwraps to a jump of 65,236)
claims more than that. Such a claim is replaced by the clock's figure; one frame of slack
keeps an interval of 1.49 periods (none lost by the clock) from capping a true single loss.

Examples
--------
>>> import numpy as np
>>> lost, capped = cap_lost_frames([0, 10, 65236], [4000, 44000, 4000], 4000.0)
>>> lost.tolist(), capped.tolist()
([0, 10, 0], [False, False, True])
"""

from __future__ import annotations

import numpy as np

__all__ = ["clock_lost_frames", "cap_lost_frames"]


def clock_lost_frames(dt, period) -> np.ndarray:
    """Frames the device clock allows to be missing in intervals ``dt`` (same unit as
    ``period``): ``rint(dt / period) - 1``, never below 0."""
    return np.maximum(np.rint(np.asarray(dt) / period).astype(np.int64) - 1, 0)


def cap_lost_frames(claimed, dt, period) -> tuple[np.ndarray, np.ndarray]:
    """The lost frames to count in each interval, and where the counter's claim was capped.

    Parameters
    ----------
    claimed : array_like of int
        Frames lost by the sequence numbers (their step minus one) in each interval.
    dt : array_like
        Device time across each interval.
    period : float or array_like
        The sample period, in the unit of ``dt``.

    Returns
    -------
    lost : ndarray of int64
        ``claimed``, except where it exceeds the clock's figure by more than one frame:
        there the clock's figure (:func:`clock_lost_frames`).
    capped : ndarray of bool
        Where the claim was replaced.
    """
    claimed = np.asarray(claimed, dtype=np.int64)
    by_time = clock_lost_frames(dt, period)
    capped = claimed > by_time + 1
    return np.where(capped, by_time, claimed), capped
