"""Benchmark of reading other tools' text files: peak memory against file size.

Each case is read by :func:`tuktuk_tui.recording.importer.load_text` in a fresh child process,
whose peak resident set size (``VmHWM``, reset at its start) is measured; the figures printed are

  file        - the case and its size on disk;
  rows        - data rows read (or the one-line refusal);
  decoded     - the numbers kept: rows x 4 columns (time, x, y, z) x 8 bytes;
  peak RSS    - of the child, and the same minus the interpreter with numpy and the importer
                loaded (the baseline, printed first);
  ratio       - (peak - baseline) / decoded;
  bound       - peak <= 3 x decoded + 150 MB, the target;
  time        - wall seconds in the child.

Cases: generated ``t,x,y,z`` CSV files of 10, 100 and 500 MB (``--sizes`` to change), a sparse
1 GB file (all zero bytes, no disk used), a 2 MB ``.csv.gz`` of zero bytes (about 2 GB
decompressed), and a ``.csv.gz`` of one CSV row repeated (a zip bomb in text form).

Run: .venv/bin/python bench/bench_loading.py [--sizes 10,100,500] [--keep DIR]
"""

from __future__ import annotations

import argparse
import gzip
import json
import os
import subprocess
import sys
import tempfile
from pathlib import Path

import numpy as np

REPO = Path(__file__).resolve().parents[1]
MB = 1024 * 1024

_CHILD = r"""
import json, sys, time
# A forked child inherits its parent's peak RSS: reset the high-water mark (Linux clear_refs 5)
# and read VmHWM at the end, so the figure is this process's own.
with open("/proc/self/clear_refs", "w") as f:
    f.write("5")
t0 = time.perf_counter()
from tuktuk_tui.errors import InputError
from tuktuk_tui.recording.importer import load_text
out = {}
if sys.argv[1] != "-":
    try:
        rec = load_text(sys.argv[1])
        out["rows"] = int(rec.metadata["rows"])
    except InputError as exc:
        out["refused"] = str(exc)
out["seconds"] = time.perf_counter() - t0
with open("/proc/self/status") as f:
    hwm = next(line for line in f if line.startswith("VmHWM:"))
out["maxrss"] = int(hwm.split()[1]) * 1024
print(json.dumps(out))
"""


def _child(path: str) -> dict:
    proc = subprocess.run([sys.executable, "-c", _CHILD, path], capture_output=True, text=True,
                          cwd=REPO, check=True)
    return json.loads(proc.stdout.strip().splitlines()[-1])


def _csv(path: Path, size_mb: int) -> Path:
    """A ``t,x,y,z`` file of about ``size_mb`` MB at 200 Hz, phone-like values."""
    rng = np.random.default_rng(1)
    rows_per_chunk = 100_000
    done, k = 0, 0
    with open(path, "w") as f:
        f.write("t,x,y,z\n")
        while done < size_mb * MB:
            t = (k * rows_per_chunk + np.arange(rows_per_chunk)) / 200.0
            acc = rng.normal(0, 0.5, (rows_per_chunk, 3)) + [0, 0, 9.80665]
            chunk = "\n".join(f"{a:.4f},{b:.5f},{c:.5f},{d:.5f}"
                              for a, (b, c, d) in zip(t, acc)) + "\n"
            f.write(chunk)
            done += len(chunk)
            k += 1
    return path


def _zeros_gz(path: Path, compressed_mb: float) -> Path:
    """Zero bytes gzip-compressed to about ``compressed_mb`` MB (about 1000x that unpacked)."""
    block = bytes(16 * MB)
    with gzip.open(path, "wb", compresslevel=9) as f:
        while path.stat().st_size < compressed_mb * MB:
            f.write(block)
    return path


def _rows_gz(path: Path, decoded_mb: int) -> Path:
    block = b"0.000,0.0,0.0,9.8\n" * (MB // 18)
    with gzip.open(path, "wb", compresslevel=6) as f:
        f.write(b"t,x,y,z\n")
        for _ in range(decoded_mb):
            f.write(block)
    return path


def main(argv=None) -> int:
    """Run the cases and print the table."""
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--sizes", default="10,100,500", help="generated CSV sizes in MB")
    ap.add_argument("--keep", help="folder for the generated files (default: a temporary one)")
    args = ap.parse_args(argv)
    sizes = [int(s) for s in args.sizes.split(",") if s]
    tmp = tempfile.TemporaryDirectory() if not args.keep else None
    folder = Path(args.keep or tmp.name)
    folder.mkdir(parents=True, exist_ok=True)
    base = _child("-")["maxrss"]
    print(f"baseline (python + numpy + importer): {base / MB:.0f} MB")
    print(f"{'file':34} {'size':>9} {'rows':>11} {'decoded':>9} {'peak RSS':>9} "
          f"{'- base':>8} {'ratio':>6} {'bound':>6} {'time':>7}")
    cases = [(f"generated CSV {s} MB", lambda s=s: _csv(folder / f"gen{s}.csv", s))
             for s in sizes]
    cases += [("sparse 1 GB of zero bytes", lambda: _sparse(folder / "sparse.csv")),
              ("2 MB .csv.gz of zero bytes", lambda: _zeros_gz(folder / "zeros.csv.gz", 2)),
              (".csv.gz of one row x 1 GB", lambda: _rows_gz(folder / "rows.csv.gz", 1024))]
    for name, make in cases:
        path = make()
        res = _child(str(path))
        size = path.stat().st_size
        rows = res.get("rows")
        decoded = (rows or 0) * 4 * 8
        peak = res["maxrss"]
        ok = peak <= 3 * decoded + 150 * MB
        ratio = f"{(peak - base) / decoded:.2f}" if decoded else "-"
        shown = f"{rows:,}" if rows is not None else "refused"
        print(f"{name:34} {size / MB:8.1f}M {shown:>11} {decoded / MB:8.0f}M {peak / MB:8.0f}M "
              f"{(peak - base) / MB:7.0f}M {ratio:>6} {'ok' if ok else 'OVER':>6} "
              f"{res['seconds']:6.2f}s")
        if "refused" in res:
            print(f"    refused: {res['refused']}")
        if args.keep is None:
            path.unlink()
    if tmp is not None:
        tmp.cleanup()
    return 0


def _sparse(path: Path) -> Path:
    with open(path, "wb") as f:
        f.truncate(1024 * MB)
    return path


if __name__ == "__main__":
    os.environ.setdefault("PYTHONPATH", str(REPO))
    sys.exit(main())
