"""The recording a report is built from: laps, segments, gaps, the recorded rows and
the rows every number is computed on (one preparation of the recording).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Iterable, Mapping

import numpy as np

from analysis.errors import AnalysisInputError

__all__ = ["G0", "AXES", "Segment", "Lap", "lap_label", "Gap", "EvaluatedRows", "RecordingData"]


G0 = 9.80665
AXES = ("x", "y", "z")


@dataclass(frozen=True)
class Segment:
    """A route segment of a lap: from its mark to the next mark or the lap's end (s)."""

    name: str
    t_start: float
    t_end: float


@dataclass(frozen=True)
class Lap:
    """One test lap as in the session manifest (times in device seconds, as samples.csv)."""

    id: int
    speed_kmh: float
    run: int
    distance_m: float | None
    t_start: float
    t_end: float
    segments: tuple[Segment, ...] = ()

    @property
    def duration_s(self) -> float:
        """Length of the lap in seconds."""
        return self.t_end - self.t_start

    @property
    def label(self) -> str:
        """How the field test names the lap, e.g. ``"30 km/h run 2"``."""
        return lap_label(self.speed_kmh, self.run)


def lap_label(speed_kmh: float, run: int) -> str:
    """``"30 km/h run 2"``: the one spelling of a lap's speed and run.

    Examples
    --------
    >>> lap_label(30.0, 2)
    '30 km/h run 2'
    """
    return f"{speed_kmh:g} km/h run {run}"


@dataclass(frozen=True)
class Gap:
    """A stretch with lost frames, found from sequence numbers (never papered over)."""

    t_start: float
    t_end: float
    lost_frames: int


class _Rows:
    """Row queries shared by the recorded rows and the evaluated rows (``t``, ``seat``, ``diff``)."""

    t: np.ndarray
    seat: np.ndarray
    diff: np.ndarray | None

    @property
    def n_samples(self) -> int:
        """Number of samples."""
        return int(self.t.size)

    @property
    def duration_s(self) -> float:
        """Time from the first to the last sample (s)."""
        return round(float(self.t[-1] - self.t[0]), 9)

    def seat_axes(self) -> tuple[str, ...]:
        """Seat axes that hold data (a column of NaN was not recorded)."""
        return tuple(a for i, a in enumerate(AXES) if not np.all(np.isnan(self.seat[:, i])))

    def diff_axes(self) -> tuple[str, ...]:
        """Differential axes that hold data (empty when there is no differential sensor)."""
        if self.diff is None:
            return ()
        return tuple(a for i, a in enumerate(AXES) if not np.all(np.isnan(self.diff[:, i])))

    def index_range(self, t_start: float, t_end: float) -> slice:
        """The slice of samples with ``t_start <= t < t_end`` (a lap's or a segment's rows)."""
        i0 = int(np.searchsorted(self.t, t_start, side="left"))
        i1 = int(np.searchsorted(self.t, t_end, side="left"))
        return slice(i0, i1)


@dataclass(frozen=True, eq=False)
class EvaluatedRows(_Rows):
    """The rows every number of a report is computed on: one preparation of the recording.

    ``t`` is the uniform grid of :func:`analysis.preparation.prepare` (it jumps over the gaps
    cut out), ``seat`` and ``diff`` the dynamic acceleration in the gravity-aligned frame
    (projected once for the whole recording; z vertical, gravity removed; a column that was
    not recorded is all NaN), ``breaks`` the rows where a new gap-free stretch starts.
    """

    t: np.ndarray
    seat: np.ndarray
    diff: np.ndarray | None
    fs: float
    breaks: tuple[int, ...]
    laps: tuple[Lap, ...]
    gaps: tuple[Gap, ...]
    name: str
    range_g: float | None
    #: Sensor → :class:`analysis.preparation.ClippedSamples`: the preparation's clipped samples.
    clipped: Mapping = field(default_factory=dict)


