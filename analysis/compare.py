"""Is setup B better than setup A? Differences of field-lap metrics with bootstrap intervals.

A setup study drives the same plan (speeds × runs over one route of named segments) once per
suspension setting. Each lap gives the seat's ISO 2631-1 numbers (a_v, a_w per axis, VDV, MTVV,
crest factor; ISO 2631-1 6.3, 6.4, 6.5, 9.1) and the body and wheel peaks; each segment of a lap
gives its own share of them. :func:`compare_setups` takes two setups' tables and returns, per
speed and overall, the difference B − A of every metric with a 95 % interval and a verdict.

Method (stated in every result): the estimate at a speed is the mean over that speed's runs of
the whole-lap value. Its spread comes from a two-level (hierarchical) bootstrap: runs are
resampled with replacement within each setup, and the route's segments are resampled with
replacement inside every resampled run; each resampled run's value is rebuilt from its
segments exactly as the lap's value is built from its samples (a_w² is the duration-weighted
mean of the segments' a_w², ISO 2631-1 6.1 being a time average; VDV⁴ is the sum of the
segments' VDV⁴, 6.3.2 VDV_tot = (Σ VDV_i⁴)^¼, scaled to the lap's duration; MTVV and the peak
are the segments' maxima). When both setups
were driven over the same segment names the same segments are drawn for A and B (a paired
draw: both drove the same stretch of road). The interval is the percentile interval of the
bootstrap differences, shifted to centre on the whole-lap estimate. Peaks (Hz) are lap-level
only: resampled over runs, and the interval widened by one spectral bin. Overall is the mean
over the speeds both setups drove of the per-speed differences, from the same bootstrap draws.

Verdict at 95 %: lower comfort numbers are better, so B is "better" when the whole interval is
below 0, "worse" when above, otherwise "not distinguishable"; peaks are "higher" / "lower".
With fewer than two runs on either side the between-run spread is unknown: "too few runs".
For an undecided difference the runs needed is the number at which the interval, narrowing as
1/√runs at the observed spread, would exclude 0 (an estimate, not a promise).

Examples
--------
>>> import numpy as np
>>> rng = np.random.default_rng(1)
>>> def table(label, level):
...     ms = level ** 2 * (1 + 0.1 * rng.random((4, 8, 3)))
...     return SetupTable.from_segments(label, speed_kmh=[30, 30, 40, 40], run=[1, 2, 1, 2],
...         segment_names=[f"s{i}" for i in range(8)], duration_s=np.full((4, 8), 5.0),
...         mean_square=ms, vdv4=ms[:, :, 2] ** 2 * 5, mtvv=1.2 * np.sqrt(ms[:, :, 2]),
...         peak=3 * np.sqrt(ms[:, :, 2]))
>>> c = compare_setups(table("soft", 0.3), table("hard", 0.4), n_boot=500)
>>> d = c.difference("a_v", None)
>>> d.verdict, d.low > 0
('worse', True)
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Mapping, Sequence

import numpy as np

from analysis.errors import AnalysisInputError

__all__ = ["COMFORT_METRICS", "PEAK_METRICS", "UNITS", "SetupTable", "Difference",
           "Comparison", "compare_setups", "segment_differences", "runs_needed", "METHOD"]

#: Seat metrics where lower is better (ISO 2631-1: a_v 6.5 with k = 1, a_w 6.4, VDV z 6.3.2,
#: MTVV z 6.3.1, crest factor z 6.2.1).
COMFORT_METRICS = ("a_v", "a_w_x", "a_w_y", "a_w_z", "vdv_z", "mtvv_z", "crest_factor_z")
#: Lap-level spectral peaks: the seat's body (sprung) and the differential's wheel (unsprung).
PEAK_METRICS = ("body_hz", "wheel_hz")
UNITS = {"a_v": "m/s²", "a_w_x": "m/s²", "a_w_y": "m/s²", "a_w_z": "m/s²",
         "vdv_z": "m/s^1.75", "mtvv_z": "m/s²", "crest_factor_z": "", "body_hz": "Hz",
         "wheel_hz": "Hz"}
METHOD = ("hierarchical bootstrap: runs resampled within each setup, segments resampled within "
          "each run (paired by segment name when both setups share them), lap values rebuilt "
          "from segments (a_w² duration-weighted, VDV⁴ summed, MTVV and peak maxima); "
          "percentile interval centred on the whole-lap estimate; peaks: runs only, ± one bin")


@dataclass(frozen=True)
class SetupTable:
    """One setup's laps: whole-lap values and their segments' parts.

    Attributes
    ----------
    label : str
        The setup's name (``"field-soft"``, ``"stock"``).
    speed_kmh, run : ndarray (n_laps,)
        Each lap's speed and run number.
    lap_values : dict of str → ndarray (n_laps,)
        Whole-lap values of :data:`COMFORT_METRICS` and :data:`PEAK_METRICS` (NaN if missing).
    segment_names : tuple of str (n_seg,)
        Columns of the segment arrays.
    duration_s : ndarray (n_laps, n_seg)
        Segment durations; NaN where a lap has no such segment.
    mean_square : ndarray (n_laps, n_seg, 3)
        Weighted mean square a_w² of x, y, z (Wd, Wd, Wk) over each segment.
    vdv4, mtvv, peak : ndarray (n_laps, n_seg)
        VDV⁴ of z (m⁴/s⁷), MTVV of z and max |a_w z| over each segment.
    lap_duration_s : ndarray (n_laps,)
        Whole-lap durations (VDV is scaled to them).
    peak_resolution_hz : float
        Bin spacing of the spectra the peaks were read from (0 if unknown).
    """

    label: str
    speed_kmh: np.ndarray
    run: np.ndarray
    lap_values: Mapping[str, np.ndarray]
    segment_names: tuple[str, ...]
    duration_s: np.ndarray = field(repr=False)
    mean_square: np.ndarray = field(repr=False)
    vdv4: np.ndarray = field(repr=False)
    mtvv: np.ndarray = field(repr=False)
    peak: np.ndarray = field(repr=False)
    lap_duration_s: np.ndarray = field(repr=False)
    peak_resolution_hz: float = 0.0

    @classmethod
    def from_segments(cls, label: str, *, speed_kmh, run, segment_names, duration_s,
                      mean_square, vdv4, mtvv, peak, lap_values=None) -> "SetupTable":
        """Build a table; whole-lap values default to those rebuilt from the segments."""
        d = np.asarray(duration_s, float)
        t = cls(label, np.asarray(speed_kmh, float), np.asarray(run, int), {},
                tuple(segment_names), d, np.asarray(mean_square, float), np.asarray(vdv4, float),
                np.asarray(mtvv, float), np.asarray(peak, float), np.nansum(d, axis=1))
        rebuilt = _rebuild(t, np.arange(d.shape[0]), None)
        values = {m: v for m, v in rebuilt.items()}
        values.update({m: np.full(d.shape[0], np.nan) for m in PEAK_METRICS})
        values.update({m: np.asarray(v, float) for m, v in (lap_values or {}).items()})
        return cls(label, t.speed_kmh, t.run, values, t.segment_names, d, t.mean_square,
                   t.vdv4, t.mtvv, t.peak, t.lap_duration_s)

    def laps_at(self, speed_kmh: float) -> np.ndarray:
        """Row indices of the laps driven at ``speed_kmh``."""
        return np.flatnonzero(np.isclose(self.speed_kmh, speed_kmh))


@dataclass(frozen=True)
class Difference:
    """B − A of one metric at one speed (``speed_kmh`` None: overall), with its interval."""

    metric: str
    unit: str
    speed_kmh: float | None
    a: float
    b: float
    difference: float
    relative: float
    low: float
    high: float
    verdict: str
    n_runs_a: int
    n_runs_b: int
    n_segments: int
    paired: bool
    runs_needed: int | None
    segment: str | None = None
    method: str = METHOD

    @property
    def text(self) -> str:
        """One line: "a_v at 30 km/h: +0.052 m/s² (+12 %) [0.031, 0.074], worse"."""
        where = "overall" if self.speed_kmh is None else f"at {self.speed_kmh:g} km/h"
        if self.segment:
            where += f", {self.segment}"
        rel = "" if not math.isfinite(self.relative) else f" ({100 * self.relative:+.1f} %)"
        out = (f"{self.metric} {where}: {self.difference:+.4g} {self.unit}{rel} "
               f"[{self.low:+.4g}, {self.high:+.4g}], {self.verdict}")
        if self.runs_needed is not None and self.verdict in ("not distinguishable",
                                                             "too few runs"):
            out += f" (about {self.runs_needed} runs per setup needed at the observed spread)"
        return out


@dataclass(frozen=True)
class Comparison:
    """Every difference of two setups, and how they were computed."""

    a_label: str
    b_label: str
    speeds_kmh: tuple[float, ...]
    differences: tuple[Difference, ...]
    confidence: float
    n_boot: int
    method: str
    notes: tuple[str, ...] = ()

    def difference(self, metric: str, speed_kmh: float | None,
                   segment: str | None = None) -> Difference:
        """The :class:`Difference` of ``metric`` at ``speed_kmh`` (None: overall)."""
        for d in self.differences:
            if d.metric == metric and d.segment == segment and (
                    d.speed_kmh == speed_kmh or (d.speed_kmh is not None and speed_kmh is not None
                                                 and math.isclose(d.speed_kmh, speed_kmh))):
                return d
        raise KeyError((metric, speed_kmh, segment))


def runs_needed(n_runs: int, half_width: float, difference: float, limit: int = 1000
                ) -> int | None:
    """Runs per setup at which an interval of ``half_width`` with ``n_runs`` would exclude 0.

    The interval narrows as 1/√runs at the observed spread: n' = n · (h / |d|)². None when the
    difference is 0 or more than ``limit`` runs would be needed.

    >>> runs_needed(2, 0.03, 0.01)
    18
    """
    if not (math.isfinite(half_width) and math.isfinite(difference)) or difference == 0:
        return None
    n = math.ceil(max(1, n_runs) * (half_width / abs(difference)) ** 2)
    return n if n <= limit else None


def _rebuild(t: SetupTable, laps: np.ndarray, segs: np.ndarray | None) -> dict:
    """Lap values rebuilt from segments; ``laps`` (..., n) rows, ``segs`` (..., k) columns.

    Shapes broadcast: with ``laps`` (B, n) and ``segs`` (B, k) the result is (B, n) per metric.
    """
    if segs is None:
        segs = np.arange(t.duration_s.shape[1])
    li = np.asarray(laps)[..., :, None]
    si = np.asarray(segs)[..., None, :]
    dur = t.duration_s[li, si]
    ok = np.isfinite(dur)
    dur0 = np.where(ok, dur, 0.0)
    total = dur0.sum(axis=-1)
    ms = np.where(ok[..., None], t.mean_square[li, si], 0.0)
    with np.errstate(invalid="ignore", divide="ignore"):
        axis_ms = (dur0[..., None] * ms).sum(axis=-2) / total[..., None]
        a_w = np.sqrt(axis_ms)
        lap_t = t.lap_duration_s[np.asarray(laps)]
        vdv = (np.where(ok, t.vdv4[li, si], 0.0).sum(axis=-1) * lap_t / total) ** 0.25
        mtvv = np.where(ok, t.mtvv[li, si], -np.inf).max(axis=-1)
        peak = np.where(ok, t.peak[li, si], -np.inf).max(axis=-1)
        return {"a_v": np.sqrt(axis_ms.sum(axis=-1)), "a_w_x": a_w[..., 0],
                "a_w_y": a_w[..., 1], "a_w_z": a_w[..., 2], "vdv_z": vdv, "mtvv_z": mtvv,
                "crest_factor_z": peak / a_w[..., 2]}


def _verdict(metric: str, low: float, high: float) -> str:
    if low > 0:
        return "worse" if metric in COMFORT_METRICS else "higher"
    if high < 0:
        return "better" if metric in COMFORT_METRICS else "lower"
    return "not distinguishable"


def _speed_draws(a: SetupTable, b: SetupTable, speed: float, rng, n_boot: int):
    """Point estimates and bootstrap draws of every metric's B − A at one speed."""
    la, lb = a.laps_at(speed), b.laps_at(speed)
    common = [n for n in a.segment_names if n in b.segment_names
              and np.isfinite(a.duration_s[la, a.segment_names.index(n)]).all()
              and np.isfinite(b.duration_s[lb, b.segment_names.index(n)]).all()]
    paired = len(common) >= 2
    draws, points = {}, {}
    run_a = la[rng.integers(0, la.size, (n_boot, la.size))]
    run_b = lb[rng.integers(0, lb.size, (n_boot, lb.size))]
    if paired:
        ca = np.array([a.segment_names.index(n) for n in common])
        cb = np.array([b.segment_names.index(n) for n in common])
        pick = rng.integers(0, len(common), (n_boot, len(common)))
        seg_a, seg_b = ca[pick], cb[pick]
        ident_a, ident_b = ca, cb
    else:
        na, nb = len(a.segment_names), len(b.segment_names)
        seg_a, seg_b = rng.integers(0, na, (n_boot, na)), rng.integers(0, nb, (n_boot, nb))
        ident_a, ident_b = np.arange(na), np.arange(nb)
    boot_a, boot_b = _rebuild(a, run_a, seg_a), _rebuild(b, run_b, seg_b)
    base_a, base_b = _rebuild(a, la, ident_a), _rebuild(b, lb, ident_b)
    for m in COMFORT_METRICS + PEAK_METRICS:
        va, vb = _nanmean(a.lap_values[m][la]), _nanmean(b.lap_values[m][lb])
        points[m] = (float(va), float(vb))
        if m in COMFORT_METRICS:
            # Shift so the draws centre on the whole-lap estimate (the rebuilt value differs
            # from it by the rounding of segment edges only).
            shift = (vb - np.mean(base_b[m])) - (va - np.mean(base_a[m]))
            draws[m] = boot_b[m].mean(axis=1) - boot_a[m].mean(axis=1) + shift
        else:
            draws[m] = (_nanmean(b.lap_values[m][run_b], axis=1)
                        - _nanmean(a.lap_values[m][run_a], axis=1))
    n_seg = len(common) if paired else min(len(a.segment_names), len(b.segment_names))
    return points, draws, (la.size, lb.size, n_seg, paired)


