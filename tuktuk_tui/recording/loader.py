"""Open any recording into one object: the one road from a file to the numbers.

:func:`open_recording` reads a tuktuk session folder (``manifest.json`` + ``samples.csv`` or
``raw.bin``) or a text file written by another tool (:mod:`tuktuk_tui.recording.importer`)
and prepares it ONCE with :func:`analysis.preparation.prepare`: a uniform grid that jumps over
the gaps it cuts out, gravity projected on the recording's measured vertical (the sensor
mount is fixed during a recording; a vertical measured per lap would tilt with the
centripetal acceleration in curves), and the rows where a new gap-free stretch starts. Every
lap and segment is a slice of that preparation, for ``tuktuk analyze``, ``report``, ``modal``,
``tune`` and the app's reports and recordings screens alike, so their numbers agree exactly.

One time base: every time read (samples, laps, segments, gaps) counts in seconds from the
record's first sample, the base of ``--start``/``--end``, for session folders and other tools'
files alike. The device clock (or the file's clock time) at that sample is kept as a label in
``source.time_source`` and ``Recording.device_t0``; the manifest on disk keeps device seconds.

Every problem a user can fix raises :class:`tuktuk_tui.errors.InputError` with one line.
"""

from __future__ import annotations

import dataclasses
import math
import warnings as _warnings
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from tuktuk_tui.device.protocol import FLAG_DIFF_OK, FLAG_SEAT_OK
from tuktuk_tui.errors import InputError
from tuktuk_tui.recording.importer import G0, UNITS, ImportedRecording, check_gravity, load_text
from tuktuk_tui.recording.manifest import Gap, Lap, read_gaps, read_laps
from tuktuk_tui.recording.text_formats import export_folder

__all__ = ["Recording", "FieldRecord", "SensorInfo", "open_recording", "report_data",
           "sensors_present"]

#: Files of a session folder: naming one of them means the session (its laps, its units).
_SESSION_FILES = ("manifest.json", "samples.csv", "samples.csv.gz", "samples.csv.xz", "raw.bin",
                  "raw.bin.gz", "raw.bin.xz")


@dataclass(frozen=True)
class SensorInfo:
    """One triaxial sensor of a recording: its name, full scale (g) if known, and columns."""

    name: str
    range_g: float | None
    columns: tuple[str, ...]


@dataclass(frozen=True)
class FieldRecord:
    """Vertical dynamic acceleration of seat and differential over a lap or the recording.

    Slices of the recording's one preparation: ``pieces`` are its gap-free stretches (rows of
    ``seat_z``), never joined across a gap.
    """

    fs: float
    seat_z: np.ndarray = field(repr=False)
    diff_z: np.ndarray = field(repr=False)
    speed_kmh: float | None
    description: str
    notes: tuple[str, ...]
    t: np.ndarray = field(repr=False)
    pieces: tuple = ()
    #: sensor → the gain applied so that its static gravity is 1 g (``calibrate_gravity``).
    calibration: dict = field(default_factory=dict)
    calibration_text: str = ""


