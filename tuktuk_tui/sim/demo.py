"""The shipped demo recording: the paper's full test plan driven by the virtual tuk-tuk.

``python -m tuktuk_tui.sim.demo --make-demo recordings/demo-paper-plan --seed 2026``
regenerates it byte for byte.
"""

from __future__ import annotations

import lzma
import os
import sys
from pathlib import Path
from typing import Sequence

import numpy as np

from analysis.road import N_MAX_SHORT
from tuktuk_tui.device.protocol import DEFAULT_RATE_HZ
from tuktuk_tui.errors import InputError
from tuktuk_tui.sim.stream import FirmwareStream
from tuktuk_tui.sim.vehicle import VirtualTukTuk

__all__ = ["DEMO_PLAN", "make_demo"]

# -- the demo recording -------------------------------------------------------------------------
#: The paper's test plan (section III.C): 20, 30, 40 km/h × 2 runs of 700 m.
DEMO_PLAN = ((20.0, 1), (20.0, 2), (30.0, 1), (30.0, 2), (40.0, 1), (40.0, 2))


def make_demo(folder: str | Path, seed: int = 2026, rate_hz: int = DEFAULT_RATE_HZ,
              road_class: str = "C", compress: bool = True, idle_s: float = 3.0) -> Path:
    """Build the demo recording: the paper's full test plan driven by the virtual tuk-tuk.

    Six laps of 700 m back to back (126, 84, 84... s: 700 m / speed), preceded and followed
    by ``idle_s`` standing; every segment of the campus loop marked at the moment the
    vehicle enters it (plus a human's 0.2–0.6 s reaction, seeded). The folder holds
    ``manifest.json``, ``raw.bin.xz`` (the firmware's bytes) and ``samples.csv.xz``; with
    ``compress=False`` plain ``raw.bin`` and ``samples.csv``. Same seed, same bytes.
    """
    from tuktuk_tui.device.decoder import FrameDecoder, SampleBlock
    from tuktuk_tui.recording.session import RAW, SAMPLES, Session

    folder = Path(folder)
    ours = {RAW, SAMPLES, "manifest.json", "README.md"} | {
        base + ext for base in (RAW, SAMPLES) for ext in (".gz", ".xz")}
    if folder.exists():
        others = set(os.listdir(folder)) - ours
        if others:
            raise InputError(f"{folder} holds other files ({', '.join(sorted(others))}); "
                             "remove them or choose another folder")
        for name in os.listdir(folder):
            os.unlink(folder / name)
        folder.rmdir()
    tuk = VirtualTukTuk(0.0, road_class, seed, rate_hz)
    stream = FirmwareStream(tuk)
    rng = np.random.default_rng([seed, 2631])
    chunks = [stream.next_bytes(int(idle_s * rate_hz))]
    laps = []
    for speed, run in DEMO_PLAN:
        tuk.speed_kmh = speed
        t_start_k = stream._k
        lap_s = 700.0 / (speed / 3.6)
        n = int(round(lap_s * rate_hz))
        chunks.append(stream.next_bytes(n))
        laps.append((speed, run, t_start_k, t_start_k + n))
    tuk.speed_kmh = 0.0
    chunks.append(stream.next_bytes(int(idle_s * rate_hz)))
    raw = b"".join(chunks)
    decoder = FrameDecoder()
    block: SampleBlock = decoder.feed(raw)
    t_of = lambda k: (stream.start_us + k * stream.period_us) / 1e6  # noqa: E731
    session = Session.create(
        folder.parent, "demo-paper-plan", vehicle="tuk-tuk (virtual)", folder=folder.name,
        created="2026-01-05T09:00:00Z", port="virtual",
        device=decoder.config.as_dict() if decoder.config else {},
        notes=("Made by the virtual tuk-tuk (python -m tuktuk_tui.sim.demo --make-demo DIR "
               f"--seed {seed}): quarter car preset {tuk.params.name}, ISO 8608 class "
               f"{road_class} road to 0.05 m wavelengths on a 700 m campus loop, enveloped by a "
               f"{tuk.patch_length_m:g} m tyre contact patch, MPU-6050 noise/bias/quantisation. "
               "Not measured data."),
        test_plan=[{"speed_kmh": s, "run": r, "distance_m": 700.0} for s, r in DEMO_PLAN],
        record=False,
    )
    for speed, run, k0, k1 in laps:
        lap_id = session.start_lap(speed, run, t_of(k0), distance_m=700.0)
        v = speed / 3.6
        for feature in tuk.route:
            t_mark = t_of(k0) + feature.start_m / v + (rng.uniform(0.2, 0.6) if feature.start_m
                                                       else 0.0)
            session.mark_segment(feature.name, round(t_mark, 3))
        session.end_lap(t_of(k1))
        del lap_id
    suffix = _write_data(session.path, raw, block, compress)
    (session.path / "README.md").write_text(_DEMO_README.format(seed=seed, rate=rate_hz,
                                                                road=road_class,
                                                                preset=tuk.params.name,
                                                                patch=tuk.patch_length_m))
    session.update(
        status="closed", files={"raw": RAW + suffix, "samples": SAMPLES + suffix},
        t_first=float(block.t[0]), t_last=float(block.t[-1]), frames=len(block),
        stats=decoder.stats.as_dict(), generator={
            "tool": "tuktuk_tui.sim.demo.make_demo", "seed": seed, "rate_hz": rate_hz,
            "road_class": road_class, "preset": tuk.params.name, "idle_s": idle_s,
            "road_n_max_cycles_per_m": N_MAX_SHORT, "tyre_patch_m": tuk.patch_length_m,
            "route": [{"name": f.name, "start_m": round(f.start_m, 3),
                       "length_m": round(f.length_m, 3)} for f in tuk.route],
        })
    return session.path


