"""Benchmark of the offline evaluation: 1,200 s, 250 Hz, two-sensor triaxial record.

Writes the record to a temporary CSV (the tuktuk samples.csv columns), then times
  load     - tuktuk_tui.recording.importer.load_text of that CSV (the reference: "merely loading the data"),
  prepare  - analysis.preparation.prepare (held samples, jitter, clipping, gravity projection),
  evaluate - analysis.evaluation.evaluate_record: ISO 2631-1 for both sensors (a_w, running r.m.s.
             linear + exponential, MTVV, VDV, CF, totals, comfort, health, A(8), MSDV), Welch PSD
             peaks, 4-8 Hz band r.m.s., H1 transmissibility with coherence,
and prints each time and its ratio to the load time. Target: evaluation <= 2 s.
Also prints the digital-filter error table (matched IIR vs bilinear) at 100/250/500/1000 Hz.

Run: .venv/bin/python bench/bench_analysis.py
"""

from __future__ import annotations

import os
import tempfile
import time

import numpy as np
from scipy import signal

from analysis.evaluation import evaluate_record
from analysis.preparation import prepare
from analysis.preprocess import G0
from analysis.weighting import digital_error_table, weight
from tuktuk_tui.recording.importer import load_text

FS = 250.0
SECONDS = 1200.0


def _record():
    n = int(FS * SECONDS)
    rng = np.random.default_rng(0)
    road = rng.normal(size=n)
    diff_z = signal.lfilter(*signal.iirpeak(10.0, 4, fs=FS), road) * 2.0
    # Body bounce near 1.1 Hz plus some of the wheel motion below 8 Hz: a_w z ≈ 0.6 m/s².
    seat_z = 8.0 * (signal.lfilter(*signal.iirpeak(1.1, 2, fs=FS), diff_z) + 0.3 * signal.lfilter(
        *signal.butter(2, 8.0, fs=FS), diff_z))
    seat = np.column_stack([0.2 * rng.normal(size=n), 0.15 * rng.normal(size=n), seat_z + G0])
    diff = np.column_stack([0.4 * rng.normal(size=n), 0.3 * rng.normal(size=n), diff_z + G0])
    t = np.arange(n) / FS
    return t, seat, diff


def _best(fn, repeat=3):
    times, out = [], None
    for _ in range(repeat):
        t0 = time.perf_counter()
        out = fn()
        times.append(time.perf_counter() - t0)
    return min(times), out


def main() -> None:
    t, seat, diff = _record()
    with tempfile.TemporaryDirectory() as tmp:
        path = os.path.join(tmp, "bench.csv")
        data = np.column_stack([np.arange(t.size), t, seat, diff, np.full(t.size, 3)])
        np.savetxt(path, data, delimiter=",", fmt=["%d", "%.6f"] + ["%.5f"] * 6 + ["%d"],
                   header="seq,t_s,seat_x,seat_y,seat_z,diff_x,diff_y,diff_z,flags", comments="")
        size_mb = os.path.getsize(path) / 1e6
        t_load, rec = _best(lambda: load_text(path), repeat=2)
    print(f"record: {SECONDS:.0f} s at {FS:g} Hz, two triaxial sensors, {t.size} rows, "
          f"CSV {size_mb:.1f} MB")
    t_prep, prep = _best(lambda: prepare(rec.channels, t=rec.t))
    t_eval, ev = _best(lambda: evaluate_record(prep.channels, prep.fs))
    t_iir, _ = _best(lambda: evaluate_record(prep.channels, prep.fs, filter_method="fitted"))
    t_w, _ = _best(lambda: weight(prep.channels["seat"][:, 2], prep.fs, "Wk"))
    total = t_prep + t_eval
    print(f"{'step':<44}{'time s':>9}{'/ load':>9}")
    for label, v in (("load CSV (importer.load_text)", t_load),
                     ("prepare (held, jitter, clipping, gravity)", t_prep),
                     ("evaluate_record (fft weighting)", t_eval),
                     ("evaluate_record (fitted IIR weighting)", t_iir),
                     ("  of which one Wk weighting (fft)", t_w),
                     ("prepare + evaluate (target <= 2 s)", total)):
        print(f"{label:<44}{v:>9.3f}{v / t_load:>9.2f}")
    print("target met" if total <= 2.0 else "TARGET MISSED (> 2 s)")
    s = ev.evaluation.iso
    print(f"check: seat a_w z {s.axis('z').weighted_rms:.3f} m/s², comfort {s.comfort.label!r}, "
          f"sprung {ev.evaluation.peaks.sprung.frequency_hz:.2f} Hz, unsprung "
          f"{ev.sensor('diff').peaks.unsprung.frequency_hz:.2f} Hz")
    print()
    print("digital weighting error vs analog H over the nominal band below Nyquist: max |magnitude "
          "error| dB / max |phase error| deg (to 0.45 fs) / upper edge Hz of the 0.1 dB valid band")
    names = ("Wk", "Wd", "Wf", "Wc", "We", "Wj", "Wb")
    rows = digital_error_table(names=names)
    by = {(r.name, r.fs, r.method): r for r in rows}
    methods = ("fitted", "matched", "bilinear")
    print(f"{'W':<4}{'fs':>6}" + "".join(f"{m:>26}" for m in methods))
    for name in names:
        for fs in (100.0, 250.0, 500.0, 1000.0):
            cells = ""
            for m in methods:
                r = by[(name, fs, m)]
                hi = r.valid_band_hz[1]
                cells += (f"{r.max_error_db:>10.4f}{r.max_phase_error_deg:>8.2f}"
                          f"{(f'{hi:.1f}' if hi == hi else '-'):>8}")
            print(f"{name:<4}{fs:>6g}{cells}")


if __name__ == "__main__":
    main()