@dataclass(frozen=True, eq=False)
class Recording:
    """A recording as read and prepared once.

    source : the rows as read (:class:`~tuktuk_tui.recording.importer.ImportedRecording`:
        raw channels with gravity, time, units, columns).
    prepared : :class:`analysis.preparation.PreparedRecord` of the whole recording (uniform
        grid, gravity-aligned dynamic acceleration, ``breaks``).
    laps, gaps : the manifest's laps (with segments) and gaps; empty for other tools' files.
    sensors : the sensors recorded; device : the manifest's device entry.
    seq, flags : per recorded row (sessions only), for lost-frame and sensor checks.
    problems : what the reader tolerated or left out, in words.
    device_t0 : the device clock at the first sample, s (sessions; 0 for other tools' files):
        a label, since every time here counts from that sample.
    """

    path: str
    name: str
    source: ImportedRecording
    prepared: object
    laps: tuple[Lap, ...]
    gaps: tuple[Gap, ...]
    sensors: tuple[SensorInfo, ...]
    device: dict
    problems: tuple[str, ...]
    seq: np.ndarray | None = field(default=None, repr=False)
    flags: np.ndarray | None = field(default=None, repr=False)
    metadata: dict = field(default_factory=dict)
    rate_hz: float | None = None
    device_t0: float = 0.0

    @property
    def fs(self) -> float:
        """Rate of the prepared grid, Hz."""
        return float(self.prepared.fs)

    @property
    def breaks(self) -> tuple[int, ...]:
        """Rows of the prepared grid where a new gap-free stretch starts."""
        return tuple(self.prepared.breaks)

    def lap(self, lap_id: int) -> Lap:
        """The lap with this id, or :class:`InputError` naming the laps there are."""
        for lap in self.laps:
            if lap.id == lap_id:
                return lap
        lost = next((p for p in self.problems if p.startswith("manifest.json")), None)
        if lost and not self.laps:
            # "laps: none" would send the user looking for a lap that was never recorded.
            raise InputError(f"{self.path}: no lap {lap_id}: {lost}; without --lap the whole "
                             "recording is used")
        ids = ", ".join(str(lap.id) for lap in self.laps) or "none"
        raise InputError(f"{self.path}: no lap {lap_id}; laps: {ids}")

    def rows(self, lap: Lap) -> slice:
        """The prepared rows of a lap: ``t_start <= t < t_end`` on the grid."""
        t = self.prepared.t
        return slice(int(np.searchsorted(t, lap.t_start, side="left")),
                     int(np.searchsorted(t, lap.t_end, side="left")))

    def report_data(self):
        """This recording as :class:`analysis.report.RecordingData` (same preparation)."""
        from analysis.report import RecordingData

        src = self.source
        seat = src.channels.get("seat")
        if seat is None:
            seat = np.full((src.t.size, 3), np.nan)
        range_g = self.sensors[0].range_g if self.sensors else None
        return RecordingData.from_arrays(
            src.t, seat, src.channels.get("diff"), fs=self.rate_hz, seq=self.seq, flags=self.flags,
            laps=self.laps, gaps=self.gaps, name=self.name, range_g=range_g,
            metadata=dict(self.metadata, **{f"gravity_calibration_{k}": f"{f:.6f}"
                                            for k, f in self.calibration_factors().items()}),
            problems=self.problems + tuple(self.prepared.warnings),
            prepared=self.prepared)

    def field_record(self, lap_id: int | None = None) -> FieldRecord:
        """Seat z and differential z of a lap (or the whole recording) for modal and tune."""
        from analysis.evaluation import spectrum_pieces

        for sensor in ("seat", "diff"):
            if sensor not in self.prepared.channels:
                name = "differential" if sensor == "diff" else sensor
                raise InputError(f"{self.path}: the {name} sensor was not recorded (its ok flag "
                                 "is never set); the model needs both the seat and the "
                                 "differential")
        lap = None if lap_id is None else self.lap(lap_id)
        sl = slice(0, self.prepared.t.size) if lap is None else self.rows(lap)
        if sl.stop - sl.start < 10:
            raise InputError(f"{self.path}: {'lap ' + str(lap_id) if lap else 'recording'} "
                             "holds fewer than 10 samples")
        desc = self.name + (f" lap {lap_id}" if lap is not None else "")
        t = self.prepared.t[sl]
        pieces = spectrum_pieces(t.size, breaks=tuple(b - sl.start for b in self.breaks
                                                      if sl.start < b < sl.stop),
                                 t=t, label=desc)
        return FieldRecord(
            fs=self.fs, seat_z=self.prepared.channels["seat"][sl, 2],
            diff_z=self.prepared.channels["diff"][sl, 2],
            speed_kmh=None if lap is None else lap.speed_kmh, description=desc,
            notes=tuple(self.prepared.notes) + tuple(self.prepared.warnings) + self.problems,
            t=t, pieces=pieces, calibration=self.calibration_factors(),
            calibration_text=self.calibration_text())

    def calibration_text(self) -> str:
        """"seat ×0.9652, diff ×1.0031 (static gravity scaled to 1 g)", or "" if none."""
        cal = self.calibration_factors()
        if not cal:
            return ""
        return (", ".join(f"{k} ×{f:.4f}" for k, f in cal.items())
                + " (static gravity scaled to 1 g)")

    def calibration_factors(self) -> dict:
        """Sensor → the gain applied so that its static gravity is 1 g (empty: none applied)."""
        cal = getattr(self.prepared, "calibration", {}) or {}
        return {k: c.factor for k, c in cal.items() if c.applied}


