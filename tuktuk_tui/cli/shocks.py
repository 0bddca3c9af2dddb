"""Repeated shocks on the seat: ISO 2631-5:2018 per lap, per segment and per recording, and the
table of shock events.

ISO 2631-1 sends a ride with crest factors over 9 to the methods for repeated shocks; this is
ISO 2631-5:2018's (clause 5, vertical axis): the seat's z acceleration through the seat-to-spine
transfer function, the acceleration dose D_z of the positive spinal-response peaks, the daily dose
D_zd for --exposure hours a day, and Annex C's daily compressive stress S_d, stress variable R and
probability of a lumbar injury P for the person of --sex, --age, --years and --days. The
recording's row takes the laps' peaks together over their total time; a segment's row takes the
peaks inside the segment's occurrences (the spine response runs over the whole lap). Daily values
assume the measured ride stands for the whole exposure.

Shock events: peaks of the seat's z (gravity removed) over --threshold, at least --min-interval
apart, with the lap and segment, the share of the lap's Wk VDV⁴ around the peak, and whether the
differential peaked first (road input through the wheel) or not.

examples:
  tuktuk shocks recordings/demo-paper-plan
  tuktuk shocks recordings/demo-paper-plan --lap 2 --exposure 6 --json
  tuktuk shocks recordings/demo-paper-plan --sex female --age 30 --years 10 --days 200
"""

from __future__ import annotations

import argparse
import json
import math
import sys

from tuktuk_tui.cli.segments import LapRecord, plain, read_laps
from tuktuk_tui.errors import InputError

__all__ = ["add_arguments", "run", "shocks_report"]


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """Options of ``tuktuk shocks``."""
    parser.add_argument("recording", metavar="RECORDING", help="session folder or text file")
    parser.add_argument("--lap", type=int, default=None, metavar="N", help="only this lap")
    parser.add_argument("--exposure", type=float, default=8.0, metavar="HOURS",
                        help="daily exposure to this ride, hours (default 8)")
    parser.add_argument("--sex", choices=("male", "female"), default="male",
                        help="Annex C model person (default male, 82 kg)")
    parser.add_argument("--age", type=float, default=20.0, metavar="YEARS",
                        help="age at which the exposure started (default 20)")
    parser.add_argument("--years", type=int, default=20, help="years of exposure (default 20)")
    parser.add_argument("--days", type=float, default=240.0,
                        help="days of exposure a year (default 240)")
    parser.add_argument("--threshold", type=float, default=2.5, metavar="M_S2",
                        help="|seat z| a shock reaches, m/s² (default 2.5)")
    parser.add_argument("--min-interval", type=float, default=0.5, metavar="S",
                        help="shocks closer than this are one (default 0.5 s)")
    parser.add_argument("--json", action="store_true", help="machine-readable output")


def shocks_report(laps, *, exposure_h: float, subject, threshold: float,
                  min_interval_s: float):
    """The :class:`analysis.shock_summary.ShockSummary` of the laps read by ``read_laps``."""
    from analysis.shock_summary import LapSignal, summarize_shocks

    signals = [LapSignal(label=_label(lap), seat_z=lap.seat[:, 2], fs=lap.fs, t0=lap.t0,
                         diff_z=None if lap.diff is None else lap.diff[:, 2], marks=lap.marks)
               for lap in laps]
    return summarize_shocks(signals, exposure_h=exposure_h, subject=subject,
                            threshold=threshold, min_interval_s=min_interval_s)


def _label(lap: LapRecord) -> str:
    if lap.lap is None:
        return "record"
    return f"lap {lap.lap}" + (f" {lap.speed_kmh:g} km/h" if lap.speed_kmh else "")


def _dose_json(d) -> dict:
    return {"measured_s": round(d.measured_s, 3), "acceleration_dose_m_s2": d.acceleration_dose,
            "daily_dose_m_s2": d.daily_dose, "compressive_stress_mpa": d.compressive_stress,
            "risk_R": d.risk, "probability": d.probability, "risk_band": d.risk_band,
            "response_peaks": d.peaks, "largest_peak_m_s2": d.largest_peak}


