"""Benchmark of the offline FFT weighting beside an open implementation: phonometry 3.3's
``apply_weighting`` (ISO 8041-1 analog H applied on the FFT bins), 6 axes x 1,200 s x 250 Hz.

Both apply the same analog Wk at every bin; they differ in what they do at the record's ends:
phonometry multiplies the record's own FFT (circular: the end wraps onto the start), tuktuk pads
the record (odd reflection and the edges' local level, blended) to a fast FFT length so the
product is a linear convolution. The benchmark prints

  time      - CPU seconds of the best of 5 runs, tuktuk (all 6 axes in one call, and 6 calls of
              one axis) and phonometry (6 calls, its API is 1-D), and the ratio;
  agreement - max |tuktuk - phonometry| over the interior (60 s from each end) relative to the
              weighted r.m.s., on ride-like noise band-limited to 100 Hz, and on white noise,
              where the two Nyquist-bin conventions differ (tuktuk keeps |H(fs/2)| so that the
              bin stays real, phonometry's irfft keeps Re H(fs/2));
  edges     - the same over the first and last 10 s, where the circular wrap differs by design.

phonometry needs Python >= 3.13; the benchmark uses ``$PHONOMETRY_PYTHON``, else
``/tmp/pheno/bin/python``, else makes that venv with pyenv's 3.13 and pip-installs
phonometry==3.3. Where none of that works it prints tuktuk's figures and says it skipped the
comparison.

Run: .venv/bin/python bench/bench_weighting.py
"""

from __future__ import annotations

import glob
import json
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

REPO = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(REPO))

from analysis.weighting import weight  # noqa: E402

FS = 250.0
SECONDS = 1200.0
AXES = 6
REPEATS = 5
PHONO_VENV = Path("/tmp/pheno")

_PHONO_SIDE = """
import json, sys, time
import numpy as np
from phonometry.vibration.human_vibration import apply_weighting
src, out = sys.argv[1], sys.argv[2]
x = np.load(src)
apply_weighting(x[:5000, 0], 250.0, "Wk")
best = float("inf")
for _ in range(int(sys.argv[3])):
    t0 = time.process_time()
    y = np.column_stack([apply_weighting(x[:, i], 250.0, "Wk") for i in range(x.shape[1])])
    best = min(best, time.process_time() - t0)
np.save(out, y)
import phonometry
print(json.dumps({"cpu_s": best, "version": getattr(phonometry, "__version__", "?")}))
"""


def _signals() -> dict[str, np.ndarray]:
    rng = np.random.default_rng(2631)
    n = int(FS * SECONDS)
    white = rng.normal(0.0, 1.0, (n, AXES))
    spectrum = np.fft.rfft(white, axis=0)
    spectrum[np.fft.rfftfreq(n, 1.0 / FS) > 100.0] = 0.0  # ride vibration: nothing near Nyquist
    return {"ride-like (0-100 Hz)": np.fft.irfft(spectrum, n=n, axis=0), "white noise": white}


def _phonometry_python() -> str | None:
    given = os.environ.get("PHONOMETRY_PYTHON")
    candidates = [given] if given else []
    candidates.append(str(PHONO_VENV / "bin" / "python"))
    for python in candidates:
        if python and Path(python).exists() and subprocess.run(
                [python, "-c", "import phonometry"], capture_output=True).returncode == 0:
            return python
    for base in sorted(glob.glob(os.path.expanduser("~/.pyenv/versions/3.13*/bin/python"))):
        made = subprocess.run([base, "-m", "venv", str(PHONO_VENV)], capture_output=True)
        pip = str(PHONO_VENV / "bin" / "pip")
        if made.returncode == 0 and subprocess.run(
                [pip, "install", "-q", "phonometry==3.3"], capture_output=True).returncode == 0:
            return str(PHONO_VENV / "bin" / "python")
    return None


def _ours(x: np.ndarray) -> tuple[float, float, np.ndarray]:
    weight(x[:5000], FS, "Wk")  # warm the memoised response and the FFT plans
    best_2d = best_1d = float("inf")
    for _ in range(REPEATS):
        t0 = time.process_time()
        y = weight(x, FS, "Wk")
        best_2d = min(best_2d, time.process_time() - t0)
        t0 = time.process_time()
        for i in range(x.shape[1]):
            weight(x[:, i], FS, "Wk")
        best_1d = min(best_1d, time.process_time() - t0)
    return best_2d, best_1d, y


def _agreement(y: np.ndarray, yp: np.ndarray) -> tuple[float, float]:
    e = int(60 * FS)
    edge = int(10 * FS)
    scale = float(np.std(yp[e:-e]))
    interior = float(np.max(np.abs(y[e:-e] - yp[e:-e]))) / scale
    edges = float(max(np.max(np.abs(y[:edge] - yp[:edge])),
                      np.max(np.abs(y[-edge:] - yp[-edge:])))) / scale
    return interior, edges


def main() -> None:
    print(f"Wk weighting of {AXES} axes x {SECONDS:.0f} s x {FS:.0f} Hz "
          f"({int(SECONDS * FS):,} samples each), best of {REPEATS}, CPU seconds")
    python = _phonometry_python()
    if python is None:
        print("phonometry: skipped (no Python >= 3.13 with phonometry==3.3 could be set up)")
    with tempfile.TemporaryDirectory() as tmp:
        for label, x in _signals().items():
            t2d, t1d, y = _ours(x)
            print(f"\n[{label}]")
            print(f"  tuktuk, 6 axes in one call : {t2d:.3f} s")
            print(f"  tuktuk, 6 calls of one axis: {t1d:.3f} s")
            if python is None:
                continue
            src, out = os.path.join(tmp, "x.npy"), os.path.join(tmp, "y.npy")
            np.save(src, x)
            res = subprocess.run([python, "-c", _PHONO_SIDE, src, out, str(REPEATS)],
                                 capture_output=True, text=True, check=True)
            info = json.loads(res.stdout.strip().splitlines()[-1])
            interior, edges = _agreement(y, np.load(out))
            best = min(t2d, t1d)
            print(f"  phonometry {info['version']}, 6 calls  : {info['cpu_s']:.3f} s "
                  f"(tuktuk's best / phonometry = {best / info['cpu_s']:.2f})")
            print(f"  max difference, interior   : {interior:.2e} of the weighted r.m.s.")
            print(f"  max difference, first/last 10 s: {edges:.2e} (circular vs padded, by design)")


if __name__ == "__main__":
    main()
