"""Damaged recordings are refused the same way by every command that evaluates them."""

from __future__ import annotations

import numpy as np
import pytest

from tuktuk_tui.cli import main

G0 = 9.80665
FS = 250.0


@pytest.fixture
def beyond_full_scale(tmp_path, new_session):
    """A ±4 g session whose samples.csv holds one value of 1e30 m/s² in the seat z column."""
    rng = np.random.default_rng(4)
    n = int(40 * FS)
    t = np.arange(n) / FS
    seat = rng.normal(scale=0.3, size=(n, 3)) + [0.0, 0.0, G0]
    diff = rng.normal(scale=0.6, size=(n, 3)) + [0.0, 0.0, G0]
    seat[int(12.0 * FS), 2] = 1e30
    s = new_session(tmp_path, "damaged", t, seat, diff)
    s.start_lap(20, 1, t=1.0)
    s.end_lap(39.0)
    s.close()
    return s.path


@pytest.mark.parametrize("argv", [
    ["analyze", "{p}"], ["analyze", "{p}", "--lap", "1"], ["report", "{p}", "--out", "{out}"],
    ["modal", "--measured", "{p}"], ["tune", "--recording", "{p}"],
])
def test_values_beyond_full_scale_are_refused_by_every_command(beyond_full_scale, tmp_path,
                                                               argv, capsys):
    code = main([a.format(p=beyond_full_scale, out=tmp_path / "out") for a in argv])
    err = capsys.readouterr().err
    assert code == 2
    assert err.count("\n") == 1 and "Traceback" not in err
    assert "1 seat values beyond the sensor's ±4 g full scale" in err
    assert "first at t = 12.000 s" in err
    assert not (tmp_path / "out").exists()


def test_a_clock_with_a_four_digit_fraction_is_a_decimal_fraction(tmp_path, capsys):
    """HH:MM:SS:ffff (a phone app) at 200 Hz with 1.5 Hz and 10 Hz content."""
    import json

    fs, n = 200.0, 12000
    t = np.arange(n) / fs
    z = G0 + 0.8 * np.sin(2 * np.pi * 1.5 * t) + 0.3 * np.sin(2 * np.pi * 10.0 * t)
    lines = ["time;ax;ay;az"]
    for ti, zi in zip(t, z):
        whole = int(ti)
        frac = int(round((ti - whole) * 10000))
        lines.append(f"10:{whole // 60:02d}:{whole % 60:02d}:{frac:04d};0.01;0.02;{zi:.5f}")
    path = tmp_path / "phone.csv"
    path.write_text("\n".join(lines) + "\n")
    assert main(["analyze", str(path), "--json"]) == 0
    doc = json.loads(capsys.readouterr().out)
    assert doc["preprocessing"]["fs_hz"] == pytest.approx(fs, rel=1e-3)
    assert doc["preprocessing"]["n_samples"] == n
    peaks = doc["sensors"]["accelerometer"]["peaks"]
    assert peaks["sprung"]["frequency_hz"] == pytest.approx(1.5, abs=0.1)


def test_a_clock_read_wrongly_is_refused_not_thinned(tmp_path, capsys):
    """Milliseconds that wrap every 100 rows read as seconds step back: exit 2, not 10 %."""
    lines = ["time;ax;ay;az"]
    for i in range(3000):
        lines.append(f"10:00:{(i // 100) % 60:02d}.{(i % 100) * 7 % 100:02d};0.01;0.02;9.81")
    path = tmp_path / "bad-clock.csv"
    path.write_text("\n".join(lines) + "\n")
    assert main(["analyze", str(path)]) == 2
    err = capsys.readouterr().err
    assert "steps back on" in err and err.count("\n") == 1


@pytest.fixture
def session(tmp_path, new_session):
    rng = np.random.default_rng(8)
    n = int(30 * FS)
    t = np.arange(n) / FS
    seat = rng.normal(scale=0.3, size=(n, 3)) + [0.0, 0.0, G0]
    diff = rng.normal(scale=0.6, size=(n, 3)) + [0.0, 0.0, G0]
    s = new_session(tmp_path, "edited", t, seat, diff)
    s.start_lap(20, 1, t=1.0)
    s.end_lap(29.0)
    s.close()
    return s.path


def test_a_manifest_saved_with_a_bom_or_as_utf16_keeps_its_laps(session, capsys):
    import json

    manifest = session / "manifest.json"
    text = manifest.read_text(encoding="utf-8")
    for data in (b"\xef\xbb\xbf" + text.encode("utf-8"), text.encode("utf-16")):
        manifest.write_bytes(data)
        assert main(["analyze", str(session), "--json"]) == 0
        doc = json.loads(capsys.readouterr().out)
        assert [lap["id"] for lap in doc["laps"]] == [1]


@pytest.mark.parametrize("manifest, message", [
    ('{"a": ' * 100_000 + "1" + "}" * 100_000, "nested too deep"),
    (None, "3000 laps"),
])
def test_a_manifest_too_deep_or_too_large_is_refused(session, manifest, message, capsys):
    import json

    path = session / "manifest.json"
    if manifest is None:
        doc = json.loads(path.read_text(encoding="utf-8"))
        doc["laps"] = [dict(doc["laps"][0], id=i + 1) for i in range(3000)]
        manifest = json.dumps(doc)
    path.write_text(manifest, encoding="utf-8")
    for argv in (["analyze", str(session)], ["report", str(session), "--out",
                                             str(session.parent / "out")]):
        assert main(argv) == 2
        err = capsys.readouterr().err
        assert message in err and err.count("\n") == 1


def test_utf16_text_files_are_read(tmp_path, capsys):
    rng = np.random.default_rng(2)
    lines = ["t;ax;ay;az"] + [f"{i / 100:.2f};{rng.normal(0, .1):.4f};{rng.normal(0, .1):.4f};"
                              f"{9.81 + rng.normal(0, .2):.4f}" for i in range(3000)]
    path = tmp_path / "windows.csv"
    path.write_bytes("\r\n".join(lines).encode("utf-16"))
    assert main(["analyze", str(path)]) == 0
    assert "record: 30.0 s at 100 Hz" in capsys.readouterr().out


def test_a_fifo_is_refused_at_once(tmp_path):
    import os
    import subprocess
    import sys

    fifo = tmp_path / "stream.csv"
    os.mkfifo(fifo)
    proc = subprocess.run([sys.executable, "-m", "tuktuk_tui", "analyze", str(fifo)],
                          capture_output=True, text=True, timeout=120)
    assert proc.returncode == 2 and "not a regular file" in proc.stderr
    assert proc.stderr.count("\n") == 1
