"""The data-quality section: rate, jitter, lost frames, clipping and held samples of the
recorded rows, and which metrics are valid.

Examples
--------
>>> import numpy as np
>>> from analysis.report.build import build_report
>>> from analysis.report.recording import G0, Lap, RecordingData
>>> seq = np.arange(4000) + np.where(np.arange(4000) >= 2000, 5, 0)  # 5 frames lost at 10 s
>>> t = seq / 200.0
>>> seat = np.column_stack([0.2 * np.sin(2 * np.pi * 2.0 * t), 0.1 * np.sin(2 * np.pi * 3.0 * t),
...                         G0 + 0.5 * np.sin(2 * np.pi * 1.5 * t)])
>>> data = RecordingData.from_arrays(t, seat, fs=200.0, name="demo", seq=seq,
...                                  laps=(Lap(1, 30.0, 1, 160.0, 0.0, 21.0),))
>>> quality = build_report(data).data_quality
>>> round(quality.fs_measured, 6), quality.seat_axes, quality.diff_axes
(200.0, ('x', 'y', 'z'), ())
>>> [(q.lap_id, q.n_samples, q.lost_frames) for q in quality.laps]
[(None, 4000, 5), (1, 4000, 5)]
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from analysis.frame_loss import cap_lost_frames, clock_lost_frames
from analysis.report.recording import RecordingData
from analysis.report.values import NAN
from analysis.stretch_clipping import StretchClipping, clipping_in, clipping_text

__all__ = ["LapQuality", "MetricValidity", "DataQualitySection"]


@dataclass(frozen=True)
class LapQuality:
    """Data quality of one lap (lap_id None: the whole recording).

    ``clipped_samples`` counts the samples with a clipped value, summed over the sensors, and
    ``clipping`` gives them per sensor (count and share of the lap's time): both from the
    recording's one clipping check, each sensor against its own range.
    """

    lap_id: int | None
    n_samples: int
    lost_frames: int
    gaps: int
    gap_s: float
    clipped_samples: int
    held_samples: int
    rate_hz: float
    clipping: tuple[StretchClipping, ...] = ()


@dataclass(frozen=True)
class MetricValidity:
    """Whether a metric can be trusted with the axes and rate recorded, and why not."""

    metric: str
    valid: bool
    reason: str


@dataclass(frozen=True)
class DataQualitySection:
    """Sample rate and jitter, lost frames and gaps per lap, clipping, held samples."""

    fs_nominal: float
    fs_measured: float
    jitter_rms_s: float
    jitter_max_s: float
    seat_axes: tuple[str, ...]
    diff_axes: tuple[str, ...]
    laps: tuple[LapQuality, ...]
    validity: tuple[MetricValidity, ...]
    warnings: tuple[str, ...]


def _quality(data: RecordingData, settings, not_identified: str | None = None
             ) -> DataQualitySection:
    """Rate, jitter, lost frames, clipping and held samples; ``not_identified``: why the modal
    section's identification did not run (None: it ran or was not tried)."""
    from analysis import preprocess

    dt = np.diff(data.t)
    nominal = 1.0 / data.fs
    lost_each, capped = _lost_frames(data.seq, dt, nominal)
    regular = lost_each == 0
    dt_reg = dt[regular] if np.any(regular) else dt
    fs_measured = 1.0 / float(np.mean(dt_reg))
    channels = [data.seat] + ([data.diff] if data.diff is not None else [])
    values = np.concatenate(channels, axis=1)
    values = values[:, np.all(np.isfinite(values), axis=0)]
    if values.shape[1]:
        held_rows = ~preprocess.detect_held_samples(values, data.t).keep
    else:
        held_rows = np.zeros(data.n_samples, bool)
    ev = data.evaluated
    laps = [(None, None, slice(0, data.n_samples))] + [
        (lap.id, lap, data.index_range(lap.t_start, lap.t_end)) for lap in data.laps
    ]
    rows = []
    for lap_id, lap, sl in laps:
        n = sl.stop - sl.start
        inner = slice(sl.start, max(sl.start, sl.stop - 1))
        lost = lost_each[inner]
        gap_s = float(np.sum(dt[inner][lost > 0] - nominal)) if n > 1 else 0.0
        n_lost, n_gaps = int(lost.sum()), int(np.count_nonzero(lost))
        if lap is not None and n:
            # A gap across the lap's start or end lies between a row outside and one inside:
            # count the part inside the lap.
            for k in {sl.start - 1, sl.stop - 1}:
                if 0 <= k < dt.size and lost_each[k]:
                    inside = (min(float(data.t[k + 1]), lap.t_end)
                              - max(float(data.t[k]), lap.t_start))
                    part = min(int(lost_each[k]), int(round(inside / nominal)))
                    if part > 0:
                        n_lost, n_gaps, gap_s = n_lost + part, n_gaps + 1, gap_s + part * nominal
        duration = float(data.t[sl.stop - 1] - data.t[sl.start]) if n > 1 else 0.0
        # The preparation's clipping (each sensor against its own range), as every lap table.
        span = (-np.inf, np.inf) if lap is None else (lap.t_start, lap.t_end)
        ev_sl = ev.index_range(*span) if lap is not None else slice(0, ev.n_samples)
        clipping = clipping_in(ev.clipped, *span, (ev_sl.stop - ev_sl.start) / ev.fs)
        rows.append(
            LapQuality(
                lap_id=lap_id,
                n_samples=int(n),
                lost_frames=n_lost,
                gaps=n_gaps,
                gap_s=gap_s,
                clipped_samples=sum(c.n_samples for c in clipping),
                held_samples=int(np.count_nonzero(held_rows[sl])),
                rate_hz=(n - 1) / duration if duration > 0 else NAN,
                clipping=clipping,
            )
        )
    seat_axes, diff_axes = data.seat_axes(), data.diff_axes()
    warnings = _quality_warnings(data, rows[0], fs_measured, dt_reg, nominal)
    if capped:
        n, claimed, jump = capped
        warnings.insert(0, f"the sequence numbers jump by more frames than the elapsed device "
                           f"time allows at {n} place{'s' if n != 1 else ''} (up to {jump} "
                           f"frames; a counter that stepped back or was reset): lost frames "
                           f"capped at what the device time allows, {rows[0].lost_frames} "
                           f"instead of {claimed}")
    jitter = dt_reg - nominal
    return DataQualitySection(
        fs_nominal=float(data.fs),
        fs_measured=fs_measured,
        jitter_rms_s=float(np.std(dt_reg)),
        jitter_max_s=float(np.max(np.abs(jitter))) if jitter.size else 0.0,
        seat_axes=seat_axes,
        diff_axes=diff_axes,
        laps=tuple(rows),
        validity=_validity(data, seat_axes, diff_axes, not_identified),
        warnings=tuple(warnings),
    )


def _lost_frames(seq, dt, nominal: float):
    """Frames lost in each interval, and ``(places, claimed, largest jump)`` where capped.

    Without sequence numbers a lost frame shows as an interval of 1.5 periods or more; with
    them, the device time still bounds how many frames can have been lost in an interval (a
    counter that stepped back would otherwise count a wrap of 65,536 frames).
    """
    if seq is None:
        return clock_lost_frames(dt, nominal), None
    claimed = np.maximum(np.diff(seq) - 1, 0)
    lost_each, over = cap_lost_frames(claimed, dt, nominal)  # the live decoder's rule too
    if not over.any():
        return lost_each, None
    return lost_each, (int(over.sum()), int(claimed.sum()), int(np.max(claimed[over])))


def _validity(data, seat_axes, diff_axes, not_identified: str | None = None
              ) -> tuple[MetricValidity, ...]:
    from analysis.weighting import band_coverage

    out = []
    band_wk, warn_wk = band_coverage("Wk", data.fs, "fft")
    z = "z" in seat_axes
    out.append(MetricValidity("a_wz, MTVV, VDV, crest factor, peak (Wk)", z and warn_wk is None,
                              "seat z recorded" + (f"; {warn_wk}" if warn_wk else "; Wk exact to "
                                                   f"{band_wk[1]:g} Hz (FFT weighting)")
                              if z else "seat z not recorded"))
    xy = all(a in seat_axes for a in ("x", "y"))
    out.append(MetricValidity("a_v total value, Annex C label", xy and z,
                              "x, y, z recorded" if xy and z else
                              f"needs x, y, z; recorded {', '.join(seat_axes) or 'none'}"))
    out.append(MetricValidity("A(8), daily time to EU values", xy and z,
                              "x, y, z recorded" if xy and z else
                              "lower bound only: the highest of 1.4 a_wx, 1.4 a_wy, a_wz needs all axes"))
    dz = "z" in diff_axes
    out.append(MetricValidity("unsprung peak, transmissibility, identification, tuning", dz and z,
                              "seat z and differential z recorded" if dz and z else
                              "needs the differential z axis"))
    long_enough = data.duration_s >= 60.0
    reason = f"{data.duration_s:.0f} s recorded" + ("" if long_enough else "; needs >= 60 s")
    if not_identified and long_enough and dz and z:
        # 150 s recorded is not 60 s of gap-free laps at one speed: say what the fit found.
        reason += f"; not possible: {not_identified}"
    out.append(MetricValidity("identification (k_s, C_s, k_t)",
                              long_enough and dz and z and not not_identified, reason))
    return tuple(out)


def _quality_warnings(data: RecordingData, total: LapQuality, fs_measured: float, dt_reg,
                      nominal: float) -> list[str]:
    """What a reader must know about the recorded rows, in sentences."""
    warnings = []
    if total.lost_frames:
        warnings.append(f"{total.lost_frames} frames lost in {total.gaps} gaps "
                        f"({total.gap_s:.2f} s); weighting, spectra and simulations run per "
                        "gap-free stretch, never across a gap longer than the cut threshold")
    if data.gaps:
        warnings.append(f"the manifest lists {len(data.gaps)} gap(s) "
                        f"({sum(g.lost_frames for g in data.gaps)} lost frames)")
    if total.clipped_samples:
        warnings.append(f"clipped samples: {clipping_text(total.clipping)}: peaks and VDV are "
                        "underestimated")
    if total.held_samples:
        warnings.append(f"{total.held_samples} held (repeated) samples: the sensor delivered "
                        "fewer new values than frames")
    if abs(fs_measured - data.fs) / data.fs > 0.01:
        warnings.append(f"measured rate {fs_measured:.2f} Hz differs from the nominal {data.fs:g} Hz "
                        "by more than 1 %")
    # The sample clock's own jitter: the intervals without a lost frame (a gap is counted
    # above, and would swamp the clock's own spread).
    std_reg = float(np.std(dt_reg)) if dt_reg.size else 0.0
    if std_reg > 0.01 * nominal:
        warnings.append(f"irregular sampling: interval std {1e6 * std_reg:.0f} µs "
                        f"({100 * std_reg / nominal:.1f} % of the interval; lost frames aside)")
    return warnings
