"""Segments of a lap found from the vehicle's motion, checked against the helper's marks.

Curves come from the seat's lateral acceleration (with the radius v²/|a_y| at the lap's speed and
the turning direction), hills from the slow tilt of the seat sensor's gravity vector (the grade),
straights lie between. Each proposed boundary is matched to the nearest mark (one to one, within
3 s): a mark more than --late seconds after (or before) its boundary is shown late (early), a
boundary with no mark is missed, a mark with no boundary is extra. The "accept" lines are the
marks that taking the proposal would write. Assumes a steady lap speed and sensor axes that follow
the vehicle (x forward, y left, z up).

RECORDING is a tuktuk session folder (laps from its manifest; --lap N picks one) or an
accelerometer text file (one lap: give --speed for the radii).

examples:
  tuktuk segments recordings/demo-paper-plan --lap 1
  tuktuk segments recordings/demo-paper-plan --lap 5 --json
  tuktuk segments ride.csv --speed 30
"""

from __future__ import annotations

import argparse
import json
import math
import sys
import unicodedata
from dataclasses import dataclass, field

import numpy as np

from tuktuk_tui.errors import InputError

__all__ = ["add_arguments", "run", "LapRecord", "read_laps", "plain", "segments_report"]


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """Options of ``tuktuk segments``."""
    parser.add_argument("recording", metavar="RECORDING", help="session folder or text file")
    parser.add_argument("--lap", type=int, default=None, metavar="N",
                        help="the lap's id in the session (required when it has several)")
    parser.add_argument("--speed", type=float, default=None, metavar="KMH",
                        help="the lap's steady speed (default: the test plan's for the lap)")
    parser.add_argument("--late", type=float, default=1.0, metavar="S",
                        help="a mark further than this from its boundary is late/early (1 s)")
    parser.add_argument("--json", action="store_true", help="machine-readable output")