def sensors_present(flags: np.ndarray) -> tuple[bool, bool]:
    """(seat, differential) recorded: a sensor whose ok flag is never set was not there."""
    f = np.asarray(flags)
    if f.size == 0:
        return True, True
    return bool(np.any(f & FLAG_SEAT_OK)), bool(np.any(f & FLAG_DIFF_OK))


def open_recording(path, *, fs: float | None = None, units: str | None = None,
                   range_g: float | None = None, start_s: float | None = None,
                   end_s: float | None = None, drop_held: bool = True,
                   strict_manifest: bool = False, calibrate_gravity: bool = False,
                   with_preparation: bool = True) -> Recording:
    """Read and prepare a recording (see the module docstring).

    Parameters
    ----------
    path : str or Path
        A session folder, one of its files, or a delimited text file of acceleration.
    fs, units, range_g
        For other tools' files: the rate when there is no time column (or to resample to),
        the units (detected from gravity otherwise) and the sensor range in g.
    start_s, end_s : float, optional
        Keep only this part, seconds after the first sample (the base of every time here).
    drop_held : bool
        Treat rows that repeat the previous row exactly as held, not as samples.
    strict_manifest : bool
        Refuse a session whose manifest had to be repaired (a report needs its laps).
    calibrate_gravity : bool
        Scale each sensor so that its static gravity is 1 g (the factor per sensor is in
        ``prepared.calibration``, and a note says so).
    with_preparation : bool
        False: the rows as read and checked (full scale, laps, gaps), ``prepared`` None; for
        readers that put the rows on their own grid (the road commands) and would discard it.
    """
    from analysis.errors import AnalysisInputError
    from analysis.preparation import prepare

    p = Path(path)
    if units is not None and units not in UNITS:
        raise InputError(f"unknown units {units!r}; use one of {', '.join(UNITS)}")
    if fs is not None and not (math.isfinite(fs) and fs > 0):
        raise InputError(f"--fs {fs!r} is not a positive sample rate in Hz")
    if not p.exists():
        raise InputError(f"{p}: no such file or folder; give a recording folder or a text file")
    if (p.is_dir() and export_folder(p) is None) or (
            p.name in _SESSION_FILES and (p.parent / "manifest.json").is_file()):
        rec = _read_session(p if p.is_dir() else p.parent, range_g, strict_manifest)
    else:
        src = _from_start(load_text(p, fs=fs, units=units, range_g=range_g))
        rec = Recording(path=str(p), name=p.name, source=src, prepared=None, laps=(), gaps=(),
                        sensors=tuple(SensorInfo(k, src.full_scale / G0 if src.full_scale
                                                 else None, tuple(src.columns.get(k, ())))
                                      for k in src.channels),
                        device={}, problems=())
    src = rec.source
    # Each sensor against its own range (a session's differential may be ±16 g, its seat ±4 g).
    scales = {s.name: s.range_g * G0 for s in rec.sensors if s.range_g} or src.full_scale
    _check_full_scale(src.channels, src.t, scales, p)
    if not with_preparation:
        return rec
    try:
        prepared = prepare(src.channels, t=src.t, fs=fs, start_s=start_s, end_s=end_s,
                           drop_held=drop_held, full_scale=scales, gaps=rec.gaps,
                           calibrate_gravity=calibrate_gravity)
    except AnalysisInputError as exc:
        raise InputError(f"{p}: {exc}") from exc
    return dataclasses.replace(rec, prepared=prepared)


def _from_start(src: ImportedRecording) -> ImportedRecording:
    """Another tool's rows with time in seconds from the record's start (the first row).

    Notes, stretches and gaps are then printed on the base of ``--start``/``--end``; a clock
    time or an epoch is kept only as a label in ``time_source``.
    """
    if src.t is None or src.t.size == 0 or float(src.t[0]) == 0.0:
        return src
    t0 = float(src.t[0])
    if "clock" in src.time_source:
        h, rem = divmod(t0 % 86400.0, 3600.0)
        label = f"clock {int(h):02d}:{int(rem // 60):02d}:{rem % 60:06.3f}"
    else:
        label = f"{t0:.6g} s in the file's time column"
    return dataclasses.replace(
        src, t=src.t - t0,
        time_source=f"{src.time_source}; seconds from the first sample ({label})")


