"""The laps of a recording on a uniform grid, as the road commands and views read them.

:func:`read_laps` is the one place ``tuktuk shocks``, ``tuktuk segments``, the lap history view
and the report bundle's time histories and shock tables read a recording: through
:func:`tuktuk_tui.recording.loader.open_recording`, the rows as recorded (gravity in: the segment
finder reads the grade from its tilt), a sensor mounted upside down turned so gravity is +z,
gaps bridged on a uniform grid and said so in each lap's ``notes``. Times count from the
record's first sample, as the loader reads them; the device clock there is ``record_t0``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from tuktuk_tui.errors import InputError

__all__ = ["LapRecord", "read_laps"]


@dataclass(frozen=True)
class LapRecord:
    """One lap on a uniform time grid: seat and differential (n, 3) m/s², gravity included.

    t0 and marks : the lap's first grid time and the helper's (segment name, t) marks, s from
    the recording's first sample; ``notes`` what was done to the samples (gaps bridged, grid)
    and the time base; ``record_t0`` the device clock at the recording's first sample, s (a
    label: add it to get device time, as the manifest stores it).
    """

    source: str
    lap: int | None
    speed_kmh: float | None
    run: int | None
    fs: float
    t0: float
    seat: np.ndarray = field(repr=False)
    diff: np.ndarray | None = field(repr=False)
    marks: tuple[tuple[str, float], ...]
    notes: tuple[str, ...]
    record_t0: float = 0.0


def _uniform(t: np.ndarray, values: dict, fs: float) -> tuple[float, dict, list[str]]:
    """Samples on a uniform grid at ``fs`` from ``t[0]``; gaps are bridged and said so."""
    dt = np.diff(t)
    gap = dt > 1.5 / fs
    notes = []
    if np.any(gap):
        notes.append(f"{int(gap.sum())} gaps ({float(dt[gap].sum()):.2f} s) bridged by linear "
                     "interpolation: nothing was measured there")
    n = int(math.floor((t[-1] - t[0]) * fs)) + 1
    grid = t[0] + np.arange(n) / fs
    out = {k: (None if v is None else np.column_stack([np.interp(grid, t, v[:, c])
                                                       for c in range(v.shape[1])]))
           for k, v in values.items()}
    return float(t[0]), out, notes


def _upright(acc: np.ndarray, name: str) -> tuple[np.ndarray, str | None]:
    """A session sensor mounted more than 20° from z-up turned so gravity is +z (ISO 2631-5
    counts the compressive, positive peaks of z: an upside-down sensor would count the wrong
    ones)."""
    from analysis.preprocess import project_gravity

    g = project_gravity(acc)
    if g.tilt_deg <= 20.0:
        return acc, None
    return g.acceleration + [0.0, 0.0, g.gravity_magnitude], (
        f"{name} sensor {g.tilt_deg:.0f}° from z-up: turned so gravity is +z; its x and y are "
        "then not the vehicle's forward and left")


def _foreign_sensor(acc: np.ndarray, t: np.ndarray):
    """Another tool's one sensor as the seat: repeated rows dropped, gravity turned to +z."""
    from analysis.preprocess import detect_held_samples, project_gravity

    notes = ["the file's one sensor is taken as the seat"]
    held = detect_held_samples(acc, t)
    if held.fraction > 0.05:
        acc, t = acc[held.keep], t[held.keep]
        notes.append(f"{100 * held.fraction:.0f} % of the rows repeated the previous one "
                     f"(true rate {held.true_rate_hz:.1f} Hz): dropped")
    dt = np.diff(t)
    step = float(np.median(dt)) if dt.size else 0.0
    if not step > 0 or 1.0 / step < 10.0:
        raise InputError(f"the file's time steps are {step:g} s apart (below 10 Hz): too slow for "
                         "shocks and segments; check the file's time column and its units "
                         "(tuktuk analyze says what the reader took)")
    fs = float(round(1.0 / step))
    if np.std(dt) > 0.05 * np.median(dt):
        notes.append(f"irregular sampling (step {1000 * np.median(dt):.1f} ± "
                     f"{1000 * np.std(dt):.1f} ms): resampled to {fs:g} Hz by interpolation")
    g = project_gravity(acc)
    notes.append(f"sensor tilted {g.tilt_deg:.0f}° from the vertical: turned so gravity is +z; "
                 "x and y are the sensor's, not the vehicle's forward and left")
    return g.acceleration + [0.0, 0.0, g.gravity_magnitude], t, fs, notes