@dataclass(frozen=True, eq=False)
class RecordingData(_Rows):
    """All the arrays and labels of one recording, in SI units.

    Attributes
    ----------
    t : ndarray, shape (n,)
        Sample times as recorded (device seconds), strictly increasing.
    seat : ndarray, shape (n, 3)
        Seat (sprung mass) acceleration x, y, z in m/s² as recorded, z reading +1 g at rest.
        A column that was not recorded is all NaN.
    diff : ndarray, shape (n, 3) or None
        Differential (unsprung mass) acceleration, same convention; None if absent.
    fs : float
        Nominal sample rate (Hz), from the device configuration or the median interval.
    seq : ndarray or None
        Unwrapped sample sequence numbers (lost frames show as jumps).
    flags : ndarray or None
        Per-sample flag byte (sensor ok bits, FIFO overflow bits).
    laps, gaps
        The manifest's laps (with segments) and gaps.
    name : str
        The recording's name (its folder name).
    range_g : float or None
        Accelerometer full scale (±g), for the clipping check; None if unknown.
    metadata : tuple of (key, value) str pairs
        Anything else worth keeping in the provenance (vehicle, notes, firmware version).
    problems : tuple of str
        Problems met while reading the recording (a truncated last line, ...): shown as
        report warnings.
    evaluated : EvaluatedRows
        The prepared rows (uniform grid, gravity projected once) the numbers come from; the
        recorded rows above feed the data-quality section (lost frames, held samples, clipping).
    """

    t: np.ndarray
    seat: np.ndarray
    diff: np.ndarray | None
    fs: float
    seq: np.ndarray | None = None
    flags: np.ndarray | None = None
    laps: tuple[Lap, ...] = ()
    gaps: tuple[Gap, ...] = ()
    name: str = "recording"
    range_g: float | None = None
    metadata: tuple[tuple[str, str], ...] = ()
    problems: tuple[str, ...] = ()
    evaluated: EvaluatedRows | None = None

    @classmethod
    def from_arrays(
        cls,
        t: Iterable[float],
        seat: Iterable,
        diff: Iterable | None = None,
        *,
        fs: float | None = None,
        seq: Iterable[int] | None = None,
        flags: Iterable[int] | None = None,
        laps: Iterable[Lap] = (),
        gaps: Iterable[Gap] = (),
        name: str = "recording",
        range_g: float | None = None,
        metadata: Mapping[str, object] | None = None,
        problems: Iterable[str] = (),
        prepared=None,
    ) -> "RecordingData":
        """Validate and freeze arrays into a :class:`RecordingData`.

        Parameters
        ----------
        t, seat, diff, seq, flags
            See the class attributes; copied and made read-only.
        fs : float, optional
            Nominal sample rate; default 1 / median(diff(t)).
        laps, gaps, name, range_g, problems
            See the class attributes.
        metadata : mapping, optional
            Stored as sorted (key, str(value)) pairs so that the report is deterministic.
        prepared : analysis.preparation.PreparedRecord, optional
            The recording's one preparation (channels ``"seat"`` and ``"diff"``); default:
            :func:`analysis.preparation.prepare` of the recorded rows.

        Raises
        ------
        AnalysisInputError
            Shapes disagree, fewer than 2 samples, times not increasing, or fs not positive.
        """
        t_arr, seat_arr, diff_arr, seq_arr, flags_arr = _checked_arrays(t, seat, diff, seq, flags)
        if fs is None:
            fs = 1.0 / float(np.median(np.diff(t_arr)))
        if not (math.isfinite(fs) and fs > 0):
            raise AnalysisInputError(f"sample rate must be positive, got {fs!r}")
        laps_t = tuple(sorted(laps, key=lambda lap: (lap.t_start, lap.id)))
        gaps_t = tuple(sorted(gaps, key=lambda g: g.t_start))
        evaluated = _evaluated_rows(t_arr, seat_arr, diff_arr, prepared, laps_t, gaps_t, name,
                                    range_g)
        meta = tuple(sorted((str(k), str(v)) for k, v in (metadata or {}).items()))
        return cls(
            t=t_arr,
            seat=seat_arr,
            diff=diff_arr,
            fs=float(fs),
            seq=seq_arr,
            flags=flags_arr,
            laps=laps_t,
            gaps=gaps_t,
            name=name,
            range_g=range_g,
            metadata=meta,
            problems=tuple(str(p) for p in problems),
            evaluated=evaluated,
        )


