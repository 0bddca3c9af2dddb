"""Report objects: the pure, frozen result of evaluating one recording.

The same objects feed every view of a report: the app's reports view renders them, and
``tuktuk_tui.bundle.writer`` writes them as Markdown, HTML, JSON, CSV and PNG. Nothing here
does I/O; :class:`RecordingData` is the container of arrays that the app package fills from
a session folder (``tuktuk_tui.recording.session.Session``) and :func:`build_report` turns it into a
:class:`Report`.

Traceability: every number in a report is a :class:`Value`, which
carries its :class:`Trace` -- which samples (time range and count, which sensor), which
frequency weighting, and which clause or equation produced it.

The tree::

    Report
    ├── comfort: ComfortSection
    │   ├── rows: ComfortRow (scope recording / lap / segment; per axis AxisComfort)
    │   ├── agreement: RunAgreement (repeated runs at one speed, flagged > 10 %)
    │   └── exposure: ExposureRow (A(8) per hour of driving, daily time to EU values)
    ├── spectra: SpectraSection -> SpeedSpectrum (PSD, sprung/unsprung peaks, transmissibility)
    ├── modal: ModalSection -> ModalCheck (the paper's 10 % check), identified Values, verdicts
    ├── tuning: TuningSection -> TuningRow (original vs recommended on this recording's laps)
    ├── data_quality: DataQualitySection -> LapQuality, MetricValidity
    └── provenance: Provenance -> FileHash, settings, clauses

Sections that could not be evaluated (missing axis, too short a record, a model that
failed) keep ``available=False`` and a ``reason`` that says why, instead of disappearing.

Examples
--------
>>> import numpy as np
>>> t = np.arange(0, 10, 1 / 250)
>>> seat = np.zeros((t.size, 3)); seat[:, 2] = 9.80665
>>> data = RecordingData.from_arrays(t, seat, name="still")
>>> data.n_samples, data.duration_s
(2500, 9.996)
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Iterable, Mapping

import numpy as np

from analysis.errors import AnalysisInputError

__all__ = [
    "G0",
    "AXES",
    "Segment",
    "Lap",
    "lap_label",
    "Gap",
    "RecordingData",
    "EvaluatedRows",
    "Trace",
    "Value",
    "AxisComfort",
    "ComfortRow",
    "RunAgreement",
    "ExposureRow",
    "ComfortSection",
    "SpeedSpectrum",
    "SpectraSection",
    "ModalCheck",
    "ModalSection",
    "TuningRow",
    "TuningSection",
    "LapQuality",
    "MetricValidity",
    "DataQualitySection",
    "FileHash",
    "Provenance",
    "ReportSettings",
    "Report",
    "build_report",
]

#: Standard gravity (m/s²), used to remove the +1 g the z axes read at rest.
G0 = 9.80665
#: Axis names, in column order of ``RecordingData.seat`` and ``RecordingData.diff``.
AXES = ("x", "y", "z")


# --------------------------------------------------------------------------- recording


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

    ``t`` is the uniform grid of :func:`analysis.preprocess.prepare` (it jumps over the gaps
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
        prepared : analysis.preprocess.PreparedRecord, optional
            The recording's one preparation (channels ``"seat"`` and ``"diff"``); default:
            :func:`analysis.preprocess.prepare` of the recorded rows.

        Raises
        ------
        AnalysisInputError
            Shapes disagree, fewer than 2 samples, times not increasing, or fs not positive.
        """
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
        if fs is None:
            fs = 1.0 / float(np.median(np.diff(t_arr)))
        if not (math.isfinite(fs) and fs > 0):
            raise AnalysisInputError(f"sample rate must be positive, got {fs!r}")
        seq_arr = None if seq is None else np.array(seq, dtype=np.int64)
        flags_arr = None if flags is None else np.array(flags, dtype=np.uint8)
        for label, arr in (("seq", seq_arr), ("flags", flags_arr)):
            if arr is not None and arr.shape != t_arr.shape:
                raise AnalysisInputError(f"{label} must have one entry per sample")
        for arr in (t_arr, seat_arr, diff_arr, seq_arr, flags_arr):
            if arr is not None:
                arr.setflags(write=False)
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


def _evaluated_rows(t, seat, diff, prepared, laps, gaps, name, range_g) -> EvaluatedRows:
    """The recording prepared once (:func:`analysis.preprocess.prepare`), as report rows.

    A column that was not recorded (all NaN) is carried through the preparation as zeros (so
    it adds nothing to the gravity vector) and is NaN again in the result; a sensor with no
    recorded column is left out of the preparation.
    """
    from analysis.preprocess import prepare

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
                         tuple(prepared.breaks), laps, gaps, name, range_g)