def _difference(metric, speed, va, vb, draw, n, confidence, widen=0.0) -> Difference:
    n_a, n_b, n_seg, paired = n
    d = vb - va
    alpha = 100 * (1 - confidence) / 2
    finite = draw[np.isfinite(draw)]
    if finite.size == 0 or not math.isfinite(d):
        low = high = float("nan")
        verdict = "not evaluated"
    else:
        lo, hi = np.percentile(finite, [alpha, 100 - alpha])
        low, high = float(lo) - widen, float(hi) + widen
        verdict = _verdict(metric, low, high)
    needed = None
    if verdict in ("not distinguishable",) or min(n_a, n_b) < 2:
        needed = runs_needed(min(n_a, n_b), (high - low) / 2, d)
        if min(n_a, n_b) < 2:
            verdict = "too few runs"
            needed = max(2, needed or 2)
    rel = d / va if va and math.isfinite(va) else float("nan")
    return Difference(metric, UNITS[metric], speed, float(va), float(vb), float(d), float(rel),
                      low, high, verdict, n_a, n_b, n_seg, paired, needed)


def compare_setups(a: SetupTable, b: SetupTable, *, n_boot: int = 2000, confidence: float = 0.95,
                   seed: int = 0, speeds: Sequence[float] | None = None) -> Comparison:
    """Differences B − A per speed and overall, with bootstrap intervals and verdicts.

    Parameters
    ----------
    a, b : SetupTable
        The reference setup and the one compared with it.
    n_boot : int
        Bootstrap resamples (2000 by default: the 2.5 % tails hold 50 draws each).
    confidence : float
        Interval coverage (0.95).
    seed : int
        Seed of the resampling (same inputs and seed, same intervals).
    speeds : sequence of float, optional
        Speeds to compare (default: every speed both setups drove).

    Returns
    -------
    Comparison
    """
    if n_boot < 100:
        raise AnalysisInputError(f"n_boot {n_boot}: use at least 100 bootstrap resamples")
    if not 0.5 < confidence < 1:
        raise AnalysisInputError(f"confidence {confidence!r} must lie between 0.5 and 1")
    common = sorted({float(s) for s in a.speed_kmh}
                    & {float(s) for s in b.speed_kmh}) if speeds is None else list(speeds)
    if not common:
        raise AnalysisInputError(
            f"{a.label} and {b.label} share no lap speed ({_speeds(a)} vs {_speeds(b)} km/h): "
            "nothing to compare; drive the same plan with both setups")
    rng = np.random.default_rng(seed)
    # A peak is known to ± Δf/2 in each setup (a SpectralPeak): a difference of peaks is
    # widened by one bin, so runs that share a bin cannot make it look certain.
    res = max(a.peak_resolution_hz, b.peak_resolution_hz)
    out, per_speed = [], []
    for s in common:
        points, draws, n = _speed_draws(a, b, s, rng, n_boot)
        per_speed.append((points, draws, n))
        for m in COMFORT_METRICS + PEAK_METRICS:
            out.append(_difference(m, s, *points[m], draws[m], n, confidence,
                                   res if m in PEAK_METRICS else 0.0))
    for m in COMFORT_METRICS + PEAK_METRICS:
        va = float(np.mean([p[m][0] for p, _, _ in per_speed]))
        vb = float(np.mean([p[m][1] for p, _, _ in per_speed]))
        draw = np.mean([d[m] for _, d, _ in per_speed], axis=0)
        n_all = (min(n[0] for *_, n in per_speed), min(n[1] for *_, n in per_speed),
                 min(n[2] for *_, n in per_speed), all(n[3] for *_, n in per_speed))
        out.append(_difference(m, None, va, vb, draw, n_all, confidence,
                               res if m in PEAK_METRICS else 0.0))
    notes = [f"{n_boot} bootstrap resamples, seed {seed}; {100 * confidence:g} % intervals",
             f"overall = mean over {len(common)} speed{'s' if len(common) != 1 else ''} "
             f"({', '.join(f'{s:g}' for s in common)} km/h) of the per-speed differences"]
    return Comparison(a.label, b.label, tuple(common), tuple(out), confidence, n_boot, METHOD,
                      tuple(notes))


