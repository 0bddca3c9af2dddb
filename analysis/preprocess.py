"""The steps that get an accelerometer record ready for ISO 2631-1: gravity projection, held
samples, sampling jitter, resampling, gap breaks, clipping.

Each step returns a frozen dataclass that says what it found (and therefore what it did), so the
report can say "74 % of rows repeated the previous one; true rate 50 Hz" rather than quietly
evaluating a staircase. :func:`analysis.preparation.prepare` runs them in the order that makes sense:
trim → held samples → resample to a uniform grid → clipping → gravity projection.

Gravity is removed by rotating the sensor frame so that the measured mean acceleration (the
specific force of gravity, "up" for a sensor at rest) becomes +z, then subtracting its magnitude
from the vertical: never by subtracting 9.81 from a tilted axis.

Examples
--------
>>> import numpy as np
>>> g = project_gravity(np.tile([0.0, 1.7, 9.66], (100, 1)))
>>> round(g.tilt_deg, 1), round(g.gravity_magnitude, 2)
(10.0, 9.81)
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from analysis.errors import AnalysisInputError

__all__ = [
    "G0",
    "GravityProjection",
    "project_gravity",
    "HeldSamples",
    "detect_held_samples",
    "SamplingJitter",
    "sampling_jitter",
    "resample_uniform",
    "gap_threshold_s",
    "continuous_breaks",
    "Clipping",
    "detect_clipping",
    "FLAT_TOP_SAMPLES",
    "RAIL_TOLERANCE",
    "sampling_holes",
    "SamplingHoles",
    "HOLE_FACTOR",
]

#: Standard gravity, m/s² (ISO 80000-3).
G0 = 9.80665
_COMMON_RANGES_G = (2.0, 4.0, 8.0, 16.0)


@dataclass(frozen=True)
class GravityProjection:
    """Acceleration in a gravity-aligned frame, gravity removed.

    acceleration : (n, 3) m/s²; z is along the measured gravity direction (up), x and y are the
        sensor's x and y tilted into the horizontal plane (smallest rotation), all without their mean
        along z (the gravity magnitude).
    gravity_vector : mean sensor-frame acceleration (the specific force of gravity), m/s².
    gravity_magnitude : its length, m/s² (≈ 9.81 when the units are right).
    tilt_deg : angle between the sensor's +z and the measured vertical.
    rotation : (3, 3) matrix R with acceleration = (R @ a_sensor.T).T - [0, 0, |g|].
    """

    acceleration: np.ndarray = field(repr=False)
    gravity_vector: tuple[float, float, float]
    gravity_magnitude: float
    tilt_deg: float
    rotation: np.ndarray = field(repr=False)
    method: str = "rotate mean acceleration to +z, subtract its magnitude"


def project_gravity(acc) -> GravityProjection:
    """Rotate a triaxial record so gravity is +z and remove it (see module docstring)."""
    a = np.asarray(acc, dtype=float)
    if a.ndim != 2 or a.shape[1] != 3 or a.shape[0] == 0:
        raise AnalysisInputError(f"gravity projection needs (n, 3) acceleration, got {a.shape}")
    g = a.mean(axis=0)
    mag = float(np.linalg.norm(g))
    if mag == 0 or not np.isfinite(mag):
        raise AnalysisInputError("cannot find gravity: the mean acceleration is zero; is gravity "
                                 "included in the data (it must be, to find the vertical)?")
    u = g / mag
    ez = np.array([0.0, 0.0, 1.0])
    c = float(np.dot(u, ez))
    v = np.cross(u, ez)
    s = float(np.linalg.norm(v))
    if s < 1e-12:
        rot = np.eye(3) if c > 0 else np.diag([1.0, -1.0, -1.0])
    else:
        vx = np.array([[0, -v[2], v[1]], [v[2], 0, -v[0]], [-v[1], v[0], 0]])
        rot = np.eye(3) + vx + vx @ vx * ((1 - c) / (s * s))  # Rodrigues: smallest rotation u → ez
    out = a @ rot.T
    out[:, 2] -= mag
    tilt = math.degrees(math.acos(max(-1.0, min(1.0, c))))
    return GravityProjection(out, (float(g[0]), float(g[1]), float(g[2])), mag, tilt, rot)


@dataclass(frozen=True)
class HeldSamples:
    """Rows that repeat the previous row exactly in every channel (sample-and-hold or duplicates).

    nominal_rate_hz : rows per second. true_rate_hz : distinct updates per second.
    keep : boolean mask of the rows that carry a new value (the first row is always kept).
    """

    n_rows: int
    n_held: int
    fraction: float
    nominal_rate_hz: float
    true_rate_hz: float
    keep: np.ndarray = field(repr=False)


def detect_held_samples(values, t) -> HeldSamples:
    """Find rows equal to the previous row in all columns of ``values`` (n, k)."""
    v = np.asarray(values, dtype=float)
    tt = np.asarray(t, dtype=float)
    v2 = v.reshape(len(v), -1)
    keep = np.ones(len(v2), dtype=bool)
    keep[1:] = np.any(v2[1:] != v2[:-1], axis=1)
    span = float(tt[-1] - tt[0]) if len(tt) > 1 else 0.0
    n_held = int(np.sum(~keep))
    nominal = (len(tt) - 1) / span if span > 0 else float("nan")
    true = (int(np.sum(keep)) - 1) / span if span > 0 else float("nan")
    return HeldSamples(len(v2), n_held, n_held / max(1, len(v2)), nominal, true, keep)


@dataclass(frozen=True)
class SamplingJitter:
    """Statistics of the sample intervals, s; ``irregular`` when the spread exceeds 1 % of dt."""

    dt_median_s: float
    dt_mean_s: float
    dt_std_s: float
    dt_p5_s: float
    dt_p95_s: float
    dt_max_s: float
    n_gaps: int
    n_backwards: int
    irregular: bool

    @property
    def jitter_fraction(self) -> float:
        """Standard deviation of dt relative to its median."""
        return self.dt_std_s / self.dt_median_s if self.dt_median_s > 0 else float("nan")


def sampling_jitter(t) -> SamplingJitter:
    """Sample-interval statistics of a time axis; a gap is an interval over 3 median intervals."""
    tt = np.asarray(t, dtype=float)
    if tt.size < 3:
        raise AnalysisInputError(f"only {tt.size} samples: too few to find the sample rate")
    dt = np.diff(tt)
    med = float(np.median(dt))
    if not med > 0:
        raise AnalysisInputError("the time column does not increase (median interval <= 0); "
                                 "check the time column or give the rate with --fs")
    p5, p95 = (float(q) for q in np.percentile(dt, [5, 95]))
    std = float(np.std(dt))
    irregular = bool(std > 0.01 * med or (p95 - p5) > 0.02 * med)
    return SamplingJitter(med, float(np.mean(dt)), std, p5, p95, float(np.max(dt)),
                          int(np.sum(dt > 3 * med)), int(np.sum(dt <= 0)), irregular)


def resample_uniform(t, values, fs: float, *, method: str = "pchip",
                     max_gap_s: float | None = None) -> tuple[np.ndarray, np.ndarray]:
    """Interpolate ``values`` (n, k) at times ``t`` onto a uniform grid at ``fs``.

    ``method="pchip"`` (default): piecewise cubic Hermite (monotone between samples), which
    cannot overshoot the samples either side of an interval, so a run of lost frames or a
    phone's batch hole is never filled with invented acceleration (a cubic spline across
    3-12 lost frames raised a lap's Wk-weighted peak by 62 % and a_w by 1.9 %; PCHIP by
    0.01 % and 0.35 %). ``method="cubic"``: a cubic spline, closest on a smooth signal sampled
    densely but free to overshoot across holes. ``method="linear"``: straight lines, never
    overshoots, attenuates like sinc²(f·dt).

    Rows with non-increasing time are dropped first (duplicated timestamps of batched loggers).
    With ``max_gap_s``, an interval longer than that is not interpolated: each stretch between such
    gaps gets its own uniform grid and the stretches are joined (the returned time axis then jumps
    over the gap, so nothing is invented). Returns ``(t_uniform, values_uniform)``.
    """
    tt = np.asarray(t, dtype=float)
    v = np.asarray(values, dtype=float).reshape(len(tt), -1)
    if method not in ("cubic", "linear", "pchip"):
        raise AnalysisInputError(f"unknown resampling method {method!r}; use pchip, cubic or "
                                 "linear")
    inc = np.ones(len(tt), dtype=bool)
    inc[1:] = np.diff(tt) > 0
    if not np.all(inc):
        # keep the first of each run of equal timestamps; a time step backwards is dropped too
        running = np.maximum.accumulate(tt)
        inc = np.ones(len(tt), dtype=bool)
        inc[1:] = tt[1:] > running[:-1]
    tt, v = tt[inc], v[inc]
    cuts = np.flatnonzero(np.diff(tt) > max_gap_s) + 1 if max_gap_s else np.array([], int)
    parts_t, parts_v = [], []
    for lo, hi in zip(np.r_[0, cuts], np.r_[cuts, len(tt)]):
        ts, vs = tt[lo:hi], v[lo:hi]
        n = int(math.floor((ts[-1] - ts[0]) * fs + 1e-9)) + 1
        tu = ts[0] + np.arange(n) / fs
        if ts.size < 2:
            parts_t.append(tu)
            parts_v.append(vs[:1])
            continue
        if method == "cubic" and ts.size >= 4:
            from scipy.interpolate import CubicSpline

            vu = CubicSpline(ts, vs, axis=0)(tu)
        elif method == "pchip" and ts.size >= 3:
            from scipy.interpolate import PchipInterpolator

            vu = PchipInterpolator(ts, vs, axis=0)(tu)
        else:
            vu = np.column_stack([np.interp(tu, ts, vs[:, j]) for j in range(vs.shape[1])])
        parts_t.append(tu)
        parts_v.append(vu)
    return np.concatenate(parts_t), np.concatenate(parts_v)


#: An interval longer than this many median intervals is a hole in the sampling (a phone's
#: batch gap, a run of lost frames): nothing was measured inside it.
HOLE_FACTOR = 3.0


@dataclass(frozen=True)
class SamplingHoles:
    """Holes in the sampling: intervals longer than :data:`HOLE_FACTOR` median intervals.

    n_holes, total_s, longest_s : the holes bridged by interpolation (those up to
        ``max_gap_s``; longer gaps are cut out, not bridged). share : their time over the
        time kept (the record's span less the gaps cut out).
    """

    n_holes: int
    total_s: float
    longest_s: float
    share: float
    dt_median_s: float


def sampling_holes(t, *, max_gap_s: float | None = None) -> SamplingHoles:
    """The holes a resampling bridges (see :class:`SamplingHoles`) in increasing times ``t``.

    Examples
    --------
    >>> import numpy as np
    >>> h = sampling_holes(np.r_[np.arange(100), np.arange(110, 200)] * 0.01)
    >>> h.n_holes, round(h.total_s, 2), round(h.share, 3)
    (1, 0.11, 0.055)
    """
    dt = np.diff(np.asarray(t, dtype=float))
    dt = dt[dt > 0]
    if dt.size == 0:
        return SamplingHoles(0, 0.0, 0.0, 0.0, float("nan"))
    med = float(np.median(dt))
    cut = dt > max_gap_s if max_gap_s else np.zeros(dt.size, dtype=bool)
    hole = (dt > HOLE_FACTOR * med) & ~cut
    kept = float(dt[~cut].sum())
    total = float(dt[hole].sum())
    return SamplingHoles(int(hole.sum()), total, float(dt[hole].max()) if hole.any() else 0.0,
                         total / kept if kept > 0 else 0.0, med)


def gap_threshold_s(fs: float) -> float:
    """Longest interval joined as if continuous, s: 10 sample intervals, at least 0.2 s.

    The same threshold :func:`analysis.preparation.prepare` cuts gaps at (a spline across a lost second would invent
    vibration: gaps are never papered over).
    """
    return max(0.2, 10.0 / float(fs))


def continuous_breaks(t, fs: float, *, seq=None, gaps=(), max_gap_s: float | None = None
                      ) -> tuple[int, ...]:
    """Row indices where a new continuous stretch starts (a gap lies just before them).

    A gap is an interval between rows longer than ``max_gap_s`` (default
    :func:`gap_threshold_s`), a jump of the sequence numbers by more frames than that, or a
    recorded gap ``(t_start, t_end)`` (objects with those attributes, or pairs) longer than
    that. Weighting filters run once per stretch, never across a gap.

    Examples
    --------
    >>> import numpy as np
    >>> t = np.r_[np.arange(100), np.arange(200, 300)] / 250.0
    >>> continuous_breaks(t, 250.0)
    (100,)
    """
    tt = np.asarray(t, dtype=float)
    limit = gap_threshold_s(fs) if max_gap_s is None else float(max_gap_s)
    out = set(int(i) + 1 for i in np.flatnonzero(np.diff(tt) > limit))
    if seq is not None:
        sq = np.asarray(seq, dtype=np.int64)
        if sq.shape == tt.shape:
            lost = np.diff(sq) - 1
            out.update(int(i) + 1 for i in np.flatnonzero(lost / float(fs) > limit))
    for g in gaps:
        g0, g1 = (g.t_start, g.t_end) if hasattr(g, "t_start") else g
        if g1 - g0 > limit:
            i = int(np.searchsorted(tt, g1, side="left"))
            if 0 < i < tt.size:
                out.add(i)
    return tuple(sorted(i for i in out if 0 < i < tt.size))


#: Samples at one extreme value, each next to another at it, that make a flat top: 3. A
#: band-limited signal sampled well above its content passes through an extreme in one
#: sample; two equal neighbours happen when the peak falls between samples and both round to
#: the same count; three (one run of 3, or several runs of 2 at the same value) mean the
#: signal stopped moving at that value: the rail.
FLAT_TOP_SAMPLES = 3
#: How close to a common full scale (±2/4/8/16 g) a sample counts as at that rail: 1 %. A
#: phone's or logger's calibrated output sits on the rail within a few counts (a ±2 g MEMS
#: rail read 19.59-19.63 m/s²), while a peak that is not clipped lands anywhere below it.
RAIL_TOLERANCE = 0.01


@dataclass(frozen=True)
class Clipping:
    """Clipping per column: flat tops at the column's extreme, or samples at a sensor's rail.

    clipped : per column, True when :data:`FLAT_TOP_SAMPLES` samples sit exactly at the
        maximum or minimum next to another such sample (a flat top), when that many lie within
        :data:`RAIL_TOLERANCE` of a common full scale (2/4/8/16 g, no range given), or when
        |a| reaches 99.5 % of ``full_scale`` (if known).
    n_clipped : per column, the samples counted as clipped.
    rail_g : per column, the common full scale the clipped samples sit at, or None.
    near_range_g : per column, a common sensor range (2/4/8/16 g) that the peak sits just under
        (within 2 %), or None: "possible clipping" worth a look, not a verdict.
    fraction_clipped : clipped values over all values; share_rows : rows with a clipped
        value in any column over all rows (the share of time at the rail).
    """

    n_at_max: tuple[int, ...]
    n_at_min: tuple[int, ...]
    maximum: tuple[float, ...]
    minimum: tuple[float, ...]
    clipped: tuple[bool, ...]
    near_range_g: tuple[float | None, ...]
    full_scale: float | None
    fraction_clipped: float
    n_clipped: tuple[int, ...] = ()
    rail_g: tuple[float | None, ...] = ()
    share_rows: float = 0.0
    rows: np.ndarray | None = field(default=None, repr=False)


def detect_clipping(values, *, full_scale: float | None = None, gravity: float = G0) -> Clipping:
    """Look for clipping in ``values`` (n, k) in m/s² (pass distinct updates, not held rows).

    Without ``full_scale`` the data say it: a flat top at the column's extreme, or samples at a
    common full scale (see :class:`Clipping`). ``rows`` of the result marks the rows with a
    clipped value (for the share of time and the stretches whose numbers are lower bounds).
    """
    v = np.asarray(values, dtype=float).reshape(len(values), -1)
    mx, mn = v.max(axis=0), v.min(axis=0)
    at_max = (v == mx).sum(axis=0)
    at_min = (v == mn).sum(axis=0)
    clipped, near, counts, rails = [], [], [], []
    rows = np.zeros(v.shape[0], dtype=bool)
    for j in range(v.shape[1]):
        hits, rail_g = _clipped_samples(v[:, j], mx[j], mn[j], full_scale, gravity)
        rows |= hits
        counts.append(int(hits.sum()))
        clipped.append(bool(hits.any()))
        rails.append(rail_g)
        peak_g = max(abs(mx[j]), abs(mn[j])) / gravity
        near.append(next((r for r in _COMMON_RANGES_G if 0.98 * r <= peak_g <= r), None))
    return Clipping(tuple(int(i) for i in at_max), tuple(int(i) for i in at_min),
                    tuple(float(i) for i in mx), tuple(float(i) for i in mn), tuple(clipped),
                    tuple(near), full_scale, sum(counts) / max(1, v.size), tuple(counts),
                    tuple(rails), float(rows.mean()) if rows.size else 0.0, rows)


def _clipped_samples(col: np.ndarray, mx: float, mn: float, full_scale: float | None,
                     gravity: float) -> tuple[np.ndarray, float | None]:
    """The samples of one column at a rail, and the common full scale (g) it is, if one."""
    if mx == mn:
        # A constant column (a dead or unrecorded axis) has no rail to ride: not clipping.
        return np.zeros(col.size, dtype=bool), None
    if full_scale:
        return np.abs(col) >= 0.995 * full_scale, None
    hits = np.zeros(col.size, dtype=bool)
    for extreme in (mx, mn):
        # A flat top: samples at the extreme whose neighbour is at the extreme too (a clipped
        # signal rides the rail for several samples; a peak that merely recurs does not).
        at = col == extreme
        if _flat_samples(at) >= FLAT_TOP_SAMPLES:
            hits |= at
    rail_g = None
    for extreme in (mx, mn):
        # At a common full scale: a calibrated output sits near the rail, not exactly on it.
        r = next((r for r in _COMMON_RANGES_G
                  if abs(abs(extreme) / (r * gravity) - 1.0) <= RAIL_TOLERANCE), None)
        if r is None:
            continue
        at = (np.abs(np.abs(col) / (r * gravity) - 1.0) <= RAIL_TOLERANCE) & (
            np.sign(col) == np.sign(extreme))
        if int(at.sum()) >= FLAT_TOP_SAMPLES:
            hits |= at
            rail_g = r
    return hits, rail_g


def _flat_samples(at: np.ndarray) -> int:
    """Number of True samples with a True neighbour."""
    nb = np.zeros_like(at)
    nb[1:] |= at[:-1]
    nb[:-1] |= at[1:]
    return int(np.sum(at & nb))