def report_data(path, *, calibrate_gravity: bool = False):
    """A session folder as :class:`analysis.report.RecordingData`, for a report.

    ``calibrate_gravity`` scales each sensor so that its static gravity is 1 g (see
    :func:`open_recording`).

    Raises :class:`InputError` with one clear line for a missing folder, a file, a missing or
    corrupt manifest (a report needs the laps), or too few samples. Problems the session
    reader tolerates (a truncated last line) become report warnings.
    """
    from analysis.errors import AnalysisInputError

    folder = Path(path)
    if not folder.exists():
        raise InputError(f"no recording at {folder}; give a session folder (one with manifest.json)")
    if not folder.is_dir():
        raise InputError(f"{folder} is a file, not a recording; give the session folder that "
                         "holds it")
    recording = open_recording(folder, strict_manifest=True, calibrate_gravity=calibrate_gravity)
    try:
        return recording.report_data()
    except AnalysisInputError as exc:
        raise InputError(f"{folder}: {exc}") from exc


def _read_session(p: Path, range_g: float | None, strict: bool) -> Recording:
    """A session folder's rows, laps and gaps (not yet prepared)."""
    from tuktuk_tui.recording.folder import MANIFEST
    from tuktuk_tui.recording.session import Session

    with _warnings.catch_warnings(record=True) as caught:
        _warnings.simplefilter("always")
        session = Session.open(p)
        block = session.samples()
    problems = list(dict.fromkeys(list(session.problems) + [str(w.message) for w in caught]))
    if strict:
        fatal = [x for x in session.problems if MANIFEST in x]
        if fatal:
            raise InputError(f"{p}: {fatal[0].split(';')[0]}; a report needs the laps in a "
                             f"valid {MANIFEST} (restore it from a backup, or re-record)")
    if block.t.size < 2:
        raise InputError(f"{p}: the recording holds {block.t.size} samples; record for longer")
    t, seat, diff = (np.asarray(block.t, float), np.asarray(block.seat, float),
                     np.asarray(block.diff, float))
    seq, flags = np.asarray(block.seq), np.asarray(block.flags)
    t, seat, diff, seq, flags, origin = _session_from_start(t, seat, diff, seq, flags, problems)
    manifest = session.manifest
    device = manifest.get("device") if isinstance(manifest.get("device"), dict) else {}
    rg = range_g or _device_number(device, "range_g", problems,
                                   "clipping at the rail is not checked")
    ranges = {"seat": range_g or _device_number(device, "range_seat_g", problems,
                                                "the device range_g is used") or rg,
              "diff": range_g or _device_number(device, "range_diff_g", problems,
                                                "the device range_g is used") or rg}
    channels = _session_channels(p, t, seat, diff, flags, problems, ranges)
    laps, lap_problems = read_laps(session.laps, t_last=float(t[-1]) + origin, origin=origin)
    gaps, gap_problems = read_gaps(manifest.get("gaps"), origin)
    problems += lap_problems + gap_problems
    rate_hz = _device_number(device, "rate_hz", problems, "the rate is taken from the time stamps")
    base = f"seconds from the first sample (device clock {origin:.3f} s there)"
    src = ImportedRecording(
        path=str(p), source_format="tuktuk-session", channels=channels, t=t, fs=None,
        units="m/s^2", units_source="tuktuk session (samples.csv is m/s²)",
        time_source=f"t_s column (device micros, unwrapped); {base}",
        full_scale=float(rg) * G0 if rg else None,
        columns={k: [f"{k}_{a}" for a in "xyz"] for k in channels}, separator=",",
        decimal=".", header=True, notes=tuple(problems),
        metadata={"name": manifest.get("name"), "vehicle": manifest.get("vehicle"),
                  "device": device})
    meta = {k: manifest.get(k) for k in ("vehicle", "created", "notes", "status")
            if manifest.get(k)}
    meta["time_base"] = base
    if device.get("firmware"):
        meta["firmware"] = device["firmware"]
    sensors = tuple(SensorInfo(k, float(ranges[k]) if ranges[k] else None,
                               tuple(src.columns[k])) for k in channels)
    return Recording(str(p), p.resolve().name, src, None, laps, gaps, sensors, dict(device),
                     tuple(dict.fromkeys(problems)), seq, flags, meta, rate_hz, origin)