# --------------------------------------------------------------------------- numbers


@dataclass(frozen=True)
class Trace:
    """Where a number comes from.

    Attributes
    ----------
    t_start, t_end : float
        Time range of the samples used (device seconds).
    n_samples : int
        Number of samples used.
    sensor : str
        ``"seat"``, ``"diff"``, ``"seat+diff"`` or ``"model"``.
    weighting : str
        Frequency weighting applied (``"Wk"``, ``"Wd"``, ``"none"``, ...).
    clause : str
        Clause or equation: ``"ISO 2631-1 6.1 eq. (1)"``, ``"paper eq. 35"``.
    """

    t_start: float
    t_end: float
    n_samples: int
    sensor: str
    weighting: str
    clause: str


@dataclass(frozen=True)
class Value:
    """One reported number with its unit and its :class:`Trace`.

    ``value`` is NaN (and ``valid`` False, with a ``note``) when it cannot be computed from
    what was recorded, e.g. a_v without the x and y axes.
    """

    name: str
    value: float
    unit: str
    trace: Trace
    valid: bool = True
    note: str = ""


# --------------------------------------------------------------------------- comfort


@dataclass(frozen=True)
class AxisComfort:
    """ISO 2631-1 clause 6 quantities of one seat axis over one stretch of samples.

    ``a_w`` weighted r.m.s. (6.1), ``mtvv`` maximum transient vibration value (6.3.1, τ = 1 s),
    ``vdv`` vibration dose value (6.3.2), ``crest_factor`` (6.2.1), ``peak`` max |a_w(t)|;
    ``additional_methods_needed`` when CF > 9, MTVV/a_w > 1.5 or VDV/(a_w·T^¼) > 1.75
    (6.2.1, 6.3.3); ``reasons`` says which fired, or why the axis was not evaluated.
    """

    axis: str
    weighting: str
    a_w: Value
    mtvv: Value
    vdv: Value
    crest_factor: Value
    peak: Value
    additional_methods_needed: bool
    reasons: tuple[str, ...] = ()


@dataclass(frozen=True)
class ComfortRow:
    """Comfort of one stretch: the whole recording, a lap, or one segment of a lap.

    ``scope`` is ``"recording"``, ``"lap"`` or ``"segment"``; ``lap_id``, ``speed_kmh`` and
    ``run`` are None for the whole recording, ``segment`` is None except for segments.
    ``a_v`` is the total value (ISO 2631-1 6.5, k = 1 for comfort), ``label`` the Annex C
    reaction the paper uses (first band whose upper edge is not below a_v) and
    ``labels_overlap`` every Annex C band containing a_v (the bands overlap by design).
    """

    scope: str
    lap_id: int | None
    segment: str | None
    speed_kmh: float | None
    run: int | None
    trace: Trace
    axes: tuple[AxisComfort, ...]
    a_v: Value
    label: str
    labels_overlap: tuple[str, ...]

    def axis(self, name: str) -> AxisComfort | None:
        """The :class:`AxisComfort` of axis ``name`` (x, y, z), or None if not recorded."""
        for item in self.axes:
            if item.axis == name:
                return item
        return None


@dataclass(frozen=True)
class RunAgreement:
    """Agreement of repeated runs at one speed, over the lap or one segment.

    ``spread`` = (max − min) / mean of ``values``; ``flagged`` when it exceeds the threshold
    (10 % by default).
    """

    speed_kmh: float
    segment: str | None
    metric: str
    runs: tuple[int, ...]
    lap_ids: tuple[int, ...]
    values: tuple[float, ...]
    spread: float
    threshold: float
    flagged: bool


@dataclass(frozen=True)
class ExposureRow:
    """Driver exposure for driving like the laps at one speed (or all laps: speed None).

    ``a_w_axes`` are the energy-equivalent a_w of x, y, z over the laps (ISO 2631-1 B.3);
    A(8) uses the highest of 1.4·a_wx, 1.4·a_wy, a_wz (Directive 2002/44/EC Annex A).
    ``a8_per_hour`` is A(8) for one hour of such driving a day; ``hours_to_action`` and
    ``hours_to_limit`` the daily driving time at which A(8) reaches 0.5 and 1.15 m/s².
    ``vdv_hours_to_action`` / ``vdv_hours_to_limit`` the same from VDV (9.1 / 21 m/s^1.75).
    """

    speed_kmh: float | None
    lap_ids: tuple[int, ...]
    driving_s: float
    a_w_axes: tuple[Value, ...]
    dominant_axis: str
    a8_per_hour: Value
    hours_to_action: Value
    hours_to_limit: Value
    vdv_hours_to_action: Value
    vdv_hours_to_limit: Value


