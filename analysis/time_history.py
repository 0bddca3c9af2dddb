"""The time history of a lap, as a human-vibration meter logs it: the 1 s running r.m.s. of each
seat axis, once a second, and the vibration dose value accumulating since the lap's start.

Each axis is weighted as ISO 2631-1 asks for the seat surface (x, y: Wd; z: Wk, Table 1), the
running r.m.s. is the linear 1 s integration of 6.3.1 (Eq. 2) and MTVV its maximum (Eq. 4), taken
at every sample, not only at the logged seconds. The VDV at time t is (∫₀ᵗ a_w⁴ dτ)^¼ (6.3.2,
Eq. 5); its last value is the lap's VDV. The same arrays feed a chart, a figure and a CSV table
(:meth:`TimeHistory.rows`).

Examples
--------
>>> import numpy as np
>>> fs = 250.0
>>> t = np.arange(int(30 * fs)) / fs
>>> seat = np.zeros((t.size, 3)); seat[:, 2] = 9.81 + np.sqrt(2) * np.sin(2 * np.pi * 8 * t)
>>> h = lap_time_history(seat, fs)     # |Wk(8 Hz)| = 1.036; 8 whole cycles in each 1 s window
>>> h.t_s[:3], round(float(h.running_rms["z"][10]), 3), round(h.mtvv["z"], 3)
((1.0, 2.0, 3.0), 1.036, 1.036)
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from analysis.errors import AnalysisInputError
from analysis.iso2631 import running_rms
from analysis.weighting import weight

__all__ = ["SEAT_WEIGHTINGS", "TimeHistory", "lap_time_history"]

#: ISO 2631-1 Table 1, seated, seat surface: Wd horizontal, Wk vertical.
SEAT_WEIGHTINGS = {"x": "Wd", "y": "Wd", "z": "Wk"}


@dataclass(frozen=True)
class TimeHistory:
    """One lap's time history, logged every ``step_s`` (the end of each 1 s window).

    t_s : times of the logged values, s (from ``t0``).
    running_rms : axis → 1 s running r.m.s. at ``t_s``, m/s².
    vdv : axis → VDV accumulated from the start to ``t_s``, m/s^1.75.
    mtvv, t_mtvv : axis → the maximum of the running r.m.s. over every sample, m/s², and when, s.
    vdv_total : axis → VDV of the whole record, m/s^1.75.
    """

    t_s: tuple[float, ...]
    running_rms: dict
    vdv: dict
    mtvv: dict
    t_mtvv: dict
    vdv_total: dict
    weightings: dict
    tau_s: float
    step_s: float
    clause: str = "ISO 2631-1 6.3.1 Eq. (2) linear, τ = 1 s; MTVV Eq. (4); VDV 6.3.2 Eq. (5)"

    def rows(self) -> tuple[tuple[str, ...], list[tuple[float, ...]]]:
        """The CSV table: a header and one row per logged second (t, then r.m.s. and VDV per
        axis)."""
        axes = tuple(self.running_rms)
        header = ("t_s", *(f"rms_{a}_m_s2" for a in axes), *(f"vdv_{a}_m_s1.75" for a in axes))
        rows = [(t, *(float(self.running_rms[a][k]) for a in axes),
                 *(float(self.vdv[a][k]) for a in axes)) for k, t in enumerate(self.t_s)]
        return header, rows


def lap_time_history(seat, fs: float, *, t0: float = 0.0, axes=("x", "y", "z"),
                     step_s: float = 1.0, tau_s: float = 1.0,
                     filter_method: str = "fft") -> TimeHistory:
    """Running r.m.s. and accumulating VDV of the seat's axes over one lap.

    Parameters
    ----------
    seat : array_like, (n, len(axes))
        Seat acceleration, m/s², uniform at ``fs`` (gravity may be in it: the weightings'
        0.4 Hz band limit removes it).
    fs : float
        Sample rate, Hz.
    t0 : float
        Time of the first sample, s.
    axes : tuple of str
        Names of the columns, from x, y, z (weighted by :data:`SEAT_WEIGHTINGS`).
    step_s, tau_s : float
        Logging interval and integration time of the running r.m.s., s.
    """
    a = np.asarray(seat, dtype=float)
    if a.ndim == 1:
        a = a[:, None]
    if a.ndim != 2 or a.shape[1] != len(axes):
        raise AnalysisInputError(f"seat has shape {a.shape}; expected (n, {len(axes)}) for axes "
                                 f"{', '.join(axes)}")
    if not (np.isfinite(fs) and fs > 0 and step_s > 0 and tau_s > 0):
        raise AnalysisInputError("fs, step_s and tau_s must be positive")
    if a.shape[0] < tau_s * fs:
        raise AnalysisInputError(f"record is {a.shape[0] / fs:.3g} s long; the {tau_s:g} s "
                                 "running r.m.s. needs at least that much (ISO 2631-1 6.3.1)")
    if not np.all(np.isfinite(a)):
        raise AnalysisInputError("seat samples hold NaN/inf; clean or trim the record")
    bad = [x for x in axes if x not in SEAT_WEIGHTINGS]
    if bad:
        raise AnalysisInputError(f"axis {bad[0]!r}: use x, y or z")
    n = a.shape[0]
    # The sample that ends each logged window: k·step_s after the start, k = 1, 2, …
    ends = np.arange(1, int(np.floor(n / (step_s * fs) + 1e-9)) + 1) * step_s
    idx = np.minimum(np.rint(ends * fs).astype(int) - 1, n - 1)
    rms, vdv, mtvv, t_mtvv, total = {}, {}, {}, {}, {}
    for col, axis in enumerate(axes):
        aw = weight(a[:, col], fs, SEAT_WEIGHTINGS[axis], method=filter_method)
        rr = running_rms(aw, fs, tau_s=tau_s)
        cum4 = np.cumsum((aw * aw) ** 2) / fs
        rms[axis] = rr[idx]
        vdv[axis] = cum4[idx] ** 0.25
        # MTVV over full windows only: the first τ seconds integrate less than τ (Eq. 2).
        first = max(0, int(round(tau_s * fs)) - 1)
        k = first + int(np.argmax(rr[first:]))
        mtvv[axis], t_mtvv[axis] = float(rr[k]), t0 + (k + 1) / fs
        total[axis] = float(cum4[-1] ** 0.25)
    return TimeHistory(t_s=tuple(float(t0 + e) for e in ends), running_rms=rms, vdv=vdv,
                       mtvv=mtvv, t_mtvv=t_mtvv, vdv_total=total,
                       weightings={x: SEAT_WEIGHTINGS[x] for x in axes}, tau_s=float(tau_s),
                       step_s=float(step_s))
