"""The route's segments found from the vehicle's own motion, and reconciled with the helper's marks.

On a lap driven at a steady speed v the seat sensor carries the route in its slow components:

* in a curve of radius R the lateral specific force is v²/R (y, positive to the left), so a curve
  is a stretch of low-passed lateral acceleration away from its straight-line level, turning left
  when positive, with R = v²/|a_y|;
* on a grade the gravity vector tilts towards x by the slope angle θ = atan(grade): the tilt of
  the low-passed (x, z) pair from its level-road direction gives the grade, positive uphill;
* straights are what lies between.

A feature is a run where the low-passed signal stays over a threshold (with hysteresis) for a
minimum duration; each edge is then placed where the signal crosses half of the run's plateau
(the middle of the transition, so a symmetric clothoid ramp puts it at the geometric boundary).
The low-pass is zero-phase (forward-backward Butterworth), so it delays no edge. A curve and a
grade that share most of their span are one feature (an uphill turn).

The assumptions, shown with each proposal: steady speed (a speed change reads as a grade on x, no
distinction is possible without a speed signal), the straights are the larger part of the lap
(the level is the lap's median), the sensor axes follow the vehicle (x forward, y left, z up) and
the body roll in curves is small.

:func:`reconcile` pairs the proposed boundaries with the helper's marks one to one (nearest first,
within a window) and reports each mark late or early by more than 1 s, each boundary no mark was
pressed for (missed) and each mark no boundary explains (extra); :attr:`Reconciliation.accepted`
is the list of marks that accepting the proposal would write.

Examples
--------
>>> import numpy as np
>>> fs, v = 50.0, 30 / 3.6
>>> t = np.arange(int(60 * fs)) / fs
>>> seat = np.zeros((t.size, 3)); seat[:, 2] = 9.81
>>> seat[(t >= 20) & (t < 30), 1] = v * v / 40      # a left curve of R = 40 m from 20 to 30 s
>>> p = find_segments(seat, fs, speed_kmh=30)
>>> [(s.kind, round(s.t_start), round(s.t_end)) for s in p.segments]
[('straight', 0, 20), ('left curve', 20, 30), ('straight', 30, 60)]
>>> round(p.segments[1].radius_m)
40
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from analysis.errors import AnalysisInputError

__all__ = [
    "SEGMENT_ASSUMPTIONS",
    "ProposedSegment",
    "SegmentProposal",
    "MarkCheck",
    "Reconciliation",
    "find_segments",
    "reconcile",
    "boundary_accuracy",
]

SEGMENT_ASSUMPTIONS = (
    "steady lap speed: a speed change reads as a grade (no speed signal to tell them apart)",
    "straights are most of the lap: the level road and straight line are the lap's median",
    "sensor axes follow the vehicle: x forward, y left, z up; body roll in curves is small",
    "edges at half the feature's plateau, after a zero-phase low-pass",
)


@dataclass(frozen=True)
class ProposedSegment:
    """One stretch of the lap as the motion shows it.

    kind : "straight", "left curve", "right curve", "uphill", "downhill", "uphill turn" or
        "downhill turn" (a grade that is also a curve).
    t_start, t_end : s, in the record's time base.
    direction : "left", "right" or None; ``radius_m`` = v²/|a_y| (None when straight or the
        speed is unknown); ``lateral`` the median lateral acceleration, m/s²; ``grade`` the median
        grade (rise over run).
    """

    kind: str
    t_start: float
    t_end: float
    direction: str | None = None
    radius_m: float | None = None
    lateral: float = 0.0
    grade: float = 0.0

    @property
    def label(self) -> str:
        """A short description: "left curve R 40 m", "uphill 6.0 %", "straight"."""
        parts = [self.kind]
        if self.radius_m is not None:
            parts.append(f"R {self.radius_m:.0f} m")
        if "hill" in self.kind:
            parts.append(f"{100 * self.grade:+.1f} %")
        return " ".join(parts)


@dataclass(frozen=True)
class SegmentProposal:
    """The segments of one lap found from its motion, with the settings that found them."""

    segments: tuple[ProposedSegment, ...]
    speed_kmh: float | None
    lateral_threshold: float
    grade_threshold: float
    cutoff_hz: float
    min_duration_s: float
    assumptions: tuple[str, ...] = SEGMENT_ASSUMPTIONS

    @property
    def boundaries(self) -> tuple[float, ...]:
        """Start times of every segment after the first (the lap's start is no boundary)."""
        return tuple(s.t_start for s in self.segments[1:])

    @property
    def features(self) -> tuple[ProposedSegment, ...]:
        """The curves and hills (every segment but the straights)."""
        return tuple(s for s in self.segments if s.kind != "straight")


def _lowpass(x: np.ndarray, fs: float, cutoff_hz: float) -> np.ndarray:
    from scipy.signal import butter, sosfiltfilt

    sos = butter(4, cutoff_hz, fs=fs, output="sos")
    # Edges padded with the record's own ends reflected (sosfiltfilt's odd padding).
    return sosfiltfilt(sos, x, axis=0, padlen=min(x.shape[0] - 1, int(3 * fs / cutoff_hz)))


def _runs(mask: np.ndarray) -> list[tuple[int, int]]:
    """(start, stop) index pairs of the True runs of ``mask`` (stop exclusive)."""
    edges = np.flatnonzero(np.diff(np.r_[0, mask.astype(np.int8), 0]))
    return list(zip(edges[::2].tolist(), edges[1::2].tolist()))


def _features(signal: np.ndarray, fs: float, high: float, min_n: int
              ) -> list[tuple[int, int, float]]:
    """Runs where |signal| stays over ``high`` (entered at ``high``, left under ``high``/2),
    one sign each, at least ``min_n`` samples long; edges at half the run's plateau.

    Returns (start, stop, plateau) with the plateau signed (the run's median).
    """
    out = []
    for sign in (1.0, -1.0):
        s = sign * signal
        for i0, i1 in _runs(s >= high / 2):
            if i1 - i0 < min_n or s[i0:i1].max() < high:
                continue
            core = s[i0:i1][s[i0:i1] >= high]
            plateau = float(np.median(core))
            # Edges where the signal crosses half the plateau: the middle of the transition
            # (a clothoid's ramp) is the boundary of the stretch.
            half = plateau / 2
            inside = np.flatnonzero(s[i0:i1] >= half)
            a, b = i0 + int(inside[0]), i0 + int(inside[-1]) + 1
            if b - a >= min_n:
                out.append((a, b, sign * plateau))
    return sorted(out)


def _merge(curves, hills):
    """Curves and hills as one feature list: a pair sharing most of the shorter span is one."""
    merged, used = [], set()
    for c in curves:
        best = None
        for j, h in enumerate(hills):
            overlap = min(c[1], h[1]) - max(c[0], h[0])
            if j not in used and overlap > 0.5 * min(c[1] - c[0], h[1] - h[0]):
                best = j
                break
        if best is None:
            merged.append((c[0], c[1], c[2], 0.0))
        else:
            used.add(best)
            h = hills[best]
            merged.append(((c[0] + h[0]) // 2, (c[1] + h[1]) // 2, c[2], h[2]))
    merged += [(h[0], h[1], 0.0, h[2]) for j, h in enumerate(hills) if j not in used]
    merged.sort()
    # Overlaps left (a hill starting inside a curve): the earlier ends where the later begins.
    out = []
    for f in merged:
        if out and f[0] < out[-1][1]:
            prev = out[-1]
            out[-1] = (prev[0], f[0], prev[2], prev[3])
        out.append(f)
    return [f for f in out if f[1] > f[0]]


def _build(features, raw_lateral: np.ndarray, raw_tilt: np.ndarray, fs: float, t0: float,
           min_n: int, v: float | None) -> list[ProposedSegment]:
    """The lap's segments: the features with their kinds and values, straights between."""
    n = raw_lateral.size
    segments, at = [], 0
    for i0, i1, lat, gr in features:
        if i0 - at >= min_n or (i0 > at and at > 0):
            segments.append(ProposedSegment("straight", t0 + at / fs, t0 + i0 / fs))
        elif i0 > at:
            i0 = at  # a sliver before the first feature is the feature (edge of the lap)
        mid = slice(i0 + (i1 - i0) // 4, i1 - (i1 - i0) // 4 + 1)
        # The found sign stands if the raw median disagrees (a noisy, barely-there feature).
        if lat:
            raw = float(np.median(raw_lateral[mid]))
            lat = raw if raw * lat > 0 else lat
        if gr:
            raw = float(np.tan(np.median(raw_tilt[mid])))
            gr = raw if raw * gr > 0 else gr
        if n - i1 < min_n:
            i1 = n  # likewise after the last one
        direction = None if lat == 0 else ("left" if lat > 0 else "right")
        if gr:
            kind = ("uphill" if gr > 0 else "downhill") + (" turn" if direction else "")
        else:
            kind = f"{direction} curve"
        radius = v * v / abs(lat) if (v and lat) else None
        segments.append(ProposedSegment(kind, t0 + i0 / fs, t0 + i1 / fs, direction, radius,
                                        float(lat), float(gr)))
        at = i1
    if at < n:
        segments.append(ProposedSegment("straight", t0 + at / fs, t0 + n / fs))
    return segments


def find_segments(seat, fs: float, *, speed_kmh: float | None = None, t0: float = 0.0,
                  lateral_threshold: float = 0.3, grade_threshold: float = 0.025,
                  cutoff_hz: float = 0.4, min_duration_s: float = 1.0) -> SegmentProposal:
    """Propose a lap's segments from the seat sensor's motion.

    Parameters
    ----------
    seat : array_like, (n, 3)
        Seat x (forward), y (left), z (up) acceleration, m/s², gravity included, uniform at ``fs``.
    fs : float
        Sample rate, Hz; ``t0`` the time of the first sample, s.
    speed_kmh : float, optional
        The lap's steady speed (the test plan's), for the radius v²/|a_y|.
    lateral_threshold : float
        |a_y| a curve reaches, m/s² (0.3 m/s²: R = 100 m at 20 km/h).
    grade_threshold : float
        |grade| a hill reaches (2.5 %).
    cutoff_hz : float
        The low-pass that keeps the route and drops the ride (the body's bounce is near 1 Hz).
    min_duration_s : float
        The shortest feature, s.
    """
    a = np.asarray(seat, dtype=float)
    if a.ndim != 2 or a.shape[1] != 3:
        raise AnalysisInputError(f"seat has shape {a.shape}; expected (n, 3) x, y, z")
    if not (np.isfinite(fs) and fs > 0):
        raise AnalysisInputError(f"sample rate {fs!r} is not a positive number")
    if not np.all(np.isfinite(a)):
        raise AnalysisInputError("seat samples hold NaN/inf; clean or trim the record")
    if a.shape[0] < 4 * min_duration_s * fs or a.shape[0] < 3 * fs / cutoff_hz:
        raise AnalysisInputError(f"the lap is {a.shape[0] / fs:.3g} s long; finding segments "
                                 f"needs at least {max(4 * min_duration_s, 3 / cutoff_hz):g} s")
    if speed_kmh is not None and not speed_kmh > 0:
        raise AnalysisInputError(f"speed {speed_kmh!r} km/h: give the lap's positive speed")
    slow = _lowpass(a, fs, cutoff_hz)
    lateral = slow[:, 1] - np.median(slow[:, 1])
    tilt = np.arctan2(slow[:, 0], slow[:, 2])
    grade = np.tan(tilt - np.median(tilt))
    min_n = max(1, int(round(min_duration_s * fs)))
    curves = _features(lateral, fs, lateral_threshold, min_n)
    hills = _features(grade, fs, grade_threshold, min_n)
    # The plateau values from the unfiltered samples of each feature's middle half: a short
    # curve at speed is shorter than the low-pass's response, whose plateau reads low.
    raw_lateral = a[:, 1] - np.median(slow[:, 1])
    raw_tilt = np.arctan2(a[:, 0], a[:, 2]) - np.median(tilt)
    segments = _build(_merge(curves, hills), raw_lateral, raw_tilt, fs, t0, min_n,
                      speed_kmh / 3.6 if speed_kmh else None)
    return SegmentProposal(segments=tuple(segments), speed_kmh=speed_kmh,
                           lateral_threshold=float(lateral_threshold),
                           grade_threshold=float(grade_threshold), cutoff_hz=float(cutoff_hz),
                           min_duration_s=float(min_duration_s))


@dataclass(frozen=True)
class MarkCheck:
    """One boundary or mark after reconciliation.

    status : "ok" (within ``late_s``), "late" / "early" (more than ``late_s`` after / before the
        boundary), "missed" (a boundary with no mark) or "extra" (a mark with no boundary).
    delay_s : mark time − boundary time, s, when both exist.
    """

    status: str
    boundary_t: float | None
    mark_t: float | None
    mark_name: str | None
    segment: str | None
    delay_s: float | None


@dataclass(frozen=True)
class Reconciliation:
    """Marks checked against a proposal; ``accepted`` the (name, t) marks accepting it writes."""

    checks: tuple[MarkCheck, ...]
    accepted: tuple[tuple[str, float], ...]
    late_s: float
    window_s: float

    def count(self, status: str) -> int:
        """How many checks have ``status``."""
        return sum(1 for c in self.checks if c.status == status)


def reconcile(proposal: SegmentProposal, marks, *, late_s: float = 1.0,
              window_s: float = 3.0) -> Reconciliation:
    """Check the helper's marks against the proposed segments.

    Parameters
    ----------
    proposal : SegmentProposal
    marks : sequence of (name, t)
        The helper's segment marks in the record's time base (each names the segment it starts).
    late_s : float
        A mark further than this from its boundary is late (after) or early (before).
    window_s : float
        The furthest a mark may be from a boundary to belong to it.

    The lap's start is a boundary too (a mark is expected there). Pairs are made one to one,
    by the smallest time difference first (an assignment, so two marks never share a boundary).
    """
    from scipy.optimize import linear_sum_assignment

    starts = [s.t_start for s in proposal.segments]
    marks = sorted(((str(n), float(t)) for n, t in marks), key=lambda m: m[1])
    pairs: dict[int, int] = {}
    if starts and marks:
        cost = np.abs(np.subtract.outer(np.array(starts), np.array([t for _, t in marks])))
        big = 1e6
        rows, cols = linear_sum_assignment(np.where(cost <= window_s, cost, big))
        pairs = {int(r): int(c) for r, c in zip(rows, cols) if cost[r, c] <= window_s}
    checks, accepted = [], []
    for i, seg in enumerate(proposal.segments):
        j = pairs.get(i)
        if j is None:
            checks.append(MarkCheck("missed", seg.t_start, None, None, seg.label, None))
            accepted.append((seg.label, seg.t_start))
            continue
        name, t = marks[j]
        d = t - seg.t_start
        status = "ok" if abs(d) <= late_s else ("late" if d > 0 else "early")
        checks.append(MarkCheck(status, seg.t_start, t, name, seg.label, d))
        accepted.append((name, seg.t_start))
    matched = set(pairs.values())
    checks += [MarkCheck("extra", None, t, name, None, None)
               for j, (name, t) in enumerate(marks) if j not in matched]
    checks.sort(key=lambda c: c.boundary_t if c.boundary_t is not None else c.mark_t)
    return Reconciliation(checks=tuple(checks), accepted=tuple(accepted), late_s=float(late_s),
                          window_s=float(window_s))


def boundary_accuracy(proposed, truth, *, tol_s: float = 1.0) -> float:
    """Share of the ``proposed`` boundary times within ``tol_s`` of a ``truth`` one (0-1; 1 when
    nothing is proposed and nothing is true)."""
    p = np.asarray(list(proposed), dtype=float)
    q = np.asarray(list(truth), dtype=float)
    if p.size == 0:
        return 1.0 if q.size == 0 else 0.0
    if q.size == 0:
        return 0.0
    return float(np.mean(np.min(np.abs(np.subtract.outer(p, q)), axis=1) <= tol_s))