def _as_json(path: str, laps, summary, notes) -> dict:
    from analysis.shocks import ASSUMPTIONS

    whole = summary.recording
    lap_of = {_label(lap): lap for lap in laps}
    return {
        "recording": path, "method": whole.clause,
        "exposure_h": whole.exposure_h,
        "subject": {"sex": whole.subject.sex, "start_age": whole.subject.start_age,
                    "years": whole.subject.years, "days_per_year": whole.subject.days_per_year},
        "all_laps": _dose_json(whole),
        "laps": [{"lap": lap.lap, "speed_kmh": lap.speed_kmh, "run": lap.run,
                  **_dose_json(x.dose), "shocks": len(x.table.events),
                  "road_input": sum(1 for e in x.table.events if e.road_input)}
                 for lap, x in zip(laps, summary.laps)],
        "segments": [{"segment": name, **_dose_json(d), "shocks": count}
                     for name, d, count in summary.segments],
        "shocks": [{"t": round(e.t_s, 3), "lap": lap_of[label].lap, "segment": e.segment,
                    "peak_m_s2": round(e.peak, 3), "vdv4_share": round(e.vdv_share, 4),
                    "road_input": e.road_input,
                    "lead_s": None if e.lead_s is None else round(e.lead_s, 3)}
                   for label, e in summary.events],
        "shock_definition": summary.definition,
        "warnings": list(whole.notes), "assumptions": list(ASSUMPTIONS), "notes": list(notes),
    }


def _row(name: str, d, shocks: str) -> str:
    return (f"{plain(name)[:16]:<16} {d.measured_s:7.1f} {d.acceleration_dose:7.2f} "
            f"{d.daily_dose:7.2f} {d.compressive_stress:6.3f} {d.risk:5.2f} "
            f"{100 * d.probability:5.1f} {d.risk_band:<9} {shocks}")


def _print_text(path: str, laps, summary, notes) -> None:
    from analysis.shocks import ASSUMPTIONS

    whole = summary.recording
    s = whole.subject
    print(f"{plain(path)}: ISO 2631-5:2018 multiple shocks, seat z")
    print(f"daily values for {whole.exposure_h:g} h a day; Annex C: {s.sex} from age "
          f"{s.start_age:g}, {s.years} years, {s.days_per_year:g} days a year")
    for warning in whole.notes:
        print(f"warning: {warning}")
    print(f"{'':<16} {'time s':>7} {'D_z':>7} {'D_zd':>7} {'S_d MPa':>6} {'R':>5} "
          f"{'P %':>5} {'risk':<9} shocks (road input)")
    for x in summary.laps:
        road = sum(1 for e in x.table.events if e.road_input)
        print(_row(x.label, x.dose, f"{len(x.table.events)} ({road})"))
    print(_row("all laps", whole, str(len(summary.events))))
    if summary.segments:
        print("per segment (all its occurrences):")
        for name, d, count in summary.segments:
            print(_row(name, d, str(count)))
    print("D_z, D_zd in m/s² (Formulae 3, 4); S_d, R, P: Annex C (C.1, C.3, C.5), Table C.2 band")
    lap_of = {_label(lap): lap for lap in laps}
    if summary.events:
        print(f"shocks: {summary.definition}")
        print(f"{'t s':>9} {'lap':>4} {'segment':<16} {'peak m/s²':>9} {'VDV⁴ %':>7}  road input")
        for label, e in summary.events:
            lap = lap_of[label].lap
            road = ("-" if e.road_input is None else
                    f"yes, {1000 * e.lead_s:.0f} ms before" if e.road_input else "no")
            print(f"{e.t_s:9.2f} {'' if lap is None else lap:>4} "
                  f"{plain(e.segment or '-')[:16]:<16} {e.peak:9.2f} {100 * e.vdv_share:7.1f}  "
                  f"{road}")
    else:
        print(f"no shocks: {summary.definition}")
    for note in (*ASSUMPTIONS, *notes):
        print(f"note: {note}")


def run(args: argparse.Namespace) -> int:
    """Run ``tuktuk shocks``."""
    from analysis.shocks import Subject

    for name in ("exposure", "threshold", "min_interval", "days"):
        value = getattr(args, name)
        if not (math.isfinite(value) and value > 0):
            raise InputError(f"--{name.replace('_', '-')} {value:g}: give a positive number")
    if args.years < 1 or not (math.isfinite(args.age) and 0 <= args.age < 100):
        raise InputError("--years must be 1 or more and --age between 0 and 100")
    laps = read_laps(args.recording, args.lap)
    subject = Subject(sex=args.sex, start_age=args.age, years=args.years,
                      days_per_year=args.days)
    summary = shocks_report(laps, exposure_h=args.exposure, subject=subject,
                            threshold=args.threshold, min_interval_s=args.min_interval)
    notes = list(dict.fromkeys(n for lap in laps for n in lap.notes))
    if args.json:
        json.dump(_as_json(args.recording, laps, summary, notes), sys.stdout, indent=1,
                  ensure_ascii=False)
        print()
    else:
        _print_text(args.recording, laps, summary, notes)
    return 0