@dataclass(frozen=True)
class ComfortSection:
    """Comfort per recording, lap and segment, run agreement, and driver exposure.

    ``method`` says how the numbers were computed (projection, weighting, slicing), in words.
    """

    available: bool
    reason: str
    rows: tuple[ComfortRow, ...]
    agreement: tuple[RunAgreement, ...]
    exposure: tuple[ExposureRow, ...]
    method: str = ""

    def laps(self) -> tuple[ComfortRow, ...]:
        """Only the per-lap rows."""
        return tuple(r for r in self.rows if r.scope == "lap")


# --------------------------------------------------------------------------- spectra


@dataclass(frozen=True)
class SpeedSpectrum:
    """Spectra of all laps at one speed (speed None: the whole recording when no laps).

    ``frequency_hz`` with ``psd_seat_z`` and ``psd_diff_z`` (Welch, (m/s²)²/Hz, gravity
    removed); ``sprung_peak_hz`` (seat, body mode near 1 Hz) and ``unsprung_peak_hz``
    (differential, wheel mode near 10 Hz); ``transmissibility`` |H1| seat z / diff z with
    ``coherence`` on ``transmissibility_frequency_hz`` (empty without a differential sensor).
    Spectra are kept up to ``ReportSettings.spectrum_max_hz``.
    """

    speed_kmh: float | None
    lap_ids: tuple[int, ...]
    trace: Trace
    frequency_hz: tuple[float, ...]
    psd_seat_z: tuple[float, ...]
    psd_diff_z: tuple[float, ...]
    sprung_peak_hz: Value
    unsprung_peak_hz: Value
    transmissibility_frequency_hz: tuple[float, ...]
    transmissibility: tuple[float, ...]
    coherence: tuple[float, ...]
    transmissibility_at_sprung: Value


@dataclass(frozen=True)
class SpectraSection:
    """PSD per speed with the sprung and unsprung peaks; seat/differential transmissibility."""

    available: bool
    reason: str
    speeds: tuple[SpeedSpectrum, ...]


# --------------------------------------------------------------------------- modal


@dataclass(frozen=True)
class ModalCheck:
    """The paper's validation rule for one mode of one model: within 10 % of the measurement.

    ``measured_hz`` is the geometric centre of ``measured_range_hz``, the range of the peaks
    over this recording's speeds (the paper's measured ranges are over conditions too).
    ``relative_difference`` = (model − measured)/measured against the nearest end of the
    range (0 inside it), as :func:`analysis.modal.validation_check` defines it; ``passed``
    when its magnitude is within ``tolerance``. Like for like, ``predicted_peak_hz`` is where
    the model's own acceleration spectrum peaks on an ISO 8608 road (a damped car's response
    peak is not its undamped frequency), with its ``predicted_deviation`` and
    ``predicted_passed`` (False too when the model's maximum sits at a band edge).
    """

    mode: str
    measured_hz: Value
    measured_range_hz: tuple[float, float]
    model_hz: Value
    model: str
    relative_difference: float
    tolerance: float
    passed: bool
    predicted_peak_hz: float = float("nan")
    predicted_deviation: float = float("nan")
    predicted_passed: bool = False


@dataclass(frozen=True)
class ModalSection:
    """Identified parameters and natural frequencies against the models (10 % check).

    ``verdicts`` holds one (model, line) pair per model from
    :func:`analysis.modal.validation_check`, ``verdict`` the summary line.
    """

    available: bool
    reason: str
    identified: tuple[Value, ...]
    checks: tuple[ModalCheck, ...]
    verdict: str
    verdicts: tuple[tuple[str, str], ...] = ()


# --------------------------------------------------------------------------- tuning


