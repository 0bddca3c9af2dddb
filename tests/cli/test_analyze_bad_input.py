"""Option values that are not numbers a user could mean give one line and exit 2, and the
spectra refuse a resolution that is not a positive number (AnalysisInputError, not ValueError)."""

from __future__ import annotations

import numpy as np
import pytest

from analysis.errors import AnalysisInputError
from analysis.preprocess import G0
from analysis.spectra import welch_psd
from tuktuk_tui.cli import main


def _csv(tmp_path):
    t = np.arange(3000) / 100.0
    z = G0 + np.sin(2 * np.pi * 1.2 * t)
    lines = ["t,ax,ay,az"] + [f"{ti:.2f},0.01,{0.1 * np.sin(ti):.5f},{zi:.5f}" for ti, zi in zip(t, z)]
    path = tmp_path / "ok.csv"
    path.write_text("\n".join(lines) + "\n")
    return path


@pytest.mark.parametrize("extra, message", [
    (["--resolution", "nan"], "--resolution"),
    (["--resolution", "inf"], "--resolution"),
    (["--range-g", "-2"], "--range-g"),
    (["--range-g", "0"], "--range-g"),
    (["--start", "-5"], "--start"),
    (["--end", "-1"], "--end"),
    (["--start", "nan"], "--start"),
])
def test_analyze_option_values_one_line_exit_2(tmp_path, capsys, extra, message):
    code = main(["analyze", str(_csv(tmp_path)), *extra])
    cap = capsys.readouterr()
    assert code == 2, cap.err
    lines = cap.err.strip().splitlines()
    assert len(lines) == 1 and message in lines[0], cap.err
    assert cap.out == ""


@pytest.mark.parametrize("resolution", [float("nan"), 0.0, -0.1, float("inf")])
def test_welch_refuses_a_resolution_that_is_not_positive(resolution):
    x = np.sin(np.arange(2000) / 10.0)
    with pytest.raises(AnalysisInputError, match="resolution"):
        welch_psd(x, 100.0, resolution_hz=resolution)


def test_a_constant_axis_is_no_signal_not_clipping():
    from analysis.preparation import prepare
    from analysis.preprocess import detect_clipping

    t = np.arange(3000) / 100.0
    acc = np.column_stack([np.zeros_like(t), 0.1 * np.sin(t), G0 + np.sin(2 * np.pi * 1.2 * t)])
    c = detect_clipping(acc)
    assert c.clipped == (False, False, False)
    warnings = prepare({"a": acc}, t=t).warnings
    assert not any("clipping" in w for w in warnings), warnings
    assert any(w.startswith("a x: constant") and "no signal" in w for w in warnings), warnings
    # A real flat top next to it is still found.
    clipped = acc.copy()
    clipped[:, 2] = np.minimum(clipped[:, 2], G0 + 0.8)
    assert detect_clipping(clipped).clipped == (False, False, True)


def test_a_clock_that_steps_back_keeps_the_rate_and_the_first_log():
    from analysis.preparation import prepare

    fs = 100.0
    t1 = np.arange(3000) / fs          # 30 s log ...
    t2 = np.arange(500) / fs           # ... followed by a 5 s log whose clock restarts at 0
    t = np.concatenate([t1, t2])
    rng = np.random.default_rng(3)
    acc = np.column_stack([0.1 * rng.normal(size=t.size), 0.1 * rng.normal(size=t.size),
                           G0 + np.sin(2 * np.pi * 1.2 * t)])
    p = prepare({"a": acc}, t=t)
    assert p.fs == pytest.approx(fs)                       # not 2x from the negative step
    assert p.t[-1] - p.t[0] == pytest.approx(29.99, abs=0.02)  # the 30 s log is kept whole
    assert any("steps back 1 time " in w and "split it" in w for w in p.warnings), p.warnings


def test_absurd_values_give_one_line_without_numpy_warnings(tmp_path):
    import subprocess
    import sys

    lines = ["t,ax,ay,az"] + [f"{i / 100:.2f},0.01,0.02,9.8{i % 7}" for i in range(3000)]
    lines[101] = "1.00,1e300,0,9.8"
    path = tmp_path / "huge.csv"
    path.write_text("\n".join(lines) + "\n")
    proc = subprocess.run([sys.executable, "-W", "default", "-m", "tuktuk_tui", "analyze", str(path)],
                          capture_output=True, text=True, timeout=60)
    assert proc.returncode == 2 and proc.stdout == ""
    assert proc.stderr.count("\n") == 1 and "cannot tell the units" in proc.stderr, proc.stderr


