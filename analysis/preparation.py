"""The one preparation of a recording: trim, held samples, uniform grid, clipping, gravity.

:func:`prepare` runs the steps of :mod:`analysis.preprocess` in the order that makes sense:
trim -> held samples -> resample to a uniform grid -> clipping -> gravity projection, and
returns a :class:`PreparedRecord` that says what it found and did. Irregular or batched
samples and short runs of lost frames are interpolated with PCHIP, which cannot overshoot
the samples either side (no invented acceleration); gaps longer than
:func:`analysis.preprocess.gap_threshold_s` are cut out, never interpolated, and
:attr:`PreparedRecord.breaks` marks where each gap-free stretch starts.

Examples
--------
>>> import numpy as np
>>> rng = np.random.default_rng(0)
>>> seat = rng.normal(scale=0.2, size=(2500, 3)) + [0.0, 1.7, 9.66]
>>> rec = prepare({"seat": seat}, t=np.arange(2500) / 250.0)
>>> rec.fs, round(rec.gravity["seat"].tilt_deg), rec.breaks
(250.0, 10, ())
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from analysis.errors import AnalysisInputError
from analysis.preprocess import (FLAT_TOP_SAMPLES, G0, HOLE_FACTOR, RAIL_TOLERANCE, HeldSamples,
                                 SamplingHoles, SamplingJitter, continuous_breaks,
                                 detect_clipping, detect_held_samples, gap_threshold_s,
                                 project_gravity, resample_uniform, sampling_holes,
                                 sampling_jitter)

__all__ = ["PreparedRecord", "GravityCalibration", "ClippedSamples", "prepare",
           "CALIBRATION_TOLERANCE"]

#: A static gravity further than this from 1 g is a sensor gain (or units) problem worth a
#: warning: every amplitude (a_w, a_v, VDV) is off by the same factor. 2 % is outside the
#: spread a vehicle's mean horizontal acceleration over a lap adds (under 0.5 %) and inside the
#: MPU-6050's ±3 % sensitivity tolerance.
CALIBRATION_TOLERANCE = 0.02


@dataclass(frozen=True)
class GravityCalibration:
    """One sensor's static gravity against 1 g, and the gain that would make it 1 g.

    factor : 9.80665 / gravity_m_s2, the scale ``--calibrate-gravity`` applies; applied :
        whether it was applied (every amplitude of the sensor then scales by it).
    """

    gravity_m_s2: float
    factor: float
    applied: bool

    @property
    def off(self) -> bool:
        """True when the gravity is more than :data:`CALIBRATION_TOLERANCE` from 1 g."""
        return abs(self.gravity_m_s2 / G0 - 1.0) > CALIBRATION_TOLERANCE


@dataclass(frozen=True)
class ClippedSamples:
    """Where one sensor's clipped samples lie, for the laps and segments that hold them.

    t : time of each clipped sample (s, the time base of the recorded rows, as
        :attr:`PreparedRecord.t` and the laps); weight_s : the time each stands for (half the
        intervals either side, a hole counted as at most 3 median intervals), so that a sum
        over a lap is the lap's clipped time, also on irregular rows.
    """

    sensor: str
    t: np.ndarray = field(repr=False)
    weight_s: np.ndarray = field(repr=False)

    def within(self, t_start: float, t_end: float) -> tuple[int, float]:
        """``(samples, seconds)`` clipped with ``t_start <= t < t_end``."""
        i0, i1 = np.searchsorted(self.t, (t_start, t_end), side="left")
        return int(i1 - i0), float(self.weight_s[i0:i1].sum())


@dataclass(frozen=True)
class PreparedRecord:
    """A record on a uniform grid, gravity removed, with everything that was found on the way.

    channels : name → (n, 3) gravity-aligned dynamic acceleration (x, y horizontal; z vertical).
    raw_channels : name → (n, 3) the same samples before the gravity projection (sensor frame).
    gravity : name → GravityProjection (without the arrays' copies elsewhere).
    notes : plain sentences of what was done; warnings : sentences a user must read.
    """

    fs: float
    t: np.ndarray = field(repr=False)
    channels: dict = field(repr=False)
    raw_channels: dict = field(repr=False)
    gravity: dict = field(repr=False)
    held: HeldSamples | None
    jitter: SamplingJitter | None
    clipping: dict
    resampled: bool
    trimmed_s: tuple[float, float]
    notes: tuple[str, ...]
    warnings: tuple[str, ...]
    #: Rows of ``t`` where a new gap-free stretch starts (:func:`continuous_breaks` of the grid
    #: and the recorded gaps): no weighting filter and no Welch segment runs across them.
    breaks: tuple[int, ...] = ()
    #: name → :class:`GravityCalibration` of each sensor (its gravity check, and its gain if
    #: ``calibrate_gravity``).
    calibration: dict = field(default_factory=dict)
    #: Holes in the sampling bridged by the resampling (None when the rows were not resampled).
    holes: SamplingHoles | None = None
    #: (start, end) in s from the record's start of each stretch with clipped samples.
    clipped_spans: tuple = ()
    #: name → :class:`ClippedSamples` of each sensor with clipped samples (laps and segments
    #: count theirs from it: :func:`analysis.stretch_clipping.clipping_in`).
    clipped: dict = field(default_factory=dict)


def prepare(channels: dict, *, t=None, fs: float | None = None, start_s: float | None = None,
            end_s: float | None = None, drop_held: bool = True,
            full_scale: float | None = None, min_duration_s: float = 1.0,
            gaps=(), calibrate_gravity: bool = False) -> PreparedRecord:
    """Trim, de-hold, resample, check clipping and project gravity for one or more sensors.

    Parameters
    ----------
    channels : dict
        Sensor name → (n, 3) acceleration in m/s², gravity included, all on the same rows.
    t : array_like, optional
        Time of each row in s. Needed unless ``fs`` is given (then rows are taken as uniform).
    fs : float, optional
        The sample rate if the rows are uniform (no time column), or the rate to resample to.
    start_s, end_s : float, optional
        Keep only ``start_s <= t - t[0] <= end_s``.
    drop_held : bool
        Treat rows that repeat the previous row in every channel as held, not as samples, when they
        are more than 1 % of the rows (then the record is resampled at the true update rate).
    full_scale : float or dict, optional
        Sensor range in m/s² (or sensor name → range), to detect clipping at the rail.
    min_duration_s : float
        Reject records shorter than this after trimming (1 s running r.m.s.).
    gaps : sequence
        Recorded gaps ``(t_start, t_end)`` (or objects with those attributes): the stretches
        either side are never joined (:attr:`PreparedRecord.breaks`).
    calibrate_gravity : bool
        Scale each sensor so that its static gravity is 1 g (an uncalibrated gain scales every
        amplitude); the factor per sensor is in :attr:`PreparedRecord.calibration`.
    """
    names, arrs, tt = _validated(channels, t, fs)
    notes: list[str] = []
    warnings: list[str] = []
    t0 = float(tt[0])
    lo, tt, arrs = _trimmed(tt, arrs, start_s, end_s, notes)
    both = np.hstack(arrs)
    held = detect_held_samples(both, tt)
    dehold = drop_held and held.fraction > 0.01
    if dehold:
        tt, both = _without_held(held, tt, both, notes, warnings)
    jitter = sampling_jitter(tt)
    if t is None and not dehold:
        fs_out, tu, vu, resampled = float(fs), tt, both, False
    else:
        fs_out, tu, vu, resampled = _on_grid(tt, both, jitter, fs, dehold, notes, warnings, t0)
    if fs_out < 5.0:
        raise AnalysisInputError(
            f"the sample rate comes out as {fs_out:.3g} Hz, far too slow for ride vibration; is the "
            f"time column in other units (ms, µs)? give the rate with --fs")
    if tu.size / fs_out < min_duration_s:
        raise AnalysisInputError(
            f"record is {tu.size / fs_out:.3g} s long; at least {min_duration_s:g} s is needed for "
            f"the 1 s running r.m.s. (ISO 2631-1 6.3.1); use a longer record or wider --start/--end")
    out_raw, out_dyn, grav, clip, cal, where = {}, {}, {}, {}, {}, {}
    spans = []
    for i, k in enumerate(names):
        raw = vu[:, 3 * i:3 * i + 3]
        scale = full_scale.get(k) if isinstance(full_scale, dict) else full_scale
        clip[k] = detect_clipping(both[:, 3 * i:3 * i + 3], full_scale=scale)
        warnings.extend(_clipping_warnings(k, clip[k], tt, t0))
        spans += _spans(clip[k].rows, tt, t0)
        if any(clip[k].clipped):
            rows = np.flatnonzero(clip[k].rows)
            rows = rows[np.argsort(tt[rows], kind="stable")]
            where[k] = ClippedSamples(k, tt[rows], _sample_weights(tt)[rows])
        gp = project_gravity(raw)
        cal[k] = GravityCalibration(gp.gravity_magnitude, G0 / gp.gravity_magnitude,
                                    calibrate_gravity)
        if calibrate_gravity:
            raw = raw * cal[k].factor
            gp = project_gravity(raw)
        grav[k], out_raw[k], out_dyn[k] = gp, raw, gp.acceleration
        _gravity_lines(k, cal[k], gp, notes, warnings)
    holes = _holes(tt, fs_out, warnings) if resampled else None
    return PreparedRecord(fs_out, tu, out_dyn, out_raw, grav, held, jitter, clip, resampled,
                          (lo, float(tu[-1] - t0)), tuple(notes), tuple(warnings),
                          continuous_breaks(tu, fs_out, gaps=gaps), cal, holes,
                          tuple(_merged(spans)), where)


def _gravity_lines(k: str, cal: GravityCalibration, gp, notes: list, warnings: list) -> None:
    """The sensor's gravity as a note; more than 2 % from 1 g a warning with the factor."""
    g = cal.gravity_m_s2
    notes.append(f"{k}: gravity {gp.gravity_magnitude:.3f} m/s² ({gp.gravity_magnitude / G0:.3f} "
                 f"g), tilt {gp.tilt_deg:.1f}°, removed by projection on the measured vertical")
    if cal.applied:
        notes.append(f"{k}: scaled by {cal.factor:.4f} so that its static gravity "
                     f"{g:.3f} m/s² ({g / G0:.3f} g) is 1 g (--calibrate-gravity)")
    elif cal.off:
        pct = 100 * (g / G0 - 1.0)
        warnings.append(
            f"{k}: static gravity {g:.3f} m/s² is {pct:+.1f} % from 1 g (9.80665 m/s²): the "
            f"sensor's gain is off, and a_w, a_v, VDV and peaks are {abs(pct):.1f} % "
            f"{'high' if pct > 0 else 'low'} with it; --calibrate-gravity scales it by "
            f"{cal.factor:.4f}")


def _holes(tt, fs_out: float, warnings: list) -> SamplingHoles:
    """The holes the resampling bridged, with a warning when there are any."""
    holes = sampling_holes(tt, max_gap_s=gap_threshold_s(fs_out))
    if holes.n_holes:
        # Nothing was measured inside a hole: PCHIP draws a smooth line across it, so the
        # vibration there is missing, never invented.
        warnings.append(
            f"{100 * holes.share:.1f} % of the time lies inside {holes.n_holes} holes in the "
            f"sampling (intervals over {HOLE_FACTOR:g}× the median {1e3 * holes.dt_median_s:.2f}"
            f" ms; {holes.total_s:.2f} s in all, longest {1e3 * holes.longest_s:.0f} ms), "
            f"bridged without vibration: a_w, VDV and peaks are lower bounds there")
    return holes


def _spans(rows, tt, t0: float) -> list:
    """(start, end) s from the record's start of each run of marked rows."""
    if rows is None or not rows.any():
        return []
    idx = np.flatnonzero(rows)
    cuts = np.flatnonzero(np.diff(idx) > 1)
    return [(float(tt[idx[a]] - t0), float(tt[idx[b]] - t0))
            for a, b in zip(np.r_[0, cuts + 1], np.r_[cuts, idx.size - 1])]


def _merged(spans: list) -> list:
    """Spans sorted and joined where they overlap or touch."""
    out: list = []
    for a, b in sorted(spans):
        if out and a <= out[-1][1]:
            out[-1] = (out[-1][0], max(out[-1][1], b))
        else:
            out.append((a, b))
    return out


def _validated(channels: dict, t, fs) -> tuple[list, list, np.ndarray]:
    """Sensor names, their (n, 3) arrays and the row times, checked."""
    if not channels:
        raise AnalysisInputError("no acceleration columns to evaluate")
    names = list(channels)
    arrs = [np.asarray(channels[k], dtype=float) for k in names]
    n = arrs[0].shape[0]
    for k, a in zip(names, arrs):
        if a.ndim != 2 or a.shape[1] != 3 or a.shape[0] != n:
            raise AnalysisInputError(f"{k}: expected (n, 3) acceleration like the others, "
                                     f"got {a.shape}")
        if not np.all(np.isfinite(a)):
            bad = int(np.sum(~np.isfinite(a)))
            raise AnalysisInputError(f"{k}: {bad} values are NaN or empty; fix the file or trim "
                                     f"with --start/--end")
    if t is None:
        if not fs:
            raise AnalysisInputError("no time column and no sample rate: give the rate with --fs")
        tt = np.arange(n) / float(fs)
    else:
        tt = np.asarray(t, dtype=float)
        if tt.shape != (n,) or not np.all(np.isfinite(tt)):
            raise AnalysisInputError("the time column has missing or non-numeric values")
    if n == 0:
        raise AnalysisInputError("only 0 samples: nothing to evaluate")
    return names, arrs, tt


def _trimmed(tt, arrs, start_s, end_s, notes: list) -> tuple[float, np.ndarray, list]:
    """Rows with ``start_s <= t - t[0] <= end_s``; the start kept, for the record's span."""
    rel = tt - float(tt[0])
    lo = 0.0 if start_s is None else float(start_s)
    # The latest time, not the last row's: a log whose clock steps back must not be cut short.
    hi = float(rel.max()) if end_s is None else float(end_s)
    sel = (rel >= lo - 1e-12) & (rel <= hi + 1e-12)
    if start_s is not None or end_s is not None:
        notes.append(f"trimmed to {lo:g}-{hi:g} s")
    tt = tt[sel]
    if tt.size < 3:
        raise AnalysisInputError(f"only {tt.size} samples left (after trimming): nothing to "
                                 f"evaluate; check --start/--end")
    return lo, tt, [a[sel] for a in arrs]


def _without_held(held: HeldSamples, tt, both, notes: list, warnings: list):
    """The rows that carry a new value (sample-and-hold or duplicated rows dropped)."""
    if held.fraction > 0.2:
        warnings.append(
            f"{100 * held.fraction:.1f} % of rows repeat the previous row exactly "
            f"(sample and hold): logged at {held.nominal_rate_hz:.1f} Hz, the sensor updated "
            f"at about {held.true_rate_hz:.1f} Hz; evaluated at the true rate")
    else:
        notes.append(f"{100 * held.fraction:.1f} % of rows repeat the previous row exactly; "
                     f"dropped as duplicates (true rate {held.true_rate_hz:.1f} Hz)")
    tt, both = tt[held.keep], both[held.keep]
    if tt.size < 3:
        raise AnalysisInputError("the signal is constant (every row repeats the first): no "
                                 "vibration was recorded; check the sensor or the columns")
    return tt, both


def _native_rate(tt, jitter: SamplingJitter, warnings: list) -> float:
    """The rate of distinct samples, gaps (> 3 median intervals) left out."""
    dts = np.diff(tt)
    back = dts[dts < 0]
    if back.size:
        # A clock reset or several logs in one file; the resampler keeps time increasing.
        warnings.append(f"the time column steps back {back.size} "
                        f"time{'s' if back.size != 1 else ''} (largest "
                        f"{-back.min():.3g} s back): rows earlier than a time already seen "
                        f"are dropped; if the file joins several logs, split it")
    if jitter.dt_p95_s - jitter.dt_p5_s <= 0.02 * jitter.dt_median_s:
        # A sample clock with a few lost frames (CRC errors, a radio dropout): the intervals
        # sit on the grid, and one 8 or 12 ms interval would pull a mean down; the grid's
        # own interval is the median.
        return _nice_rate(1.0 / jitter.dt_median_s)
    return _nice_rate(1.0 / float(np.mean(dts[(dts > 0) & (dts <= 3 * jitter.dt_median_s)])))


def _on_grid(tt, both, jitter: SamplingJitter, fs, dehold: bool, notes: list, warnings: list,
             t0: float):
    """``(fs, t, values, resampled)`` on a uniform grid: resampled when the rows are not."""
    native = _native_rate(tt, jitter, warnings)
    if fs and fs < native / 1.02:
        # The interpolation has no anti-alias filter: power above fs/2 would fold into the band.
        raise AnalysisInputError(
            f"--fs {fs:g} Hz is below the record's own rate ({native:.4g} Hz): resampling "
            f"down without an anti-alias filter would fold everything above {fs / 2:g} Hz "
            f"into the band; leave --fs out, or give at least {native:.4g} Hz")
    fs_out = float(fs) if fs else native
    if not (jitter.irregular or jitter.n_gaps or dehold or fs):
        return 1.0 / jitter.dt_mean_s, tt, both, False
    # Gaps longer than 10 sample intervals (and 0.2 s) are cut out, not interpolated: an
    # interpolation across a lost second would invent vibration.
    max_gap = gap_threshold_s(fs_out)
    tu, vu = resample_uniform(tt, both, fs_out, max_gap_s=max_gap, method="pchip")
    dts = np.diff(tt)
    long_gaps = dts[dts > max_gap]
    if long_gaps.size:
        at = tt[:-1][dts > max_gap] - t0
        where = ", ".join(f"{a:.1f} s" for a in at[:3]) + (
            f" and {at.size - 3} more" if at.size > 3 else "")
        warnings.append(
            f"{long_gaps.size} gaps longer than {max_gap:g} s ({long_gaps.sum():.2f} s in "
            f"all, longest {long_gaps.max():.2f} s; at {where} from the record's start) "
            f"were cut out, not interpolated; the "
            f"time axis joins the stretches either side, the weighting and the "
            f"spectra run on each stretch separately")
    on_grid = jitter.dt_p95_s - jitter.dt_p5_s <= 0.02 * jitter.dt_median_s
    if on_grid and not dehold and not fs:
        # A regular clock that lost frames is not irregular sampling: the long gaps are cut
        # (above); the short ones are the only interpolated rows.
        short = int(np.sum((dts > 1.5 * jitter.dt_median_s) & (dts <= max_gap)))
        notes.append(f"sample clock regular (dt {1e3 * jitter.dt_median_s:.2f} ms); "
                     f"{short} short gap{'s' if short != 1 else ''} of lost frames "
                     f"(up to {max_gap:g} s) interpolated (PCHIP, no overshoot) on the "
                     f"uniform {fs_out:g} Hz grid")
    elif jitter.irregular or jitter.n_gaps:
        warnings.append(
            f"sampling is irregular (dt median {1e3 * jitter.dt_median_s:.2f} ms, std "
            f"{1e3 * jitter.dt_std_s:.2f} ms, 5-95 % {1e3 * jitter.dt_p5_s:.1f}-"
            f"{1e3 * jitter.dt_p95_s:.1f} ms, max {1e3 * jitter.dt_max_s:.1f} ms"
            f"{f', {jitter.n_gaps} gaps' if jitter.n_gaps else ''}); resampled (PCHIP, "
            f"no overshoot) to a uniform {fs_out:g} Hz grid")
    else:
        notes.append(f"resampled (PCHIP, no overshoot) to a uniform {fs_out:g} Hz grid")
    return fs_out, tu, vu, True


def _clipping_warnings(name: str, c, tt, t0: float) -> list[str]:
    """What :func:`analysis.preprocess.detect_clipping` found on each axis, in words."""
    out = []
    for j, ax in enumerate("xyz"):
        mx, mn = c.maximum[j], c.minimum[j]
        if mx == mn and not c.clipped[j]:
            out.append(f"{name} {ax}: constant {mx:.3f} m/s² in every sample: no signal "
                       f"(a dead or unrecorded axis); its values are meaningless")
        elif c.clipped[j]:
            if c.full_scale:
                how = f"at the ±{c.full_scale / G0:g} g full scale"
            elif c.rail_g[j] is not None:
                how = (f"within {100 * RAIL_TOLERANCE:g} % of ±{c.rail_g[j]:g} g, a common "
                       f"full scale")
            else:
                how = (f"on flat tops at the extreme (at least {FLAT_TOP_SAMPLES} samples each "
                       f"next to another at exactly that value)")
            out.append(f"{name} {ax}: clipping: {c.n_clipped[j]} samples {how} ({mx:.3f} / "
                       f"{mn:.3f} m/s²)")
        elif c.near_range_g[j] is not None:
            out.append(f"{name} {ax}: possible clipping: the peak "
                       f"{max(abs(mx), abs(mn)):.3f} m/s² is just under a "
                       f"±{c.near_range_g[j]:g} g range")
    if any(c.clipped):
        spans = _spans(c.rows, tt, t0)
        where = ", ".join(f"{a:.1f}-{b:.1f} s" for a, b in spans[:3]) + (
            f" and {len(spans) - 3} more" if len(spans) > 3 else "")
        w = _sample_weights(tt)
        share = float(w[c.rows].sum() / w.sum()) if w.sum() > 0 else c.share_rows
        out.append(f"{name}: {100 * share:.2f} % of the time is clipped ({where} from "
                   f"the record's start): a_w, MTVV, VDV and peaks over those stretches are "
                   f"lower bounds")
    return out


def _sample_weights(tt) -> np.ndarray:
    """The time each row stands for: half the intervals either side, a hole counted as at
    most 3 median intervals (so that a share of time holds on irregular rows too)."""
    return np.minimum(np.gradient(tt), HOLE_FACTOR * float(np.median(np.diff(tt))))


def _nice_rate(rate: float) -> float:
    """Round a measured rate to a whole Hz when it is within 2 % of one (50.3 → 50)."""
    r = round(rate)
    return float(r) if r > 0 and abs(rate - r) <= 0.02 * r else float(rate)
