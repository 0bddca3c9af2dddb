"""Shock events on the seat: each shock found, with its time, segment, size, share of the VDV and
whether the road sent it through the wheel.

This is this project's own definition (ISO 2631-5 counts response peaks, not events), stated with
every result: a peak of the seat's dynamic vertical acceleration (gravity removed, unweighted) above
a threshold, separated from the next by a minimum interval; its share of the record's Wk-weighted
VDV⁴ (∫a_w⁴ dt, ISO 2631-1 6.3.2, which adds over time where the VDV does not) in a window around
it; and whether the differential (unsprung mass) peaked first, a fraction of the body's period
before the seat (road input through the wheel), or not (the seat alone: a passenger's movement, a
loose seat).

Examples
--------
>>> import numpy as np
>>> fs = 250.0
>>> seat = np.full(int(10 * fs), 9.81)
>>> seat[1000:1013] += 30 * np.sin(np.pi * np.arange(13) / 13)
>>> [(round(e.t_s, 2), round(e.peak, 1)) for e in find_shocks(seat, fs).events]
[(4.02, 29.7)]
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from analysis.errors import AnalysisInputError
from analysis.shocks import seat_signal
from analysis.weighting import weight

__all__ = ["ShockEvent", "ShockTable", "find_shocks"]


@dataclass(frozen=True)
class ShockEvent:
    """One shock on the seat.

    t_s : time of the seat's peak, s (the record's time base); ``peak`` its dynamic z, m/s²
        (gravity removed, signed: a drop into a pothole is negative).
    vdv_share : share of the record's Wk-weighted VDV⁴ (∫a_w⁴ dt) within ±``window_s`` of the
        peak, 0-1 (VDV⁴ adds over time, VDV itself does not).
    road_input : True when the differential peaked above its threshold up to ``lead_max_s``
        before the seat (the wheel saw it first); False when it did not; None without a
        differential. ``lead_s`` is how much earlier, s.
    segment : the segment it fell in, when segments were given.
    """

    t_s: float
    index: int
    peak: float
    vdv_share: float
    road_input: bool | None
    lead_s: float | None
    segment: str | None = None


@dataclass(frozen=True)
class ShockTable:
    """The shocks of one record, with the definition used to find them."""

    events: tuple[ShockEvent, ...]
    threshold: float
    min_interval_s: float
    window_s: float
    lead_max_s: float
    duration_s: float
    definition: str

    def count_by_segment(self) -> dict[str, int]:
        """Shocks per segment name (events outside every segment count under "")."""
        out: dict[str, int] = {}
        for e in self.events:
            out[e.segment or ""] = out.get(e.segment or "", 0) + 1
        return out


def _pick_peaks(dyn: np.ndarray, threshold: float, gap: int) -> list[int]:
    """One sample per shock: samples with |dyn| >= threshold less than ``gap`` samples from the
    previous such sample belong to the same shock, whose peak is the largest |dyn| among them
    (so the live counter, which cannot look back, finds the same shocks)."""
    over = np.flatnonzero(np.abs(dyn) >= threshold)
    if over.size == 0:
        return []
    clusters = np.split(over, np.flatnonzero(np.diff(over) >= gap) + 1)
    return [int(c[np.argmax(np.abs(dyn[c]))]) for c in clusters]


def find_shocks(seat_z, fs: float, *, diff_z=None, t0: float = 0.0, threshold: float = 2.5,
                diff_threshold: float | None = None, min_interval_s: float = 0.5,
                window_s: float = 0.25, lead_max_s: float = 0.3, segments=()) -> ShockTable:
    """The shocks of a record: peaks of the seat's dynamic z above ``threshold``.

    Parameters
    ----------
    seat_z, diff_z : array_like
        Seat (sprung) and differential (unsprung) z acceleration, m/s², same samples; gravity
        may be in them (each record's mean is removed).
    fs : float
        Sample rate, Hz; ``t0`` the time of the first sample, s.
    threshold : float
        |dynamic seat z| a shock reaches, m/s² (default 2.5, about a quarter of g).
    diff_threshold : float, optional
        |dynamic differential z| that counts as the wheel seeing it; default ``threshold``.
    min_interval_s : float
        Samples over the threshold closer than this to the previous one belong to the same
        shock (its peak is the largest of them).
    window_s : float
        Half-width of the window around a peak whose VDV⁴ is the shock's share.
    lead_max_s : float
        How long before the seat's peak the differential's may come to be its cause (the
        suspension's delay is a fraction of the body's 1 Hz period).
    segments : sequence of (name, t_start, t_end)
        Segments in the record's time base; each shock is labelled with the one it falls in.
    """
    a = seat_signal(seat_z, fs)
    if not (threshold > 0 and min_interval_s > 0 and window_s > 0 and lead_max_s >= 0):
        raise AnalysisInputError("threshold, min_interval_s and window_s must be positive")
    dyn = a - a.mean()
    aw = weight(dyn, fs, "Wk")
    a4 = (aw * aw) ** 2
    cum = np.r_[0.0, np.cumsum(a4)]
    total = cum[-1]
    d_dyn = None
    if diff_z is not None:
        d = seat_signal(diff_z, fs)
        if d.size != a.size:
            raise AnalysisInputError("diff_z and seat_z must hold the same samples")
        d_dyn = np.abs(d - d.mean())
    d_thr = threshold if diff_threshold is None else float(diff_threshold)
    half, lead = int(round(window_s * fs)), int(round(lead_max_s * fs))
    events = []
    for i in _pick_peaks(dyn, threshold, max(1, int(round(min_interval_s * fs)))):
        lo, hi = max(0, i - half), min(a.size, i + half + 1)
        share = float((cum[hi] - cum[lo]) / total) if total > 0 else 0.0
        road, lead_s = None, None
        if d_dyn is not None:
            w0 = max(0, i - lead)
            j = w0 + int(np.argmax(d_dyn[w0: i + 1]))
            road = bool(d_dyn[j] >= d_thr and j < i)
            lead_s = (i - j) / fs if road else None
        t = t0 + i / fs
        name = next((str(s[0]) for s in segments if s[1] <= t < s[2]), None)
        events.append(ShockEvent(t_s=t, index=i, peak=float(dyn[i]), vdv_share=share,
                                 road_input=road, lead_s=lead_s, segment=name))
    definition = (f"|seat z − mean| >= {threshold:g} m/s², at least {min_interval_s:g} s apart; "
                  f"VDV share = ∫a_w⁴ (Wk) within ±{window_s:g} s over the record's; road input "
                  f"= differential >= {d_thr:g} m/s² up to {lead_max_s:g} s before the seat")
    return ShockTable(events=tuple(events), threshold=float(threshold),
                      min_interval_s=float(min_interval_s), window_s=float(window_s),
                      lead_max_s=float(lead_max_s), duration_s=a.size / fs, definition=definition)
