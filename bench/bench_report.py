"""Benchmark of ``tuktuk report``: load + build + write the whole bundle.

Targets: the demo recording's report in <= 10 s; a 1,200 s, 250 Hz, two-sensor recording's in
<= 20 s. Prints the time of each stage and the ratio to the target. Not a timed test.

    .venv/bin/python bench/bench_report.py
"""

from __future__ import annotations

import sys
import tempfile
import time
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(REPO / "tests" / "report"))

from synth_report_data import write_session  # noqa: E402

from analysis.report import build_report  # noqa: E402
from tuktuk_tui.bundle.writer import recording_files, write_bundle  # noqa: E402
from tuktuk_tui.recording.loader import report_data  # noqa: E402


def _time_report(folder: Path, out: Path) -> dict[str, float]:
    t0 = time.perf_counter()
    data = report_data(folder)
    files = recording_files(folder)
    t1 = time.perf_counter()
    report = build_report(data, files=files, tool_version="bench", generated_at="bench")
    t2 = time.perf_counter()
    written = write_bundle(report, out, ("md", "html", "json"))
    t3 = time.perf_counter()
    from analysis.report import ReportSettings
    from analysis.report.comfort import _comfort  # the comfort section alone (target: 2 s)

    _comfort(data.evaluated, ReportSettings())
    t4 = time.perf_counter()
    return {"comfort": t4 - t3, "samples": data.n_samples, "duration_s": data.duration_s, "laps": len(data.laps),
            "load": t1 - t0, "build": t2 - t1, "write": t3 - t2, "total": t3 - t0,
            "files": len(written)}


def _print(name: str, r: dict, target_s: float) -> None:
    print(f"{name}: {r['samples']} samples ({r['duration_s']:.0f} s, {r['laps']} laps)")
    print(f"  load {r['load']:.2f} s  build {r['build']:.2f} s  write {r['write']:.2f} s  "
          f"({r['files']} files); comfort section alone {r['comfort']:.2f} s")
    verdict = "OK" if r["total"] <= target_s else "TOO SLOW"
    print(f"  total {r['total']:.2f} s  target {target_s:g} s  ratio {r['total'] / target_s:.2f}  "
          f"{verdict}")


def main() -> int:
    with tempfile.TemporaryDirectory() as tmp:
        tmp = Path(tmp)
        demo = REPO / "recordings" / "demo-paper-plan"
        if (demo / "manifest.json").is_file():
            _print("demo recording (recordings/demo-paper-plan)", _time_report(demo, tmp / "demo"), 10.0)
        else:
            print("demo recording absent: using the paper's plan synthesised "
                  "(six laps of 126 s at 20/30/40 km/h, two runs each)")
            t0 = time.perf_counter()
            plan = tmp / "plan"
            write_session(plan, lap_s=126.0, speeds=(20, 30, 40), runs=(1, 2))
            print(f"  (synthesised in {time.perf_counter() - t0:.1f} s)")
            _print("paper plan, synthetic", _time_report(plan, tmp / "plan-report"), 10.0)
        t0 = time.perf_counter()
        long_run = write_session(tmp / "straight-1200s", lap_s=1200.0, speeds=(40,), runs=(1,),
                                 pause_s=2.0)
        print(f"(1,200 s recording synthesised and written as CSV in {time.perf_counter() - t0:.1f} s)")
        _print("1,200 s straight run at 40 km/h, 250 Hz, two sensors",
               _time_report(long_run, tmp / "long-report"), 20.0)
    return 0


if __name__ == "__main__":
    sys.exit(main())