def segment_differences(a: SetupTable, b: SetupTable, *, confidence: float = 0.95
                        ) -> tuple[Difference, ...]:
    """a_v of B − A per speed × segment name, with a Welch t interval over runs.

    One segment of one run is a single number, so the spread is the between-run spread only
    (Welch–Satterthwaite degrees of freedom); fewer than two runs on either side gives
    "too few runs".
    """
    from scipy import stats

    out = []
    speeds = sorted({float(s) for s in a.speed_kmh} & {float(s) for s in b.speed_kmh})
    names = [n for n in a.segment_names if n in b.segment_names]
    for s in speeds:
        la, lb = a.laps_at(s), b.laps_at(s)
        for name in names:
            va = _segment_a_v(a, la, a.segment_names.index(name))
            vb = _segment_a_v(b, lb, b.segment_names.index(name))
            na, nb = va.size, vb.size
            if na == 0 or nb == 0:
                continue
            ma, mb = float(va.mean()), float(vb.mean())
            d = mb - ma
            if na < 2 or nb < 2:
                low = high = float("nan")
                verdict, needed = "too few runs", 2
            else:
                qa, qb = va.var(ddof=1) / na, vb.var(ddof=1) / nb
                se = math.sqrt(qa + qb)
                dof = (qa + qb) ** 2 / max(qa ** 2 / (na - 1) + qb ** 2 / (nb - 1), 1e-300)
                h = float(stats.t.ppf(0.5 + confidence / 2, dof)) * se if se > 0 else 0.0
                low, high = d - h, d + h
                verdict = _verdict("a_v", low, high)
                needed = (runs_needed(min(na, nb), h, d) if verdict == "not distinguishable"
                          else None)
            out.append(Difference("a_v", UNITS["a_v"], s, ma, mb, d, d / ma if ma else math.nan,
                                  low, high, verdict, na, nb, 1, True, needed, segment=name,
                                  method="Welch t interval over runs"))
    return tuple(out)


def _segment_a_v(t: SetupTable, laps: np.ndarray, col: int) -> np.ndarray:
    """a_v (k = 1) of one segment column in each of ``laps`` (missing segments left out)."""
    ok = np.isfinite(t.duration_s[laps, col])
    return np.sqrt(t.mean_square[laps[ok], col].sum(axis=-1))


def _nanmean(x: np.ndarray, axis=None):
    """Mean of the finite values (NaN, without a warning, when there are none)."""
    x = np.asarray(x, float)
    ok = np.isfinite(x)
    n = ok.sum(axis=axis)
    with np.errstate(invalid="ignore", divide="ignore"):
        return np.where(ok, x, 0.0).sum(axis=axis) / np.where(n > 0, n, np.nan)


def _speeds(t: SetupTable) -> str:
    return ", ".join(f"{s:g}" for s in sorted(set(t.speed_kmh.tolist()))) or "none"
