"""Virtual study recordings: one setup of the virtual tuk-tuk driven through a test plan.

A setup study (the paper's Table II question: soft, normal, hard, modified) drives the same
plan once per suspension setting, on the same road. :func:`make_study_session` writes one such
session folder exactly as a field recording is written: the virtual tuk-tuk's firmware bytes
(``raw.bin``), the decoder's samples (``samples.csv``) and a manifest with the laps, every
segment of the route marked as the vehicle enters it, the vehicle, the date and the setup
label. The road is fixed by ``seed`` (the same seed is the same road for every preset); the
sensor errors and noise follow the seed too, so two setups on one seed differ by their
suspension only.

Examples
--------
>>> import tempfile
>>> with tempfile.TemporaryDirectory() as d:
...     p = make_study_session(d, preset="field-hard", seed=3, plan=((30.0, 1),),
...                            route_length_m=300.0, idle_s=0.5)
...     import json; m = json.loads((p / "manifest.json").read_text())
...     m["setup"], len(m["laps"]), len(m["laps"][0]["segments"])
('field-hard', 1, 16)
"""

from __future__ import annotations

import io
from pathlib import Path
from typing import Sequence

import numpy as np

from tuktuk_tui.sim.virtual import DEFAULT_RATE_HZ, FirmwareStream, VirtualTukTuk

__all__ = ["make_study_session"]


def make_study_session(root: str | Path, *, preset: str = "field-soft", seed: int = 0,
                       plan: Sequence[tuple[float, int]] = ((30.0, 1), (30.0, 2)),
                       route_length_m: float = 700.0, road_class: str = "C",
                       rate_hz: int = DEFAULT_RATE_HZ, range_g: int = 4,
                       vehicle: str = "tuk-tuk (virtual)", created: str = "2026-01-05T09:00:00Z",
                       setup: str | None = None, name: str | None = None,
                       idle_s: float = 2.0) -> Path:
    """Write one session folder of the virtual tuk-tuk driving ``plan``; return its path.

    Parameters
    ----------
    root : path
        Folder the session folder is created in.
    preset : str
        Quarter-car preset of :mod:`analysis.parameters` (``field-soft``, ``field-hard``, ...).
    seed : int
        Road, sensor errors and noise: the same seed is the same road for every preset.
    plan : sequence of (speed_kmh, run)
        Laps driven back to back, one loop of the route each.
    route_length_m : float
        Loop length (short loops keep test recordings small; the 16 campus segments need
        about 300 m).
    vehicle, created, setup, name
        Manifest metadata; ``setup`` defaults to the preset name, ``name`` to
        ``<setup>-s<seed>``.
    idle_s : float
        Standing time before the first and after the last lap.
    """
    from tuktuk_tui.device.decoder import FrameDecoder
    from tuktuk_tui.recording.folder import RAW, SAMPLES
    from tuktuk_tui.recording.samples_csv import CSV_HEADER, write_samples_csv
    from tuktuk_tui.recording.session import Session

    setup = setup or preset
    tuk = VirtualTukTuk(0.0, road_class, seed, rate_hz, range_g, preset=preset,
                        route_length_m=route_length_m)
    stream = FirmwareStream(tuk)
    rng = np.random.default_rng([seed, 2631])
    chunks = [stream.next_bytes(int(idle_s * rate_hz))]
    laps = []
    for speed, run in plan:
        tuk.speed_kmh = float(speed)
        k0 = stream._k
        n = int(round(route_length_m / (speed / 3.6) * rate_hz))
        chunks.append(stream.next_bytes(n))
        laps.append((float(speed), int(run), k0, k0 + n))
    tuk.speed_kmh = 0.0
    chunks.append(stream.next_bytes(int(idle_s * rate_hz)))
    raw = b"".join(chunks)
    decoder = FrameDecoder()
    block = decoder.feed(raw)
    t_of = lambda k: (stream.start_us + k * stream.period_us) / 1e6  # noqa: E731
    session = Session.create(
        root, name or f"{setup}-s{seed}", vehicle=vehicle, created=created, port="virtual",
        device=decoder.config.as_dict() if decoder.config else {},
        notes=(f"Made by the virtual tuk-tuk: quarter car preset {tuk.params.name}, ISO 8608 "
               f"class {road_class} road (seed {seed}) on a {route_length_m:g} m loop. "
               "Not measured data."),
        test_plan=[{"speed_kmh": s, "run": r, "distance_m": route_length_m} for s, r in plan],
        record=False)
    for speed, _run, k0, k1 in laps:
        session.start_lap(speed, _run, t_of(k0), distance_m=route_length_m)
        v = speed / 3.6
        for feature in tuk.route:
            # The engineer presses the key 0.2-0.6 s after entering (the lap start is exact).
            late = rng.uniform(0.2, 0.6) if feature.start_m else 0.0
            session.mark_segment(feature.name, round(t_of(k0) + feature.start_m / v + late, 3))
        session.end_lap(t_of(k1))
    (session.path / RAW).write_bytes(raw)
    text = io.StringIO()
    text.write(CSV_HEADER + "\n")
    write_samples_csv(text, block)
    (session.path / SAMPLES).write_text(text.getvalue(), encoding="utf-8")
    session.update(status="closed", setup=setup, t_first=float(block.t[0]),
                   t_last=float(block.t[-1]), frames=len(block), stats=decoder.stats.as_dict(),
                   generator={"tool": "tuktuk_tui.sim.study.make_study_session", "seed": seed,
                              "preset": tuk.params.name, "road_class": road_class,
                              "route_length_m": route_length_m, "rate_hz": rate_hz})
    return session.path