@dataclass(frozen=True)
class LapRecord:
    """One lap on a uniform time grid: seat and differential (n, 3) m/s², gravity included.

    marks : the helper's (segment name, t) marks in the lap; ``notes`` what was done to the
    samples (gaps bridged, grid).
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


def plain(text) -> str:
    """A person's or device's text for the terminal: control characters removed."""
    return "".join(ch for ch in str(text) if unicodedata.category(ch)[0] != "C")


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


def read_laps(path, lap: int | None = None) -> list[LapRecord]:
    """The laps of a recording (all, or lap id ``lap``), each on a uniform grid.

    This is the one place the road commands read a recording.
    """
    from tuktuk_tui.recording.loader import open_recording
    from tuktuk_tui.recording.repair import INTERRUPTED

    opened = open_recording(path)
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
    if seat is None:
        if len(rec.channels) != 1:
            raise InputError(f"{path}: no seat sensor among {', '.join(rec.channels)}; "
                             "shocks and segments are the seat's")
        seat, t, fs, notes = _foreign_sensor(next(iter(rec.channels.values())), t)
    else:
        device = rec.metadata.get("device") or {}
        fs = float(device.get("rate_hz") or round(1.0 / float(np.median(np.diff(t)))))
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
                             diff=grid["diff"], marks=marks, notes=tuple(notes + lap_notes)))
    return out


def segments_report(lap: LapRecord, *, speed_kmh: float | None = None, late_s: float = 1.0):
    """The proposal and, when the lap has marks, its reconciliation (None otherwise)."""
    from analysis.segmentation import find_segments, reconcile

    speed = speed_kmh if speed_kmh is not None else lap.speed_kmh
    proposal = find_segments(lap.seat, lap.fs, speed_kmh=speed, t0=lap.t0)
    return proposal, (reconcile(proposal, lap.marks, late_s=late_s) if lap.marks else None)


def _r(x, nd: int = 3):
    return None if x is None else round(float(x), nd)


def _as_json(lap: LapRecord, proposal, recon) -> dict:
    return {
        "recording": lap.source, "lap": lap.lap, "speed_kmh": proposal.speed_kmh,
        "fs_hz": lap.fs, "t_start": _r(lap.t0),
        "settings": {"lateral_threshold_m_s2": proposal.lateral_threshold,
                     "grade_threshold": proposal.grade_threshold,
                     "cutoff_hz": proposal.cutoff_hz, "min_duration_s": proposal.min_duration_s,
                     "late_s": None if recon is None else recon.late_s,
                     "match_window_s": None if recon is None else recon.window_s},
        "segments": [{"kind": s.kind, "label": s.label, "t_start": _r(s.t_start),
                      "t_end": _r(s.t_end), "direction": s.direction,
                      "radius_m": _r(s.radius_m, 1), "lateral_m_s2": _r(s.lateral),
                      "grade": _r(s.grade, 4)} for s in proposal.segments],
        "checks": [] if recon is None else [
            {"status": c.status, "boundary_t": _r(c.boundary_t), "mark_t": _r(c.mark_t),
             "mark": c.mark_name, "found": c.segment, "delay_s": _r(c.delay_s)}
            for c in recon.checks],
        "accepted": [] if recon is None else [{"name": n, "t": _r(t)} for n, t in recon.accepted],
        "assumptions": list(proposal.assumptions), "notes": list(lap.notes),
    }


def _print_text(lap: LapRecord, proposal, recon) -> None:
    speed = f"{proposal.speed_kmh:g} km/h" if proposal.speed_kmh else "speed unknown: no radii"
    title = f"lap {lap.lap}" if lap.lap is not None else "the record"
    print(f"{plain(lap.source)} {title} ({speed}): {len(proposal.segments)} segments found from "
          f"the motion, {len(lap.marks)} marks")
    print(f"{'start s':>9} {'end s':>8}  {'found':<26} {'mark':<20} check")
    checks = {} if recon is None else {c.boundary_t: c for c in recon.checks if c.boundary_t
                                       is not None}
    for s in proposal.segments:
        c = checks.get(s.t_start)
        mark = "-" if c is None or c.mark_name is None else plain(c.mark_name)[:20]
        check = "" if c is None else c.status + (f" {c.delay_s:+.2f} s" if c.delay_s is not None
                                                 else "")
        print(f"{s.t_start:9.2f} {s.t_end:8.2f}  {s.label:<26} {mark:<20} {check}")
    if recon is not None:
        for c in recon.checks:
            if c.status == "extra":
                print(f"{c.mark_t:9.2f} {'':8}  {'(no boundary)':<26} "
                      f"{plain(c.mark_name)[:20]:<20} extra")
        counts = ", ".join(f"{recon.count(k)} {k}" for k in ("ok", "late", "early", "missed",
                                                            "extra"))
        print(f"marks: {counts} (late/early: more than {recon.late_s:g} s from the boundary)")
        print("accept writes: " + ", ".join(f"{plain(n)} {t:.2f}" for n, t in recon.accepted))
    for note in (*proposal.assumptions, *lap.notes):
        # Curves and grades read off the sensor's own x and y are only the route's when the
        # sensor's axes are the vehicle's: say so first, not among the notes.
        print(f"{'warning' if 'not the vehicle' in note else 'note'}: {note}")


def run(args: argparse.Namespace) -> int:
    """Run ``tuktuk segments``."""
    if args.speed is not None and not (math.isfinite(args.speed) and args.speed > 0):
        raise InputError(f"--speed {args.speed:g}: give the lap's positive speed in km/h")
    if not (math.isfinite(args.late) and args.late > 0):
        raise InputError(f"--late {args.late:g}: give a positive number of seconds")
    laps = read_laps(args.recording, args.lap)
    if len(laps) > 1:
        ids = ", ".join(str(x.lap) for x in laps)
        raise InputError(f"{args.recording} has {len(laps)} laps ({ids}); choose one with --lap")
    lap = laps[0]
    proposal, recon = segments_report(lap, speed_kmh=args.speed, late_s=args.late)
    if args.json:
        json.dump(_as_json(lap, proposal, recon), sys.stdout, indent=1, ensure_ascii=False)
        print()
    else:
        _print_text(lap, proposal, recon)
    return 0
