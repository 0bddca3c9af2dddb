"""Benchmark of the vehicle models: prints figures and ratios against the targets.

    .venv/bin/python bench/bench_models.py

Targets: full tuning report (25-point surface, optimisation, band-stop) <= 5 s; a 10,000-point
(k_s, C_s) map through the frequency-domain path <= 2 s; 20 minutes at 250 Hz simulated in well
under a second; fast path within 2 % of the time domain; identification within 5 %.
"""

from __future__ import annotations

import time

import numpy as np

from analysis.identification import identify
from analysis.parameters import quarter_car_preset
from analysis.quarter_car import simulate
from analysis.road import iso8608_profile
from analysis.ride_spectrum import spectral_rms, spectral_rms_map
from analysis.tuning import tuning_report
from analysis.weighting import weight


def best_of(fn, repeat: int = 3) -> tuple[float, object]:
    """Best wall time of ``repeat`` calls, and the last result."""
    best, result = float("inf"), None
    for _ in range(repeat):
        t0 = time.perf_counter()
        result = fn()
        best = min(best, time.perf_counter() - t0)
    return best, result


def main() -> None:
    fs = 250.0
    field = quarter_car_preset("field")
    print("tuktuk models benchmark (best of 3 unless noted)")

    road_long = iso8608_profile("C", 30, 1200, fs, seed=3)
    t_sim, resp = best_of(lambda: simulate(field, road_long.z, fs))
    print(f"simulate 20 min at 250 Hz ({road_long.z.size} samples): {t_sim * 1e3:.1f} ms "
          f"({1200 / t_sim:,.0f}x real time)")

    aw = weight(resp.body_acceleration, fs, "Wk")[int(20 * fs):]
    td = float(np.sqrt(np.mean(aw**2)))
    t_fast, fast = best_of(lambda: spectral_rms(field, "C", 30, fs=fs))
    fd = fast.body_acceleration_weighted
    print(f"fast path a_w {fd:.4f} vs time domain {td:.4f} m/s²: {100 * (fd / td - 1):+.2f} % "
          f"(target within 2 %), {t_fast * 1e3:.1f} ms per point")

    lap = iso8608_profile("C", 30, 700 / (30 / 3.6) + 10, fs, seed=1)
    t_tune, rep = best_of(lambda: tuning_report(field, road=lap))
    print(f"full tuning report, 700 m lap at 30 km/h (25 runs + fits + candidates + band-stop "
          f"+ figures): {t_tune:.2f} s (target <= 5 s, {5 / t_tune:.1f}x margin)")
    normal = quarter_car_preset("normal")
    t_tune_n, _ = best_of(lambda: tuning_report(normal, road=lap))
    print(f"full tuning report, Table II normal: {t_tune_n:.2f} s")
    t_tune_long, _ = best_of(lambda: tuning_report(field, road=road_long), repeat=1)
    print(f"full tuning report on a 20 min input: {t_tune_long:.2f} s (one run)")

    ks, cs = np.meshgrid(field.k_s * np.linspace(0.5, 1.5, 100),
                         field.C_s * np.linspace(0.2, 2.0, 100))
    t_map, m = best_of(lambda: spectral_rms_map(field, ks, cs, "C", 30, fs=fs))
    print(f"10,000-point (k_s, C_s) map, frequency domain (a_w, travel, tyre load): "
          f"{t_map:.2f} s (target <= 2 s, {2 / t_map:.1f}x margin); a_w "
          f"{m['body_acceleration_weighted'].min():.3f}-{m['body_acceleration_weighted'].max():.3f}"
          " m/s²")

    errs = []
    t_id = 0.0
    for name, cls, v, seed in (("field", "C", 40, 1), ("field-soft", "C", 20, 2),
                               ("field-hard", "D", 30, 3)):
        p = quarter_car_preset(name)
        r = simulate(p, iso8608_profile(cls, v, 1200, fs, seed=seed).z, fs)
        rng = np.random.default_rng(seed)
        seat = r.body_acceleration + 9.80665 + rng.normal(0, 0.02, r.t.size)
        diff = r.wheel_acceleration + 9.80665 + rng.normal(0, 0.02, r.t.size)
        t0 = time.perf_counter()
        fit = identify(seat, diff, fs, speed_kmh=v)
        t_id = max(t_id, time.perf_counter() - t0)
        errs.append((name, fit.k_s / p.k_s - 1, fit.C_s / p.C_s - 1, fit.k_t / p.k_t - 1,
                     fit.k_s_std / fit.k_s, fit.C_s_std / fit.C_s, fit.k_t_std / fit.k_t))
    print(f"identification (1,200 s, 250 Hz, 0.02 m/s² noise), slowest {t_id * 1e3:.0f} ms:")
    for name, ek, ec, et, sk, sc, st in errs:
        print(f"  {name:<11} k_s {100 * ek:+.2f} % (±{100 * sk:.2f}), C_s {100 * ec:+.2f} % "
              f"(±{100 * sc:.2f}), k_t {100 * et:+.2f} % (±{100 * st:.2f})  target within 5 %")


if __name__ == "__main__":
    main()