def _session_rate(device, t: np.ndarray) -> tuple[float, str | None]:
    """The manifest's device rate, or the median time step's when it is not a positive
    number (a hand-edited manifest): the samples' own times decide then, and a note says so."""
    value = device.get("rate_hz") if isinstance(device, dict) else None
    try:
        fs = float(value)
    except (TypeError, ValueError):
        fs = math.nan
    if math.isfinite(fs) and fs > 0:
        return fs, None
    measured = float(round(1.0 / float(np.median(np.diff(t)))))
    if value is None:
        return measured, None
    return measured, (f"manifest device rate_hz {value!r} is not a positive number: "
                      f"{measured:g} Hz from the samples' time steps")


def read_laps(path, lap: int | None = None) -> list[LapRecord]:
    """The laps of a recording (all, or lap id ``lap``), each on a uniform grid.

    This is the one place the road commands read a recording.
    """
    from tuktuk_tui.recording.loader import open_recording
    from tuktuk_tui.recording.repair import INTERRUPTED

    # The rows go on this module's own grid (gravity kept): the loader's preparation would be
    # computed and discarded.
    opened = open_recording(path, with_preparation=False)
    # The rows as read (gravity in: the segment finder reads the grade from its tilt), and the
    # manifest's laps as the one loader read them (an open lap already runs to the last sample).
    rec = opened.source
    manifest_laps = [{"id": x.id, "speed_kmh": x.speed_kmh, "run": x.run, "t_start": x.t_start,
                      "t_end": x.t_end,
                      "segments": [{"name": sg.name, "t": sg.t_start} for sg in x.segments]}
                     for x in opened.laps]
    seat, diff = rec.channels.get("seat"), rec.channels.get("diff")
    t = (np.arange(next(iter(rec.channels.values())).shape[0]) / float(rec.fs) if rec.t is None
         else np.asarray(rec.t, dtype=float))
    notes: list[str] = [p for p in opened.problems if p.startswith(INTERRUPTED)]
    if rec.source_format == "tuktuk-session":
        notes.append(f"times in seconds from the recording's first sample (device clock "
                     f"{opened.device_t0:.3f} s there)")
    if seat is None:
        if len(rec.channels) != 1:
            raise InputError(f"{path}: no seat sensor among {', '.join(rec.channels)}; "
                             "shocks and segments are the seat's")
        seat, t, fs, notes = _foreign_sensor(next(iter(rec.channels.values())), t)
    else:
        fs, note = _session_rate(rec.metadata.get("device") or {}, t)
        notes += [note] if note else []
        seat, note = _upright(seat, "seat")
        notes += [note] if note else []
        if diff is not None:
            diff, note = _upright(diff, "differential")
            notes += [note] if note else []
    end = float(t[-1]) + 1.0 / fs
    # An open lap (the recording stopped inside it) runs to the last sample.
    laps = [{**x, "t_end": end if x.get("t_end") is None else x["t_end"]}
            for x in manifest_laps if x.get("t_start") is not None] or [
        {"id": None, "t_start": float(t[0]), "t_end": end}]
    if lap is not None:
        if not manifest_laps:
            raise InputError("--lap only applies to tuktuk session folders")
        laps = [x for x in laps if x.get("id") == lap]
        if not laps:
            ids = ", ".join(str(x.get("id")) for x in manifest_laps)
            raise InputError(f"{path}: no lap {lap}; the laps are {ids}")
    out = []
    for x in laps:
        keep = (t >= x["t_start"]) & (t < x["t_end"])
        if keep.sum() < 2:
            raise InputError(f"{path}: lap {x.get('id')} holds no samples")
        t0, grid, lap_notes = _uniform(t[keep], {"seat": seat[keep],
                                                 "diff": None if diff is None else diff[keep]},
                                       fs)
        marks = tuple((str(s.get("name", "")), float(s["t"])) for s in x.get("segments") or ()
                      if s.get("t") is not None)
        out.append(LapRecord(source=str(path), lap=x.get("id"), speed_kmh=x.get("speed_kmh"),
                             run=x.get("run"), fs=fs, t0=t0, seat=grid["seat"],
                             diff=grid["diff"], marks=marks, notes=tuple(notes + lap_notes),
                             record_t0=opened.device_t0))
    return out