def _write_data(folder: Path, raw: bytes, block, compress: bool) -> str:
    """Write the byte stream and the decoded samples; return the files' suffix."""
    import io

    from tuktuk_tui.recording.folder import RAW, SAMPLES
    from tuktuk_tui.recording.samples_csv import CSV_HEADER, write_samples_csv

    # xz (stdlib lzma) keeps both files of the full 250 Hz plan under 5 MB (about 4.1 MB;
    # gzip makes 6 MB, plain files 12.9 MB). The session reads .xz transparently.
    opener = (lambda p: lzma.open(p, "wb", preset=9)) if compress else (lambda p: open(p, "wb"))
    suffix = ".xz" if compress else ""
    with opener(folder / (RAW + suffix)) as fh:
        fh.write(raw)
    text = io.StringIO()
    text.write(CSV_HEADER + "\n")
    write_samples_csv(text, block)
    with opener(folder / (SAMPLES + suffix)) as fh:
        fh.write(text.getvalue().encode())
    return suffix


_DEMO_README = """# demo-paper-plan: the paper's test plan, driven by the virtual tuk-tuk

Not measured data. Six laps of the 700 m campus loop (paper section III.C): 20, 30 and
40 km/h, two runs each (126, 84 and 63 s), back to back, with 3 s standing before and after;
each lap's 16 segments (4 left curves, 1 right curve, 3 uphill turns, straights) marked as
the vehicle enters them, plus a 0.2-0.6 s human reaction.

Model: quarter car preset `{preset}` (analysis.parameters), ISO 8608 class {road} road on the
loop down to 0.05 m wavelengths, followed by the tyre through a {patch:g} m contact patch (the
profile averaged over the patch, analysis.road.contact_patch_filter), two MPU-6050 at {rate} Hz,
±4 g (bias, gain error, 400 ug/sqrt(Hz) noise, quantisation), framed exactly as the firmware
frames it.

Files: `manifest.json` (laps, segments, device settings), `raw.bin.xz` (the byte stream) and
`samples.csv.xz` (decoded, m/s²). xz keeps the full 250 Hz plan at about 4.1 MB (plain: 12.9
MB; gzip: 6 MB); tuktuk reads the compressed files transparently, and
`tuktuk export recordings/demo-paper-plan --out demo.csv` writes a plain CSV.

Regenerate (byte for byte): `python -m tuktuk_tui.sim.demo --make-demo recordings/demo-paper-plan --seed {seed}`
"""


def _main(argv: Sequence[str] | None = None) -> int:
    import argparse

    parser = argparse.ArgumentParser(prog="python -m tuktuk_tui.sim.demo",
                                     description="Regenerate the demo recording.")
    parser.add_argument("--make-demo", metavar="DIR", required=True,
                        help="folder to (re)create, e.g. recordings/demo-paper-plan")
    parser.add_argument("--seed", type=int, default=2026)
    parser.add_argument("--plain", action="store_true", help="uncompressed raw.bin/samples.csv")
    args = parser.parse_args(argv)
    path = make_demo(args.make_demo, seed=args.seed, compress=not args.plain)
    size = sum(f.stat().st_size for f in path.iterdir())
    print(f"{path}: {size / 1e6:.2f} MB")
    return 0


if __name__ == "__main__":  # pragma: no cover
    sys.exit(_main())
