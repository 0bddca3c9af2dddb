"""Write a publishable report bundle of a recording.

Evaluates a session folder -- comfort per lap and segment (ISO 2631-1), run agreement,
driver exposure (A(8), EU action and limit values), spectra and transmissibility, the
modal 10 % check, tuning on the recording's own laps, data quality and provenance -- and
writes report.md with figures/*.png, one self-contained report.html, report.json and
tables/*.csv into --out (default: ./<recording>-report).

Two runs on the same recording give identical files except provenance.generated_at in
report.json (set SOURCE_DATE_EPOCH to fix it too).

examples:
  tuktuk report recordings/demo-paper-plan
  tuktuk report recordings/demo-paper-plan --out /tmp/demo-report --format md,json
  tuktuk report recordings/demo-paper-plan --json     # summary on stdout
"""

from __future__ import annotations

import argparse
from pathlib import Path

from tuktuk_tui.errors import InputError

__all__ = ["add_arguments", "run"]


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """Options of ``tuktuk report``."""
    parser.add_argument("recording", metavar="RECORDING", help="session folder (has manifest.json)")
    parser.add_argument(
        "--out", metavar="DIR", default=None,
        help="output folder (default: ./<recording name>-report)",
    )
    parser.add_argument(
        "--format", default="md,html,json", metavar="LIST",
        help="comma-separated: md, html, json, csv, png (default md,html,json; "
        "CSV tables are always written, PNG figures with md or html)",
    )
    parser.add_argument(
        "--json", action="store_true",
        help="print a JSON summary (files written, verdicts) on stdout instead of text",
    )
    parser.add_argument(
        "--calibrate-gravity", action="store_true",
        help="scale each sensor so that its static gravity is 1 g (the factor per sensor is "
        "printed and in report.json)",
    )
    parser.add_argument(
        "--paper", action="store_true",
        help="also write paper/: LaTeX booktabs tables (comfort, modal check, tuning), a "
        "methods paragraph from the provenance, and the vector (SVG) figures",
    )


def _formats(text: str) -> tuple[str, ...]:
    from tuktuk_tui.bundle.writer import FORMATS

    items = tuple(dict.fromkeys(x.strip().lower() for x in text.split(",") if x.strip()))
    bad = [x for x in items if x not in FORMATS]
    if bad or not items:
        raise InputError(
            f"unknown --format {', '.join(bad) or repr(text)}; use a comma-separated list of "
            f"{', '.join(FORMATS)}"
        )
    return items


def run(args: argparse.Namespace) -> int:
    """Build the report and write the bundle; 0 on success."""
    formats = _formats(args.format)
    recording = Path(args.recording)
    import sys

    from tuktuk_tui.bundle.writer import BundleWriteError, make_report, write_bundle
    from tuktuk_tui.jsonout import dumps
    from tuktuk_tui.recording.road_events import road_events_or_reason

    report = make_report(recording, calibrate_gravity=args.calibrate_gravity)
    road, why_not = road_events_or_reason(recording)
    if road is None:
        print(f"tuktuk report: note: no shock table or time history: {why_not}", file=sys.stderr)
    out = Path(args.out) if args.out else Path.cwd() / f"{report.recording}-report"
    try:
        written = write_bundle(report, out, formats, paper=args.paper, road=road)
    except BundleWriteError as exc:  # the disk, not the input: exit 1, one line
        print(f"tuktuk report: error: {exc}", file=sys.stderr)
        return 1
    flagged = [a for a in report.comfort.agreement if a.flagged]
    # The gain --calibrate-gravity applied per sensor, as report.json's provenance holds it.
    prefix = "recording.gravity_calibration_"
    calibration = {k[len(prefix):]: float(v) for k, v in report.provenance.settings
                   if k.startswith(prefix)}
    if args.json:
        print(
            dumps(
                {
                    "recording": report.recording,
                    "out": str(out),
                    "files": [str(p) for p in written],
                    "laps": len(report.comfort.laps()),
                    "runs_flagged": len(flagged),
                    "modal_verdict": report.modal.verdict,
                    "warnings": list(report.warnings),
                    "calibration": calibration,
                },
                sort_keys=True,
            )
        )
    else:
        print(f"report of {report.recording}: {len(written)} files in {out}")
        for p in written:
            if p.parent == out:
                print(f"  {p}")
        print(f"  + {sum(1 for p in written if p.parent != out)} figures and tables")
        if calibration:
            print("  calibrated: " + ", ".join(f"{k} ×{f:.4f}" for k, f in calibration.items())
                  + " (static gravity scaled to 1 g)")
        if flagged:
            print(f"  {len(flagged)} run comparisons differ by more than 10 %")
        for w in report.warnings:
            print(f"  warning: {w}")
    return 0