@dataclass(frozen=True)
class TuningRow:
    """Original against recommended suspension, driven over one lap's identified road.

    a_w is the Wk-weighted r.m.s. body (seat z) acceleration, ``peak`` the maximum
    |body acceleration|; ``travel_rms`` suspension travel and ``tyre_load_rms`` dynamic
    tyre load show the trade-off (paper section 3, "beyond the paper").
    """

    lap_id: int
    speed_kmh: float
    run: int
    original_a_w: Value
    recommended_a_w: Value
    original_peak: Value
    recommended_peak: Value
    original_label: str
    recommended_label: str
    original_travel_rms: Value
    recommended_travel_rms: Value
    original_tyre_load_rms: Value
    recommended_tyre_load_rms: Value


@dataclass(frozen=True)
class TuningSection:
    """The recommended suspension and how it would have done on this recording's laps."""

    available: bool
    reason: str
    original: tuple[Value, ...]
    recommended: tuple[Value, ...]
    method: str
    rows: tuple[TuningRow, ...]


# --------------------------------------------------------------------------- data quality


@dataclass(frozen=True)
class LapQuality:
    """Data quality of one lap (lap_id None: the whole recording)."""

    lap_id: int | None
    n_samples: int
    lost_frames: int
    gaps: int
    gap_s: float
    clipped_samples: int
    held_samples: int
    rate_hz: float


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


# --------------------------------------------------------------------------- provenance


@dataclass(frozen=True)
class FileHash:
    """One file of the recording: name relative to the folder, size and sha256."""

    name: str
    size_bytes: int
    sha256: str


@dataclass(frozen=True)
class ReportSettings:
    """Every choice that changes a number in the report (recorded in the provenance).

    The EU action and limit values and the k factors are the standard's and the directive's,
    fixed in :mod:`analysis.iso2631`, not settings.
    """

    running_rms_tau_s: float = 1.0
    agreement_threshold: float = 0.10
    modal_tolerance: float = 0.10
    psd_resolution_hz: float = 0.1
    transmissibility_resolution_hz: float = 0.25
    spectrum_max_hz: float = 50.0
    sprung_band_hz: tuple[float, float] = (0.5, 3.0)
    unsprung_band_hz: tuple[float, float] = (5.0, 20.0)
    model_presets: tuple[str, ...] = ("normal", "field")
    tuning_preset: str = "field"
    zeta: float = 0.3
    tuning_surface_max_s: float = 120.0
    segments: bool = True

    def items(self) -> tuple[tuple[str, str], ...]:
        """The settings as sorted (name, repr) pairs for the provenance."""
        return tuple(
            sorted((k, repr(getattr(self, k))) for k in self.__dataclass_fields__)  # type: ignore[attr-defined]
        )


@dataclass(frozen=True)
class Provenance:
    """What produced the report: tool version, settings, recording hash, clauses.

    ``recording_sha256`` is the sha256 over the sorted (name, sha256) list of ``files``.
    ``generated_at`` is the only field that changes between two runs on the same recording
    (ISO 8601 UTC; fixed by SOURCE_DATE_EPOCH when set).
    """

    tool: str
    tool_version: str
    analysis_version: str
    recording: str
    files: tuple[FileHash, ...]
    recording_sha256: str
    settings: tuple[tuple[str, str], ...]
    clauses: tuple[tuple[str, str], ...]
    library_versions: tuple[tuple[str, str], ...]
    generated_at: str


@dataclass(frozen=True)
class Report:
    """The whole report of one recording."""

    title: str
    recording: str
    duration_s: float
    n_samples: int
    comfort: ComfortSection
    spectra: SpectraSection
    modal: ModalSection
    tuning: TuningSection
    data_quality: DataQualitySection
    provenance: Provenance
    warnings: tuple[str, ...] = field(default_factory=tuple)


def build_report(
    data: RecordingData,
    settings: ReportSettings | None = None,
    *,
    files: tuple[FileHash, ...] = (),
    tool_version: str = "",
    generated_at: str = "",
) -> Report:
    """Evaluate a recording into a :class:`Report` (pure: arrays in, frozen objects out).

    Parameters
    ----------
    data : RecordingData
        The recording.
    settings : ReportSettings, optional
        Choices that change numbers; defaults as in :class:`ReportSettings`.
    files : tuple of FileHash
        Hashes of the recording's files (the app package computes them).
    tool_version : str
        Version of the tool that asked for the report.
    generated_at : str
        ISO 8601 timestamp to record; the only field allowed to differ between runs.

    Returns
    -------
    Report
    """
    from analysis.report_build import build as _build  # the builder calls ISO/model code

    return _build(
        data,
        settings or ReportSettings(),
        files=files,
        tool_version=tool_version,
        generated_at=generated_at,
    )
