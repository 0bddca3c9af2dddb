"""ISO 2631-5 and the time history side by side with an independent implementation: phonometry 3.3.

phonometry needs Python >= 3.13 (this project runs on an older one), so it runs in its own venv
in a subprocess on the same signals, written to a file. The venv is made once in
``~/.cache/tuktuk/phonometry-3.3`` (or ``$TUKTUK_PHONOMETRY_PYTHON`` names an interpreter that
has it). The tests skip only where no Python >= 3.13 exists or pip cannot install phonometry.

Both sides are given the same conditioned input (mean removed): the comparison is of the method
(Formulae 1-5, C.1-C.5), not of the conditioning, which the standard leaves to the user.
"""

from __future__ import annotations

import glob
import json
import os
import shutil
import subprocess
from pathlib import Path

import numpy as np
import pytest

from analysis.shocks import Subject, multiple_shocks
from analysis.time_history import lap_time_history
from analysis.weighting import weight
from tuktuk_tui.device.protocol import G0, lsb_per_g
from tuktuk_tui.sim.virtual import VirtualTukTuk

PHONOMETRY = "phonometry==3.3"
SUBJECT = Subject(sex="male", start_age=25.0, years=15, days_per_year=220)
EXPOSURE_H = 6.0

_RUNNER = r"""
import json, sys
import numpy as np
import phonometry
from phonometry.vibration import multiple_shock_assessment
from phonometry.vibration.human_vibration import running_rms, vibration_dose_value

data = np.load(sys.argv[1])
cfg = json.loads(sys.argv[2])
out = {"version": phonometry.__version__}
for name in cfg["signals"]:
    z = data[name]
    r = multiple_shock_assessment(z - z.mean(), cfg["fs"], start_age=cfg["start_age"],
                                  years=cfg["years"], days_per_year=cfg["days_per_year"],
                                  exposure_time=cfg["exposure_h"] * 3600.0,
                                  measurement_time=z.size / cfg["fs"], sex=cfg["sex"])
    aw = data[name + "_aw"]
    rr = running_rms(aw, cfg["fs"], integration_time=1.0)
    out[name] = {"Dz": r.acceleration_dose, "Dzd": r.daily_dose, "Sd": r.compression_dose,
                 "R": r.risk, "P": r.probability, "peaks": int(len(r.peaks)),
                 "rms": rr[data[name + "_idx"]].tolist(), "mtvv": float(rr.max()),
                 "vdv": vibration_dose_value(aw, cfg["fs"])}
print(json.dumps(out))
"""


def _base_python() -> str | None:
    """An interpreter of Python >= 3.13: on PATH or under pyenv."""
    candidates = [shutil.which(n) for n in ("python3.14", "python3.13")]
    candidates += sorted(glob.glob(os.path.expanduser("~/.pyenv/versions/3.1[3-9]*/bin/python")))
    for c in candidates:
        if not c:
            continue
        ok = subprocess.run([c, "-c", "import sys; sys.exit(sys.version_info < (3, 13))"],
                            capture_output=True, timeout=60)
        if ok.returncode == 0:
            return c
    return None


def _has_phonometry(python: str) -> bool:
    r = subprocess.run([python, "-c", "import phonometry, sys; "
                        "sys.exit(phonometry.__version__ != '3.3.0')"],
                       capture_output=True, timeout=120)
    return r.returncode == 0


@pytest.fixture(scope="module")
def phonometry_python() -> str:
    """An interpreter with phonometry 3.3, made on first use; skip where it cannot be."""
    given = os.environ.get("TUKTUK_PHONOMETRY_PYTHON")
    if given and _has_phonometry(given):
        return given
    venv = Path(os.environ.get("XDG_CACHE_HOME", Path.home() / ".cache")) / "tuktuk" / \
        "phonometry-3.3"
    python = venv / "bin" / "python"
    if python.exists() and _has_phonometry(str(python)):
        return str(python)
    base = _base_python()
    if base is None:
        pytest.skip("phonometry 3.3 needs Python >= 3.13; none on PATH or under ~/.pyenv")
    shutil.rmtree(venv, ignore_errors=True)
    made = subprocess.run([base, "-m", "venv", str(venv)], capture_output=True, text=True,
                          timeout=300)
    if made.returncode != 0:
        pytest.skip(f"cannot make a Python >= 3.13 venv: {made.stderr.strip()[-200:]}")
    pip = subprocess.run([str(python), "-m", "pip", "install", "-q", PHONOMETRY],
                         capture_output=True, text=True, timeout=1800)
    if pip.returncode != 0 or not _has_phonometry(str(python)):
        pytest.skip(f"pip cannot install {PHONOMETRY}: {pip.stderr.strip()[-200:]}")
    return str(python)


