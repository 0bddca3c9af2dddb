"""Clipping is found from the data, without the sensor's range: flat tops at the record's
extreme, or samples at a common full scale (±2/4/8/16 g), with the count, the share of time
and the statement that the numbers over those stretches are lower bounds."""

from __future__ import annotations

import json

import numpy as np

from analysis.preparation import prepare
from analysis.preprocess import FLAT_TOP_SAMPLES, G0, detect_clipping
from tuktuk_tui.cli import main

FS = 100.0


def _ride(seconds: float = 40.0, amplitude: float = 12.0, seed: int = 2):
    """Seat-like acceleration in m/s² with gravity: z swings ``amplitude`` around 1 g."""
    rng = np.random.default_rng(seed)
    t = np.arange(int(seconds * FS)) / FS
    z = G0 + amplitude * np.sin(2 * np.pi * 1.3 * t) + rng.normal(scale=0.4, size=t.size)
    xy = rng.normal(scale=0.3, size=(t.size, 2))
    return t, np.column_stack([xy, z])


def _on_a_phone_rail(acc, rng):
    """z clipped at +2 g the way a phone writes it: calibrated, a few counts around the rail."""
    out = acc.copy()
    over = out[:, 2] >= 2 * G0
    out[over, 2] = 2 * G0 + rng.uniform(-0.02, 0.02, size=int(over.sum()))
    # The samples at the rail: those clipped, and those that came within 1 % of it anyway.
    return out, int(np.sum(np.abs(out[:, 2] / (2 * G0) - 1) <= 0.01))


def test_a_phone_rail_with_calibration_wobble_is_clipping_without_a_range():
    rng = np.random.default_rng(5)
    t, acc = _ride()
    clipped, n_over = _on_a_phone_rail(acc, rng)
    c = detect_clipping(clipped)
    assert c.clipped == (False, False, True)
    assert c.rail_g == (None, None, 2.0)
    assert c.n_clipped[2] == n_over
    assert c.share_rows == n_over / t.size
    warnings = prepare({"seat": clipped}, t=t).warnings
    line = next(w for w in warnings if w.startswith("seat z: clipping"))
    assert f"{n_over} samples within 1 % of ±2 g" in line
    share = next(w for w in warnings if "of the time is clipped" in w)
    pct = float(share.split("seat: ")[1].split(" %")[0])
    assert abs(pct - 100 * n_over / t.size) < 0.05
    assert "lower bounds" in share


def test_a_flat_top_at_an_uncommon_value_is_clipping_and_a_single_touch_is_not():
    t, acc = _ride(amplitude=5.0)
    flat = acc.copy()
    rail = G0 + 3.3
    flat[:, 2] = np.minimum(flat[:, 2], rail)
    c = detect_clipping(flat)
    assert c.clipped[2] and c.rail_g[2] is None and c.n_clipped[2] == int(np.sum(flat[:, 2] == rail))
    # Two samples at one peak value: a peak between samples, not the rail.
    two = acc.copy()
    i = int(np.argmax(two[:, 2]))
    two[i + 1, 2] = two[i, 2]
    assert FLAT_TOP_SAMPLES == 3
    assert detect_clipping(two).clipped == (False, False, False)
    # A signal that peaks well below any common full scale is not clipped.
    assert detect_clipping(acc).clipped == (False, False, False)


def test_analyze_warns_of_a_phone_rail_in_a_g_file_and_lists_the_stretches(tmp_path, capsys):
    rng = np.random.default_rng(6)
    t, acc = _ride()
    clipped, n_over = _on_a_phone_rail(acc, rng)
    path = tmp_path / "phone.csv"
    rows = ["t,ax,ay,az"] + [f"{ti:.4f},{a[0] / G0:.6f},{a[1] / G0:.6f},{a[2] / G0:.6f}"
                             for ti, a in zip(t, clipped)]
    path.write_text("\n".join(rows) + "\n")
    assert main(["analyze", str(path), "--json"]) == 0
    doc = json.loads(capsys.readouterr().out)
    warn = [w for w in doc["warnings"] if "clipping" in w or "clipped" in w]
    assert any(f"{n_over} samples within 1 % of ±2 g" in w for w in warn), (n_over, warn)
    assert any("lower bounds" in w for w in warn), warn
    spans = doc["preprocessing"]["clipped_spans_s"]
    assert spans and all(0.0 <= a <= b <= 40.0 for a, b in spans)
    # Every moment the signal was over the rail lies in a listed stretch.
    over_t = t[acc[:, 2] >= 2 * G0]
    inside = np.zeros(over_t.size, bool)
    for a, b in spans:
        inside |= (over_t >= a - 1e-6) & (over_t <= b + 1e-6)
    assert inside.all()