@pytest.mark.parametrize("name", ["samples.csv.xz", "raw.bin.xz", "manifest.json"])
def test_a_file_of_a_session_folder_means_the_session(repo_dir, capsys, name):
    demo = repo_dir / "recordings" / "demo-paper-plan"
    assert (demo / name).is_file(), f"demo recording lacks {name}"
    code = main(["analyze", str(demo / name), "--lap", "2", "--json"])
    cap = capsys.readouterr()
    assert code == 0, cap.err
    import json

    doc = json.loads(cap.out)
    assert doc["input"]["format"] == "tuktuk-session"
    assert doc["preprocessing"]["n_samples"] == 126 * 250


def _session_with_flags(root, flags):
    from tuktuk_tui.device.decoder import SampleBlock
    from tuktuk_tui.recording.session import Session

    n = 5000
    t = np.arange(n) / 250.0
    rng = np.random.default_rng(4)
    acc = np.column_stack([0.05 * rng.normal(size=n), 0.05 * rng.normal(size=n),
                           G0 + np.sin(2 * np.pi * 1.1 * t)])
    s = Session.create(root, "qa-flags", created="2026-01-05T10:00:00Z",
                       device={"rate_hz": 250, "range_g": 4})
    diff = acc + np.column_stack([np.zeros(n), np.zeros(n), 2 * np.sin(2 * np.pi * 9 * t)])
    s.write_samples(SampleBlock(np.arange(n, dtype=np.int64), t, acc, diff,
                                np.full(n, flags, np.uint8)))
    s.close()
    return s.path


def test_a_seat_that_was_never_ok_is_not_evaluated_as_a_seat(tmp_path, capsys):
    import json

    path = _session_with_flags(tmp_path, 0x02)   # diff_ok only
    assert main(["analyze", str(path), "--json"]) == 0
    doc = json.loads(capsys.readouterr().out)
    assert set(doc["sensors"]) == {"diff"} and doc["evaluation_sensor"] == "diff"
    assert any("seat_ok never set" in n for n in doc["input"]["notes"])
    assert main(["analyze", str(path)]) == 0
    assert "ISO 2631-1 diff (for comparison, not a seat)" in capsys.readouterr().out


def test_a_session_with_neither_sensor_ok_is_refused(tmp_path, capsys):
    path = _session_with_flags(tmp_path, 0x00)
    assert main(["analyze", str(path)]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "neither sensor was recorded" in err


def _running_max(y, fs):
    n1 = int(fs)
    return float(np.sqrt(np.max(np.convolve(y ** 2, np.ones(n1) / n1, "valid"))))


def test_fft_weighting_of_a_cut_record_has_no_edge_transient():
    """Broadband vibration cut out of a longer ride: weighting the cut alone must give the MTVV
    and peak of the same samples weighted inside the whole ride (the edges must not ring)."""
    from scipy import signal as sg

    from analysis.weighting import weight

    fs = 250.0
    rng = np.random.default_rng(8)
    ride = sg.lfilter(*sg.butter(2, [0.5, 30.0], btype="band", fs=fs), rng.normal(size=int(600 * fs)))
    worst_mtvv = worst_peak = 0.0
    for k in range(8):
        cut = slice(int((20 + 70 * k) * fs), int((80 + 70 * k) * fs))
        ref = weight(ride, fs, "Wd")[cut]
        alone = weight(ride[cut], fs, "Wd")
        worst_mtvv = max(worst_mtvv, abs(_running_max(alone, fs) / _running_max(ref, fs) - 1))
        worst_peak = max(worst_peak, abs(np.max(np.abs(alone)) / np.max(np.abs(ref)) - 1))
    # (the old odd reflection about the noisy end sample: MTVV +149 %)
    assert worst_mtvv < 0.05 and worst_peak < 0.1, (worst_mtvv, worst_peak)


def test_fft_weighting_of_a_steady_sine_still_continues_it():
    from analysis.weighting import weight

    fs = 250.0
    t = np.arange(int(60 * fs)) / fs
    y = weight(np.sin(2 * np.pi * 1.0 * t), fs, "Wk")
    steady = np.sqrt(np.mean(y[int(10 * fs):-int(10 * fs)] ** 2))
    assert _running_max(y, fs) == pytest.approx(steady, rel=2e-3)
    assert np.max(np.abs(y)) == pytest.approx(steady * np.sqrt(2), rel=2e-3)
