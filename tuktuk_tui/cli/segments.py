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

from tuktuk_tui.errors import InputError
from tuktuk_tui.recording.lap_signals import LapRecord, read_laps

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


def plain(text) -> str:
    """A person's or device's text for the terminal: control characters removed."""
    return "".join(ch for ch in str(text) if unicodedata.category(ch)[0] != "C")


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
