"""Values beyond a sensor's own full scale (5 % tolerance) are refused by every command; each
sensor of a session is held to its own range (seat ±4 g, differential ±16 g)."""

from __future__ import annotations

import json

import numpy as np
import pytest

from tuktuk_tui.cli import main
from tuktuk_tui.device.decoder import SampleBlock
from tuktuk_tui.recording.session import Session

G0 = 9.80665
FS = 250.0


def _session(root, name, device, seat_peak_g=None, diff_peak_g=None):
    rng = np.random.default_rng(7)
    n = int(40 * FS)
    t = np.arange(n) / FS
    seat = rng.normal(scale=0.3, size=(n, 3)) + [0.0, 0.0, G0]
    diff = rng.normal(scale=0.6, size=(n, 3)) + [0.0, 0.0, G0]
    if seat_peak_g:
        seat[int(12 * FS), 2] = seat_peak_g * G0
    if diff_peak_g:
        diff[int(20 * FS), 2] = diff_peak_g * G0
    s = Session.create(root, name, created="2026-01-05T10:00:00Z", device=device)
    s.write_samples(SampleBlock(np.arange(n), t, seat, diff, np.full(n, 0x03, np.uint8)))
    s.start_lap(20, 1, t=1.0)
    s.end_lap(39.0)
    s.close()
    return s.path


@pytest.mark.parametrize("argv", [["analyze", "{p}"], ["report", "{p}", "--out", "{out}"],
                                  ["modal", "--measured", "{p}"], ["tune", "--recording", "{p}"]])
def test_a_value_25_percent_over_full_scale_is_refused(tmp_path, argv, capsys):
    path = _session(tmp_path, "over", {"rate_hz": 250, "range_g": 4}, seat_peak_g=5.0)
    code = main([a.format(p=path, out=tmp_path / "out") for a in argv])
    err = capsys.readouterr().err
    assert code == 2 and err.count("\n") == 1
    assert "1 seat values beyond the sensor's ±4 g full scale" in err
    assert "first at t = 12.000 s" in err


def test_a_value_at_the_rail_is_not_refused(tmp_path, capsys):
    path = _session(tmp_path, "rail", {"rate_hz": 250, "range_g": 4}, seat_peak_g=4.0)
    assert main(["analyze", str(path), "--json"]) == 0
    json.loads(capsys.readouterr().out)


def test_each_sensor_is_held_to_its_own_range(tmp_path, capsys):
    device = {"rate_hz": 250, "range_g": 4, "range_seat_g": 4, "range_diff_g": 16}
    path = _session(tmp_path, "pothole", device, diff_peak_g=10.0)
    assert main(["analyze", str(path), "--json"]) == 0
    doc = json.loads(capsys.readouterr().out)
    assert not any("diff z: clipping" in w for w in doc["warnings"])
    path = _session(tmp_path, "broken", device, diff_peak_g=17.5)
    assert main(["analyze", str(path)]) == 2
    assert "1 diff values beyond the sensor's ±16 g full scale" in capsys.readouterr().err
