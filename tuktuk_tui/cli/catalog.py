"""The catalog of a recordings folder: build a Parquet dataset, query it with SQL.

  tuktuk catalog build RECORDINGS_DIR [--out DIR]
      Evaluates every session folder (each lap and segment: a_v, a_w per axis, VDV, MTVV,
      crest factor, body and wheel peaks, road input; per session: metadata, data quality and
      the identified k_s, C_s, k_t) and writes the tables laps, segments and sessions as
      Parquet, partitioned by vehicle and date. Incremental: sessions whose content hash is
      unchanged are not evaluated again; changed ones are rewritten, removed ones deleted.
  tuktuk catalog query "SQL" [--catalog DIR] [--json | --csv]
      Runs DuckDB SQL over the views laps, segments and sessions (columns vehicle and date
      come from the partitions) and prints a table.

examples:
  tuktuk catalog build recordings --out catalog
  tuktuk catalog query "SELECT vehicle, speed_kmh, avg(a_v) FROM laps GROUP BY ALL ORDER BY ALL"
  tuktuk catalog query "SELECT setup, k_s, C_s FROM sessions" --csv > setups.csv
"""

from __future__ import annotations

import argparse
import csv
import json
import sys

__all__ = ["add_arguments", "run", "csv_cell"]


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """Options of ``tuktuk catalog``."""
    sub = parser.add_subparsers(dest="action", metavar="ACTION", required=True)
    build = sub.add_parser("build", help="write or update the Parquet catalog of a folder")
    build.add_argument("recordings", metavar="RECORDINGS_DIR", help="folder of session folders")
    build.add_argument("--out", default="catalog", metavar="DIR",
                       help="catalog folder (default ./catalog)")
    build.add_argument("--jobs", type=int, default=None, metavar="N",
                       help="worker processes (default: CPUs, at most 4)")
    build.add_argument("--rehash", action="store_true",
                       help="hash every session's files, also those unchanged on disk")
    build.add_argument("--json", action="store_true", help="print what was done as JSON")
    query = sub.add_parser("query", help="run DuckDB SQL over the catalog")
    query.add_argument("sql", metavar="SQL", help="a query over laps, segments, sessions")
    query.add_argument("--catalog", default="catalog", metavar="DIR",
                       help="catalog folder (default ./catalog)")
    fmt = query.add_mutually_exclusive_group()
    fmt.add_argument("--json", action="store_true", help="rows as a JSON list of objects")
    fmt.add_argument("--csv", action="store_true", help="rows as CSV")


def csv_cell(value) -> str:
    """A CSV cell of a query result: lists as JSON text, everything through the one CSV helper."""
    from tuktuk_tui.csv_cells import csv_value
    from tuktuk_tui.jsonout import dumps, to_jsonable

    if isinstance(value, (list, tuple)):
        return csv_value(dumps(value))
    return csv_value(to_jsonable(value))


def _text(value) -> str:
    from tuktuk_tui.cli.compare import printable

    from tuktuk_tui.jsonout import to_jsonable

    v = to_jsonable(value)
    if v is None:
        return "-"
    if isinstance(v, float):
        return f"{v:.6g}"
    return printable(v)


def _print_table(columns, rows) -> None:
    cells = [[_text(v) for v in r] for r in rows]
    widths = [max([len(c)] + [len(r[i]) for r in cells]) for i, c in enumerate(columns)]
    print("  ".join(c.ljust(w) for c, w in zip(columns, widths)).rstrip())
    print("  ".join("-" * w for w in widths))
    for r in cells:
        print("  ".join(v.rjust(w) if _numeric(v) else v.ljust(w)
                        for v, w in zip(r, widths)).rstrip())
    print(f"({len(rows)} row{'s' if len(rows) != 1 else ''})")


def _numeric(text: str) -> bool:
    try:
        float(text)
    except ValueError:
        return False
    return True


def _build(args) -> int:
    from tuktuk_tui.errors import InputError
    from tuktuk_tui.recording.catalog import build_catalog

    if args.jobs is not None and args.jobs < 1:
        raise InputError(f"--jobs {args.jobs}: give 1 or more worker processes")
    res = build_catalog(args.recordings, args.out, jobs=args.jobs, rehash=args.rehash)
    if args.json:
        json.dump({"out": args.out, "added": res.added, "changed": res.changed,
                   "unchanged": res.unchanged, "removed": res.removed,
                   "failed": [{"session": s, "error": e} for s, e in res.failed],
                   "seconds": res.seconds}, sys.stdout, indent=1, ensure_ascii=False)
        sys.stdout.write("\n")
    else:
        print(f"catalog {args.out}: {len(res.added)} added, {len(res.changed)} changed, "
              f"{len(res.unchanged)} unchanged, {len(res.removed)} removed, "
              f"{len(res.failed)} not readable ({res.seconds:.1f} s)")
        from tuktuk_tui.cli.compare import printable

        for sid, err in res.failed:
            print(f"  not catalogued: {printable(sid)}: {printable(err)}")
    return 1 if res.failed else 0


def _query(args) -> int:
    from tuktuk_tui.recording.catalog import query_catalog

    columns, rows = query_catalog(args.catalog, args.sql)
    if args.json:
        from tuktuk_tui.jsonout import dumps

        sys.stdout.write(dumps([dict(zip(columns, r)) for r in rows], indent=1))
        sys.stdout.write("\n")
    elif args.csv:
        w = csv.writer(sys.stdout, lineterminator="\n")
        w.writerow([csv_cell(c) for c in columns])
        for r in rows:
            w.writerow([csv_cell(v) for v in r])
    else:
        _print_table(columns, rows)
    return 0


def run(args) -> int:
    """Run ``tuktuk catalog build`` or ``tuktuk catalog query``."""
    return _build(args) if args.action == "build" else _query(args)
