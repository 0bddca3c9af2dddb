"""Synthetic recordings for the report tests and benchmark: a quarter car on ISO 8608 roads.

Imported by the tests (``tests.support.synth_report``) and by bench/bench_report.py.
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np

from analysis.parameters import quarter_car_preset
from analysis.quarter_car import simulate
from analysis.report import G0, Lap, RecordingData, Segment
from analysis.road import iso8608_profile

__all__ = ["synth_arrays", "synth_recording", "write_session"]


def synth_arrays(lap_s: float = 30.0, speeds=(20, 30, 40), runs=(1, 2), fs: float = 250.0,
                 pause_s: float = 5.0, seed: int = 1, road_class: str = "C",
                 run_gain: dict | None = None):
    """Seat and differential acceleration (m/s², +1 g on z) of laps with idle pauses between.

    Returns (t, seat, diff, seq, laps); ``run_gain`` scales one (speed, run)'s response.
    """
    p = quarter_car_preset("field")
    rng = np.random.default_rng(seed)
    seat_parts, diff_parts, laps = [], [], []
    t_now = 0.0
    lap_id = 0
    for speed in speeds:
        for run in runs:
            n_pause = int(pause_s * fs)
            seat_parts.append(rng.normal(0, 0.01, (n_pause, 3)))
            diff_parts.append(rng.normal(0, 0.01, (n_pause, 3)))
            t_now += n_pause / fs
            road = iso8608_profile(road_class, speed, lap_s, fs, seed=seed + 7 * lap_id)
            r = simulate(p, road.z, fs)
            g = (run_gain or {}).get((speed, run), 1.0)
            n = r.body_acceleration.size
            seat = np.column_stack([0.25 * g * r.body_acceleration[::-1] + rng.normal(0, 0.05, n),
                                    0.2 * g * np.roll(r.body_acceleration, 500) + rng.normal(0, 0.05, n),
                                    g * r.body_acceleration + rng.normal(0, 0.02, n)])
            diff = np.column_stack([rng.normal(0, 0.3, n), rng.normal(0, 0.3, n),
                                    g * r.wheel_acceleration + rng.normal(0, 0.05, n)])
            t0 = t_now
            t1 = t_now + n / fs
            lap_id += 1
            segs = (Segment("straight 1", t0, t0 + 0.4 * (t1 - t0)),
                    Segment("left curve", t0 + 0.4 * (t1 - t0), t1))
            laps.append(Lap(lap_id, float(speed), run, 700.0, t0, t1, segs))
            seat_parts.append(seat)
            diff_parts.append(diff)
            t_now = t1
    seat = np.concatenate(seat_parts)
    diff = np.concatenate(diff_parts)
    seat[:, 2] += G0
    diff[:, 2] += G0
    n = seat.shape[0]
    seq = np.arange(n, dtype=np.int64)
    t = seq / fs
    return t, seat, diff, seq, tuple(laps)


def synth_recording(**kw) -> RecordingData:
    """A :class:`RecordingData` of :func:`synth_arrays`."""
    t, seat, diff, seq, laps = synth_arrays(**kw)
    return RecordingData.from_arrays(t, seat, diff, fs=kw.get("fs", 250.0), seq=seq,
                                     flags=np.full(t.size, 3, np.uint8), laps=laps,
                                     name="synthetic", range_g=4.0)


def write_session(folder: Path, **kw) -> Path:
    """Write a session folder in the contract's format (manifest.json + samples.csv)."""
    t, seat, diff, seq, laps = synth_arrays(**kw)
    folder = Path(folder)
    folder.mkdir(parents=True, exist_ok=True)
    manifest = {
        "format": "tuktuk-session", "version": 1, "name": folder.name, "vehicle": "tuk-tuk",
        "created": "2026-01-05T10:00:00Z", "status": "closed",
        # The wheel of the synthetic quarter car reaches 6.4 g: a ±16 g differential.
        "device": {"rate_hz": kw.get("fs", 250.0), "range_g": 4, "range_seat_g": 4,
                   "range_diff_g": 16},
        "laps": [{"id": lap.id, "speed_kmh": lap.speed_kmh, "run": lap.run,
                  "distance_m": lap.distance_m, "t_start": lap.t_start, "t_end": lap.t_end,
                  "segments": [{"name": s.name, "t": s.t_start} for s in lap.segments]}
                 for lap in laps],
        "gaps": [], "notes": "synthetic", "files": {"samples": "samples.csv"},
    }
    (folder / "manifest.json").write_text(json.dumps(manifest, indent=1), encoding="utf-8")
    table = np.column_stack([seq, t, seat, diff, np.full(t.size, 3)])
    np.savetxt(folder / "samples.csv", table, delimiter=",",
               fmt="%d,%.6f,%.5f,%.5f,%.5f,%.5f,%.5f,%.5f,%d",
               header="seq,t_s,seat_x,seat_y,seat_z,diff_x,diff_y,diff_z,flags", comments="")
    return folder