def _session_from_start(t, seat, diff, seq, flags, problems: list) -> tuple:
    """Rows sorted by device time (repeated times dropped), times from the first sample.

    Returns ``(t, seat, diff, seq, flags, origin)``: ``t`` in seconds from the first sample,
    ``origin`` the device time of that sample (the manifest's laps and gaps are read less it).
    """
    order = np.argsort(t, kind="stable")
    keep = np.concatenate([[True], np.diff(t[order]) > 0])
    if not np.all(order == np.arange(t.size)) or not np.all(keep):
        dropped = int(np.count_nonzero(~keep))
        problems.append("samples sorted by time" + (
            f", {dropped} with repeated times dropped" if dropped else ""))
        order = order[keep]
        t, seat, diff, seq, flags = t[order], seat[order], diff[order], seq[order], flags[order]
    origin = float(t[0])
    return t - origin, seat, diff, seq, flags, origin


def _session_channels(p: Path, t, seat, diff, flags, problems: list, ranges: dict) -> dict:
    """The sensors a session recorded, checked for missing values, full scale and gravity."""
    seat_ok, diff_ok = sensors_present(flags)
    channels = {}
    if seat_ok:
        channels["seat"] = seat
    else:
        problems.append("no seat sensor data (seat_ok never set): the differential is "
                        "evaluated, which is not a seat position")
    if diff_ok and np.any(diff != 0):
        channels["diff"] = diff
    elif seat_ok:
        problems.append("no differential sensor data (diff_ok never set): seat only")
    if not channels:
        raise InputError(f"{p}: neither sensor was recorded (seat_ok and diff_ok never set); "
                         "check the wiring and record again")
    for name, arr in channels.items():
        bad_rows = ~np.isfinite(arr).all(axis=1)
        if bad_rows.any():
            raise InputError(f"{p}: {int(bad_rows.sum())} rows of {name} samples are empty or NaN "
                             f"(first at t = {t[bad_rows][0]:.3f} s); samples.csv was edited or "
                             "damaged: fix or remove those rows")
    _check_full_scale(channels, t, {k: float(r) * G0 for k, r in ranges.items() if r}, p)
    check_gravity(next(iter(channels.values())), "m/s^2", "session samples are m/s²")
    return channels


#: How far past its full scale a value may read and still be a measurement: 5 %. A count of
#: ±32767 is just under the range; a gain correction (the MPU-6050's sensitivity tolerance is
#: ±3 %) or a phone's calibrated output lifts the rail by a few per cent at most.
FULL_SCALE_TOLERANCE = 1.05


def _check_full_scale(channels: dict, t, full_scale, p: Path) -> None:
    """Refuse values a sensor of the known full scale cannot have produced (damaged data).

    ``full_scale`` is one range in m/s² for every sensor, or sensor → range. Every command
    reads through here, so ``analyze``, ``report``, ``modal`` and ``tune`` refuse the same file
    with the same line. A sensor cannot report more than its full scale
    (:data:`FULL_SCALE_TOLERANCE` aside): a value beyond it is not a measurement (values at
    the rail are clipping, reported as such).
    """
    if not full_scale:
        return
    for name, arr in channels.items():
        scale = full_scale.get(name) if isinstance(full_scale, dict) else full_scale
        if not scale:
            continue
        bad = np.abs(arr) > FULL_SCALE_TOLERANCE * scale
        if bad.any():
            rows = bad.any(axis=1)
            first = "" if t is None else f", first at t = {t[rows][0]:.3f} s"
            raise InputError(
                f"{p}: {int(bad.sum())} {name} values beyond the sensor's "
                f"±{scale / G0:g} g full scale (largest {np.abs(arr).max():.3g} m/s²"
                f"{first}): the recording is damaged; remove those rows, or give the right "
                "range")


def _device_number(device: dict, key: str, problems: list, consequence: str) -> float | None:
    """A positive number from the manifest's device entry, or None with a problem noted."""
    value = device.get(key)
    if value is None or value == "":
        return None
    try:
        number = float(value)
    except (TypeError, ValueError):
        number = math.nan
    if not (math.isfinite(number) and number > 0):
        problems.append(f"device {key} {value!r} in manifest.json is not a positive number: "
                        f"ignored, {consequence}")
        return None
    return number
