"""Export a recording's samples as CSV: all, one lap, or one segment (in every lap or one).

Columns: seq,t_s,seat_x,seat_y,seat_z,diff_x,diff_y,diff_z,flags (m/s², device seconds),
then lap,segment. --list shows the laps and segment marks instead.
"""

from __future__ import annotations

import argparse

__all__ = ["add_arguments", "run"]


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """Options of ``tuktuk export``."""
    parser.add_argument("recording", metavar="RECORDING", help="a session folder")
    parser.add_argument("--lap", type=int, metavar="N", help="only lap N")
    parser.add_argument("--segment", metavar="NAME", help="only segment NAME")
    parser.add_argument("--out", metavar="FILE",
                        help="output CSV (default <recording>[-lapN][-segment].csv here)")
    parser.add_argument("--list", action="store_true", help="list laps and segments only")
    parser.add_argument("--json", action="store_true", help="machine-readable result on stdout")


def run(args: argparse.Namespace) -> int:
    """Write the CSV (or list the laps)."""
    import json
    import re
    import sys
    import warnings
    from pathlib import Path

    from tuktuk_tui.recording.manifest import lap_label
    from tuktuk_tui.recording.session import Session, SessionWarning

    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always", SessionWarning)
        session = Session.open(args.recording)
        if args.list:
            laps = session.laps
            if args.json:
                print(json.dumps({"recording": str(session.path), "laps": laps,
                                  "gaps": session.gaps}, indent=1))
            else:
                # Seconds from the record's first sample, as every other command prints them;
                # the CSV itself (and the JSON above, the manifest's entries) keep device seconds.
                origin = _first_sample_t(session)
                if laps:
                    print(f"times: seconds from the first sample (device clock {origin:.3f} s "
                          "there)")
                for lap in laps:
                    end = "open" if lap["t_end"] is None else f"{lap['t_end'] - origin:.2f}"
                    print(f"lap {lap['id']}: {lap_label(lap['speed_kmh'], lap['run'])}, "
                          f"{lap['t_start'] - origin:.2f}–{end} s, "
                          f"{len(lap['segments'])} segments")
                    for name, t0, t1 in session.segment_ranges(lap["id"]):
                        print(f"    {t0 - origin:9.2f}–{t1 - origin:9.2f} s  {name}")
                if not laps:
                    print("no laps marked")
            # "no laps marked" alone hid a damaged manifest or malformed lap entries.
            for w in caught:
                print(f"tuktuk export: warning: {w.message}", file=sys.stderr)
            return 0
        if args.out:
            out = Path(args.out)
        else:
            parts = [session.path.name]
            if args.lap is not None:
                parts.append(f"lap{args.lap}")
            if args.segment:
                parts.append(re.sub(r"[^A-Za-z0-9]+", "-", args.segment).strip("-"))
            out = Path("-".join(parts) + ".csv")
        rows = session.export_csv(out, lap=args.lap, segment=args.segment)
    import sys

    for w in caught:
        print(f"tuktuk export: warning: {w.message}", file=sys.stderr)
    if args.json:
        print(json.dumps({"out": str(out), "rows": rows, "recording": str(session.path)}))
    else:
        print(f"{rows} samples written to {out}")
    return 0


def _first_sample_t(session) -> float:
    """The device clock at the record's first sample (0 when the manifest does not say)."""
    value = session.manifest.get("t_first")
    return float(value) if isinstance(value, (int, float)) else 0.0