def _signals() -> tuple[float, dict[str, np.ndarray]]:
    """Seat z of the virtual tuk-tuk at 20/30/40 km/h, one lap with speed bumps, and a shock
    train of both signs on noise."""
    out = {}
    fs = 250.0
    for speed in (20, 30, 40):
        tuk = VirtualTukTuk(speed_kmh=speed, seed=speed)
        counts, _ = tuk.counts(int(60 * fs))
        out[f"lap_{speed}"] = counts[:, 2].astype(float) * (G0 / lsb_per_g(tuk.range_g))
    bumps = out["lap_30"].copy()
    rng = np.random.default_rng(16)
    for at in range(1000, bumps.size - 100, 2500):
        w = int(rng.integers(8, 25))
        bumps[at:at + w] += rng.uniform(20, 45) * np.sin(np.pi * np.arange(w) / w)
    out["lap_30_bumps"] = bumps
    train = 9.81 + rng.normal(0.0, 0.5, int(90 * fs))
    for at in range(500, train.size - 100, 1300):
        w = int(rng.integers(6, 30))
        train[at:at + w] += rng.choice([-1, 1]) * rng.uniform(10, 60) * np.sin(
            np.pi * np.arange(w) / w)
    out["shock_train"] = train
    return fs, out


def test_iso2631_5_and_time_history_agree_with_phonometry_within_1_percent(phonometry_python,
                                                                          tmp_path):
    fs, signals = _signals()
    arrays, ours = {}, {}
    for name, z in signals.items():
        seat = np.column_stack([np.zeros_like(z), np.zeros_like(z), z])
        h = lap_time_history(seat, fs)
        aw = weight(z, fs, "Wk")
        arrays[name] = z
        arrays[name + "_aw"] = aw
        arrays[name + "_idx"] = (np.rint(np.asarray(h.t_s) * fs).astype(int) - 1)
        ours[name] = (multiple_shocks(z, fs, exposure_h=EXPOSURE_H, subject=SUBJECT), h)
    path = tmp_path / "signals.npz"
    np.savez(path, **arrays)
    cfg = {"signals": list(signals), "fs": fs, "start_age": SUBJECT.start_age,
           "years": SUBJECT.years, "days_per_year": SUBJECT.days_per_year,
           "exposure_h": EXPOSURE_H, "sex": SUBJECT.sex}
    run = subprocess.run([phonometry_python, "-c", _RUNNER, str(path), json.dumps(cfg)],
                         capture_output=True, text=True, timeout=600)
    assert run.returncode == 0, run.stderr[-2000:]
    theirs = json.loads(run.stdout)
    assert theirs["version"] == "3.3.0"
    worst = {}
    for name, (dose, h) in ours.items():
        t = theirs[name]
        pairs = {"Dz": (dose.acceleration_dose, t["Dz"]), "Dzd": (dose.daily_dose, t["Dzd"]),
                 "Sd": (dose.compressive_stress, t["Sd"]), "R": (dose.risk, t["R"]),
                 "P": (dose.probability, t["P"]), "MTVV": (h.mtvv["z"], t["mtvv"]),
                 "VDV": (h.vdv_total["z"], t["vdv"])}
        for key, (a, b) in pairs.items():
            worst[(name, key)] = abs(a - b) / abs(b)
        rms = np.asarray(h.running_rms["z"])
        worst[(name, "rms")] = float(np.max(np.abs(rms - t["rms"]) / np.asarray(t["rms"])))
        # Peaks counted: the same up to the record's two ends (zero padding vs wrap-around).
        assert abs(dose.peaks - t["peaks"]) <= 4
    print("largest relative difference from phonometry 3.3: "
          + ", ".join(f"{n}/{k} {v:.1e}" for (n, k), v in sorted(worst.items(),
                                                                 key=lambda kv: -kv[1])[:5]))
    bad = {k: v for k, v in worst.items() if v > 0.01}
    assert not bad, bad
    # The risk the laps show is a real number, not a degenerate zero.
    assert all(d.risk > 0 for d, _ in ours.values())