def _checked_arrays(t, seat, diff, seq, flags) -> tuple:
    """The recorded rows as read-only float/int arrays, shapes and time order checked."""
    t_arr = np.array(t, dtype=np.float64)
    seat_arr = np.array(seat, dtype=np.float64)
    if t_arr.ndim != 1 or t_arr.size < 2:
        raise AnalysisInputError("a recording needs at least 2 samples; record for longer")
    if seat_arr.shape != (t_arr.size, 3):
        raise AnalysisInputError(
            f"seat must have shape ({t_arr.size}, 3), got {seat_arr.shape}; "
            "pass x, y, z columns in m/s²"
        )
    if not np.all(np.diff(t_arr) > 0):
        raise AnalysisInputError(
            "sample times must be strictly increasing; check the recording's t_s column"
        )
    diff_arr = None
    if diff is not None:
        diff_arr = np.array(diff, dtype=np.float64)
        if diff_arr.shape != seat_arr.shape:
            raise AnalysisInputError(
                f"diff must have the seat's shape {seat_arr.shape}, got {diff_arr.shape}"
            )
        if np.all(np.isnan(diff_arr)):
            diff_arr = None
    seq_arr = None if seq is None else np.array(seq, dtype=np.int64)
    flags_arr = None if flags is None else np.array(flags, dtype=np.uint8)
    for label, arr in (("seq", seq_arr), ("flags", flags_arr)):
        if arr is not None and arr.shape != t_arr.shape:
            raise AnalysisInputError(f"{label} must have one entry per sample")
    for arr in (t_arr, seat_arr, diff_arr, seq_arr, flags_arr):
        if arr is not None:
            arr.setflags(write=False)
    return t_arr, seat_arr, diff_arr, seq_arr, flags_arr


def _evaluated_rows(t, seat, diff, prepared, laps, gaps, name, range_g) -> EvaluatedRows:
    """The recording prepared once (:func:`analysis.preparation.prepare`), as report rows.

    A column that was not recorded (all NaN) is carried through the preparation as zeros (so
    it adds nothing to the gravity vector) and is NaN again in the result; a sensor with no
    recorded column is left out of the preparation.
    """
    from analysis.preparation import prepare

    sensors = {"seat": seat} if diff is None else {"seat": seat, "diff": diff}
    missing = {k: np.all(np.isnan(a), axis=0) for k, a in sensors.items()}
    if prepared is None:
        for k, a in sensors.items():
            if np.any(np.isnan(a[:, ~missing[k]])):
                raise AnalysisInputError(f"{k}: some samples are missing (NaN) in a recorded "
                                         "axis; remove those rows or the axis")
        filled = {k: np.where(missing[k], 0.0, a) for k, a in sensors.items()
                  if not np.all(missing[k])}
        if not filled:
            raise AnalysisInputError("neither sensor holds a recorded axis: nothing to evaluate")
        prepared = prepare(filled, t=t, gaps=gaps, min_duration_s=0.0,
                           full_scale=range_g * G0 if range_g else None)
    out = {}
    for k in sensors:
        if k in prepared.channels:
            a = np.array(prepared.channels[k], dtype=np.float64)
            a[:, missing[k]] = np.nan
        else:
            a = np.full((prepared.t.size, 3), np.nan)
        a.setflags(write=False)
        out[k] = a
    grid = np.array(prepared.t, dtype=np.float64)
    grid.setflags(write=False)
    return EvaluatedRows(grid, out["seat"], out.get("diff"), float(prepared.fs),
                         tuple(prepared.breaks), laps, gaps, name, range_g,
                         dict(prepared.clipped))
