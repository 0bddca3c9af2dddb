"""Benchmark of ``tuktuk catalog`` and ``tuktuk compare``: build, incremental build, query, compare.

Targets: a catalog build of 100 sessions <= 60 s; an incremental rebuild with one new session
<= 5 s; a query <= 1 s; a compare of two full paper-plan recordings (20/30/40 km/h x 2 runs of
the 700 m loop, 1,000 s at 250 Hz each) <= 10 s. The sessions are virtual-tuk-tuk recordings
(4 laps of a 400 m loop each, 30 and 40 km/h x 2, 16 segments a lap), written first and not
timed. Prints each figure and its ratio to the target. Not a timed test.

    .venv/bin/python bench/bench_catalog.py [--sessions 100] [--jobs N]
"""

from __future__ import annotations

import argparse
import os
import resource
import shutil
import sys
import tempfile
import time
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(REPO))

from tuktuk_tui.sim.study import make_study_session  # noqa: E402
from tuktuk_tui.sim.virtual import DEMO_PLAN  # noqa: E402

PLAN = ((30.0, 1), (30.0, 2), (40.0, 1), (40.0, 2))


def _cpu() -> float:
    """CPU seconds of this process and its finished workers (the load-independent figure)."""
    me = resource.getrusage(resource.RUSAGE_SELF)
    kids = resource.getrusage(resource.RUSAGE_CHILDREN)
    return me.ru_utime + me.ru_stime + kids.ru_utime + kids.ru_stime


_LAST_CPU = [0.0]


def _line(what: str, seconds: float, target: float) -> None:
    cpu = _cpu()
    used, _LAST_CPU[0] = cpu - _LAST_CPU[0], cpu
    print(f"{what:<56} {seconds:8.2f} s (CPU {used:7.2f} s)   target {target:g} s   "
          f"ratio {seconds / target:5.2f}   {'ok' if seconds <= target else 'OVER'}")


def _session(root: Path, i: int) -> Path:
    presets = ("field-soft", "field", "field-hard")
    return make_study_session(root, preset=presets[i % 3], seed=1000 + i, plan=PLAN,
                              route_length_m=400.0, vehicle=f"tuk-tuk {i % 7}",
                              created=f"2026-02-{1 + i % 28:02d}T09:00:00Z", idle_s=1.0)


def main() -> int:
    from tuktuk_tui.cli.compare import compare_paths
    from tuktuk_tui.recording.catalog import build_catalog, query_catalog

    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--sessions", type=int, default=100)
    parser.add_argument("--jobs", type=int, default=None)
    parser.add_argument("--work", default=None, metavar="DIR",
                        help="keep the generated sessions here and reuse them next time")
    args = parser.parse_args()
    with tempfile.TemporaryDirectory(prefix="bench-catalog-") as tmp:
        root, out = Path(args.work or tmp) / "recordings", Path(tmp) / "catalog"
        t0 = time.perf_counter()
        for d in sorted(root.glob("*")) if root.is_dir() else ():
            if d.name.endswith("-s%d" % (1000 + args.sessions)):
                shutil.rmtree(d)  # the "new" session of an earlier run
        have = len(list(root.glob("*"))) if root.is_dir() else 0
        for i in range(have, args.sessions):
            _session(root, i)
        made = time.perf_counter() - t0
        size = sum(f.stat().st_size for f in root.rglob("*") if f.is_file())
        print(f"wrote {args.sessions} sessions ({size / 1e6:.0f} MB) in {made:.1f} s (not timed); "
              f"{os.cpu_count()} CPUs, jobs {args.jobs or 'default'}")
        print(f"load average {os.getloadavg()[0]:.1f} on {os.cpu_count()} CPUs")
        _LAST_CPU[0] = _cpu()
        res = build_catalog(root, out, jobs=args.jobs)
        assert len(res.added) == args.sessions and not res.failed, res.failed
        _line(f"catalog build, {args.sessions} sessions", res.seconds, 60.0)
        _session(root, args.sessions)
        res = build_catalog(root, out, jobs=args.jobs)
        assert len(res.added) == 1 and len(res.unchanged) == args.sessions
        _line("incremental build, one new session", res.seconds, 5.0)
        res = build_catalog(root, out, jobs=args.jobs, rehash=True)
        assert len(res.unchanged) == args.sessions + 1
        _line(f"rebuild reading every file again (--rehash), {args.sessions + 1} sessions",
              res.seconds, 5.0)
        t0 = time.perf_counter()
        cols, rows = query_catalog(out, "SELECT vehicle, speed_kmh, avg(a_v), count(*) FROM laps "
                                        "GROUP BY ALL ORDER BY ALL")
        _line(f"query a_v by vehicle and speed ({len(rows)} rows)", time.perf_counter() - t0, 1.0)
        t0 = time.perf_counter()
        query_catalog(out, "SELECT segment, speed_kmh, avg(a_v), stddev(a_v) FROM segments "
                           "GROUP BY ALL ORDER BY ALL")
        _line("query a_v by segment and speed", time.perf_counter() - t0, 1.0)
        full = [make_study_session(Path(tmp) / "full", preset=p, seed=7, plan=DEMO_PLAN,
                                   route_length_m=700.0) for p in ("field-soft", "field-hard")]
        _LAST_CPU[0] = _cpu()
        t0 = time.perf_counter()
        res = compare_paths(full)
        _line("compare, two full paper-plan recordings", time.perf_counter() - t0, 10.0)
        d = next(x for x in res["comparisons"][0]["differences"]
                 if x["metric"] == "a_v" and x["speed_kmh"] is None)
        print(f"  ({d['text']})")
    return 0


if __name__ == "__main__":
    sys.exit(main())
