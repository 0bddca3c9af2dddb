"""Benchmark and figures of the road methods: segments, ISO 2631-5 shocks, time history.

Prints
  segments  - per speed (20, 30, 40 km/h) over 10 seeds of the virtual tuk-tuk: the share of
              proposed boundaries within 1 s of the route's truth, the worst and mean boundary
              error, curves/hills missed, and the radius and grade errors;
  phonometry - the largest relative difference of D_z, D_zd, S_d, R, P from phonometry 3.3 on the
              same signals (when $TUKTUK_PHONOMETRY_PYTHON or ~/.cache/tuktuk/phonometry-3.3 has
              it; the test tests/analysis/test_shocks_phonometry.py makes that venv);
  speed     - the time of the shocks chain, the shock table, the time history and the segment
              finder on 1,200 s of a 250 Hz seat record.

Run: .venv/bin/python bench/bench_road.py
"""

from __future__ import annotations

import json
import os
import subprocess
import tempfile
import time
from pathlib import Path

import numpy as np

from analysis.segmentation import boundary_accuracy, find_segments
from analysis.shock_events import find_shocks
from analysis.shocks import Subject, multiple_shocks
from analysis.time_history import lap_time_history
from tuktuk_tui.device.protocol import G0, lsb_per_g
from tuktuk_tui.sim.virtual import VirtualTukTuk

SEEDS = range(1, 11)


def _lap(speed: float, seed: int, seconds: float | None = None):
    tuk = VirtualTukTuk(speed_kmh=speed, seed=seed)
    lap_s = tuk.route_length_m / (speed / 3.6)
    counts, _ = tuk.counts(int(round((seconds or lap_s) * tuk.rate_hz)))
    acc = counts.astype(float) * (G0 / lsb_per_g(tuk.range_g))
    return float(tuk.rate_hz), acc[:, :3], acc[:, 3:], tuk.route


def segments_figures() -> None:
    print("segments found vs the virtual tuk-tuk's route (10 seeds each)")
    for speed in (20.0, 30.0, 40.0):
        v = speed / 3.6
        shares, errors, missed, radius, grade = [], [], 0, [], []
        for seed in SEEDS:
            fs, seat, _, route = _lap(speed, seed)
            p = find_segments(seat, fs, speed_kmh=speed)
            truth = np.array([f.start_m / v for f in route[1:]])
            shares.append(boundary_accuracy(p.boundaries, truth))
            errors += [float(np.min(np.abs(truth - b))) for b in p.boundaries]
            for f in route:
                if not (f.curvature or f.grade):
                    continue
                t0, t1 = f.start_m / v, (f.start_m + f.length_m) / v
                hit = [s for s in p.features
                       if min(s.t_end, t1) - max(s.t_start, t0) > 0.5 * (t1 - t0)]
                if not hit:
                    missed += 1
                    continue
                if f.curvature and hit[0].radius_m:
                    radius.append(hit[0].radius_m * abs(f.curvature) - 1)
                if f.grade:
                    grade.append(hit[0].grade - f.grade)
        print(f"  {speed:.0f} km/h: boundaries within 1 s {100 * np.mean(shares):.1f} % "
              f"(worst seed {100 * min(shares):.1f} %), error mean {np.mean(errors):.3f} s, "
              f"max {np.max(errors):.3f} s; missed {missed}; radius error "
              f"{100 * np.mean(radius):+.1f} % (max {100 * np.max(np.abs(radius)):.1f} %); "
              f"grade error max {100 * np.max(np.abs(grade)):.2f} points")


def _phonometry_python() -> str | None:
    given = os.environ.get("TUKTUK_PHONOMETRY_PYTHON")
    cached = Path.home() / ".cache" / "tuktuk" / "phonometry-3.3" / "bin" / "python"
    for p in (given, str(cached)):
        if p and Path(p).exists():
            return p
    return None


def phonometry_figures() -> None:
    python = _phonometry_python()
    if python is None:
        print("phonometry: no interpreter with phonometry 3.3 (run the side-by-side test first)")
        return
    subject = Subject(start_age=25.0, years=15, days_per_year=220)
    signals = {}
    for speed in (20.0, 30.0, 40.0):
        fs, seat, _, _ = _lap(speed, int(speed))
        signals[f"lap_{speed:.0f}"] = seat[:, 2]
    script = ("import json,sys,numpy as np\n"
              "from phonometry.vibration import multiple_shock_assessment as m\n"
              "d=np.load(sys.argv[1]);o={}\n"
              "for k in d.files:\n"
              " z=d[k];r=m(z-z.mean(),250.0,start_age=25.0,years=15,days_per_year=220,"
              "exposure_time=6*3600.0,measurement_time=z.size/250.0)\n"
              " o[k]=[r.acceleration_dose,r.daily_dose,r.compression_dose,r.risk,r.probability]\n"
              "print(json.dumps(o))\n")
    with tempfile.TemporaryDirectory() as tmp:
        path = Path(tmp) / "z.npz"
        np.savez(path, **signals)
        out = subprocess.run([python, "-c", script, str(path)], capture_output=True, text=True,
                             check=True)
    theirs = json.loads(out.stdout)
    print("ISO 2631-5:2018 vs phonometry 3.3 (6 h a day; male from 25, 15 years, 220 days)")
    for name, z in signals.items():
        d = multiple_shocks(z, 250.0, exposure_h=6.0, subject=subject)
        ours = [d.acceleration_dose, d.daily_dose, d.compressive_stress, d.risk, d.probability]
        rel = [abs(a - b) / abs(b) for a, b in zip(ours, theirs[name])]
        print(f"  {name}: D_z {d.acceleration_dose:.3f} m/s², D_zd {d.daily_dose:.3f} m/s², "
              f"S_d {d.compressive_stress:.4f} MPa, R {d.risk:.4f}, P {100 * d.probability:.3f} %;"
              f" largest relative difference {max(rel):.1e}")


def speed_figures() -> None:
    fs, seat, diff, _ = _lap(30.0, 1, seconds=1200.0)
    rows = []
    for name, fn in (
        ("ISO 2631-5 chain", lambda: multiple_shocks(seat[:, 2], fs)),
        ("shock table", lambda: find_shocks(seat[:, 2], fs, diff_z=diff[:, 2])),
        ("time history", lambda: lap_time_history(seat, fs)),
        ("segment finder", lambda: find_segments(seat, fs, speed_kmh=30.0)),
    ):
        t = time.perf_counter()
        fn()
        rows.append((name, time.perf_counter() - t))
    print("1,200 s at 250 Hz: " + ", ".join(f"{n} {s:.2f} s" for n, s in rows))


if __name__ == "__main__":
    segments_figures()
    phonometry_figures()
    speed_figures()
