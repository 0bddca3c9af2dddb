"""``tuktuk simulate --rate`` takes only rates the real device produces (a real subprocess).

The MPU-6050 samples at 1 kHz/(1 + SMPLRT_DIV) with the DLPF on (register map 4.2) and
the 115200-baud line carries at most 480 frames of 24 bytes a second, so the whole-Hz rates
are 4, 5, 8, 10, 20, 25, 40, 50, 100, 125, 200 and 250 Hz. Any other rate is refused in one
line that names the nearest achievable rates, with exit code 2; it is never rounded.
"""

from __future__ import annotations

import json
import subprocess
import sys

import numpy as np
import pytest

from tuktuk_tui.device import protocol as P
from tuktuk_tui.errors import InputError
from tuktuk_tui.ui.screens.simulator import Simulator


def _simulate(tmp_path, *args: str) -> subprocess.CompletedProcess:
    """``python -m tuktuk_tui simulate ARGS --out FILE --duration 2 --json`` in ``tmp_path``."""
    return subprocess.run(
        [sys.executable, "-m", "tuktuk_tui", "simulate", *args, "--out",
         str(tmp_path / "stream.bin"), "--duration", "2", "--json"],
        capture_output=True, text=True, timeout=120, cwd=tmp_path)


@pytest.mark.parametrize("rate,nearest", [
    # Between two divider rates: both neighbours, with their SMPLRT_DIV.
    ("150", ["125 Hz (SMPLRT_DIV=7)", "200 Hz (SMPLRT_DIV=4)"]),
    # Just above the default: 250 Hz below, and 500 Hz is too much for the line.
    ("251", ["250 Hz (SMPLRT_DIV=3)", "500 Hz, the next, is more than the 115200-baud line"]),
    # 333.3 Hz is SMPLRT_DIV=2, but the config frame carries whole Hz.
    ("333", ["250 Hz (SMPLRT_DIV=3)"]),
    # Too low: SMPLRT_DIV is 8 bits, 1000/250 = 4 Hz is the slowest whole-Hz rate.
    ("3", ["below", "4 Hz (SMPLRT_DIV=249)"]),
    ("0", ["below", "4 Hz (SMPLRT_DIV=249)"]),
    ("-250", ["below", "4 Hz (SMPLRT_DIV=249)"]),
    # The sensor makes 500 and 1000 Hz, the 115200-baud line does not carry them.
    ("500", ["480 frames/s", "250 Hz (SMPLRT_DIV=3)"]),
    ("1000", ["480 frames/s", "250 Hz (SMPLRT_DIV=3)"]),
])
def test_an_impossible_rate_is_one_line_naming_the_nearest_and_exit_2(tmp_path, rate, nearest):
    proc = _simulate(tmp_path, "--rate", rate)
    assert proc.returncode == 2, proc.stderr
    lines = proc.stderr.strip().splitlines()
    assert len(lines) == 1 and "Traceback" not in proc.stderr, proc.stderr
    assert lines[0].startswith(f"tuktuk simulate: error: --rate {rate} Hz ")
    for words in nearest:
        assert words in lines[0], lines[0]
    assert proc.stdout == "" and not (tmp_path / "stream.bin").exists()  # nothing was written


def test_the_firmware_branch_refuses_an_impossible_rate_alike(tmp_path):
    """``--firmware`` fixes the rate at the firmware's 250 Hz; an impossible rate still gets
    the nearest achievable rates first (checked before any build or simavr run)."""
    proc = _simulate(tmp_path, "--firmware", "--rate", "251")
    assert proc.returncode == 2, proc.stderr
    assert proc.stderr.count("\n") == 1 and "nearest achievable: 250 Hz" in proc.stderr


def test_the_app_virtual_tuktuk_passes_the_refusal_on():
    """The connect screen starts ``tuktuk simulate`` with extra arguments: a bad rate there
    is one InputError carrying simulate's line, not a hang until the start-up deadline."""
    try:
        simulator = Simulator.start(("--rate", "251"), timeout_s=60.0)
    except InputError as exc:
        message = str(exc)
    else:  # stop it, or a child streaming until Ctrl-C outlives the failed test
        simulator.stop()
        pytest.fail("the virtual tuk-tuk started at 251 Hz")
    assert "--rate 251 Hz" in message and "nearest achievable: 250 Hz" in message, message


@pytest.mark.parametrize("rate,div", [(125, 7), (4, 249)])
def test_an_achievable_rate_is_streamed_exactly_at_that_rate(tmp_path, rate, div):
    """125 Hz (SMPLRT_DIV=7) and the slowest, 4 Hz (249): 2 s of stream hold 2 × rate
    samples, 1e6/rate µs apart, and the config frames state the rate and its divider."""
    proc = _simulate(tmp_path, "--rate", str(rate), "--seed", "2")
    assert proc.returncode == 0, proc.stderr
    summary = json.loads(proc.stderr.strip().splitlines()[-1])
    assert summary["generated"] == summary["sent"] == 2 * rate
    configs, samples, texts = [], [], []
    for raw in (tmp_path / "stream.bin").read_bytes().split(b"\x00")[:-1]:
        frame = P.cobs_decode(raw)
        assert P.crc16_mcrf4xx(frame[:-2]) == int.from_bytes(frame[-2:], "little")
        if frame[0] == P.FRAME_CONFIG:
            configs.append(P.parse_config_payload(frame[:-2]))
        elif frame[0] == P.FRAME_SAMPLE:
            samples.append(int.from_bytes(frame[3:7], "little"))
        else:
            texts.append(frame[1:-2].decode(errors="replace"))
    assert len(samples) == 2 * rate
    assert np.all(np.diff(samples) == 1_000_000 // rate)
    assert configs and all(c.rate_hz == rate and c.smplrt_div == div for c in configs)
    assert any(f"rate {rate} Hz" in t for t in texts)


def test_a_whole_rate_written_with_a_decimal_point_is_that_rate(tmp_path):
    """``--rate 125.0`` is 125 Hz (it was refused as 'invalid int value'); ``125.5`` is not a
    rate the sensor makes and gets the usual one line."""
    proc = _simulate(tmp_path, "--rate", "125.0", "--seed", "2")
    assert proc.returncode == 0, proc.stderr
    assert json.loads(proc.stderr.strip().splitlines()[-1])["sent"] == 250
    bad = _simulate(tmp_path, "--rate", "125.5")
    assert bad.returncode == 2 and bad.stderr.count("\n") == 1, bad.stderr
    assert "--rate 125.5 Hz" in bad.stderr and "125 Hz (SMPLRT_DIV=7)" in bad.stderr, bad.stderr
