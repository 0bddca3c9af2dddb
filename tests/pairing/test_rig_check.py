"""``tuktuk check``: the rig check's rules on arrays, then end to end over the virtual tuk-tuk
(``tuktuk simulate`` on a real pty, with faults) and over the real firmware in simavr."""

from __future__ import annotations

import json
import os

import numpy as np
import pytest

from analysis.rig_check import G0, RigSamples, check_rig, datasheet_noise_g
from tuktuk_tui.cli import main

from tests.support.simulators import simulators_at_rest

N = 1250  # 5 s at 250 Hz


def _rest(z_g=1.0, noise_g=0.0039, tilt_deg=0.0, seed=0):
    rng = np.random.default_rng(seed)
    tilt = np.radians(tilt_deg)
    mean = np.array([np.sin(tilt) * abs(z_g), 0.0, np.cos(tilt) * z_g]) * G0
    return mean + rng.normal(0, noise_g * G0, (N, 3))


def _samples(seat=None, diff=None, **kw):
    t = np.arange(N) / 250
    base = dict(t=t, seat=_rest() if seat is None else seat,
                diff=_rest(seed=1) if diff is None else diff, seq_span=N, host_s=(0.0, t[-1]),
                arrival_s=t + 0.02, rate_hz=250, expected_rate_hz=250, dlpf_cfg=2,
                whoami_seat=0x68, whoami_diff=0x68)
    base.update(kw)
    return RigSamples(**base)


def _levels(check):
    return {(f.sensor, f.item): f.level for f in check.findings}


def test_healthy_rig_is_go():
    check = check_rig(_samples())
    assert check.go and check.verdict().startswith("GO: rig ready (1250 samples")
    assert set(_levels(check).values()) == {"ok"}
    assert check.figures["seat"]["datasheet_mg"] == pytest.approx(3.878, abs=1e-3)


def test_datasheet_noise_is_density_over_the_dlpf_bandwidth():
    assert datasheet_noise_g(2) == pytest.approx(400e-6 * np.sqrt(94))
    assert datasheet_noise_g(6) == pytest.approx(400e-6 * np.sqrt(5))


@pytest.mark.parametrize("kw, key, level, words", [
    (dict(seat=_rest(z_g=-1.0)), ("seat", "gravity"), "no-go", "upside down"),
    (dict(diff=_rest(tilt_deg=9)), ("diff", "gravity"), "warning", "tilted 9.0°"),
    (dict(diff=_rest(tilt_deg=25)), ("diff", "gravity"), "no-go", "tilted 25°"),
    (dict(seat=_rest(z_g=0.5)), ("seat", "gravity"), "no-go", "not 1 g"),
    (dict(seat=_rest(noise_g=0.05)), ("seat", "noise"), "no-go", "vs datasheet 3.88 mg (1"),
    (dict(seat=_rest(noise_g=0.0)), ("seat", "noise"), "no-go", "0.0x"),
    (dict(whoami_diff=0x98), ("diff", "who_am_i"), "warning", "0x98"),
    (dict(rate_hz=100, expected_rate_hz=250), ("device", "rate"), "no-go", "expects 250 Hz"),
    (dict(t=np.arange(N) / 240), ("device", "rate"), "no-go", "240.0 Hz by the device clock"),
    (dict(seq_span=N + 30), ("link", "loss"), "no-go", "30 of 1280 frames lost"),
    (dict(seq_span=N + 5), ("link", "loss"), "warning", "(0.40%)"),
    (dict(link_drops=1), ("link", "loss"), "no-go", "dropped 1 time"),
    (dict(crc_errors=20), ("link", "loss"), "no-go", "20 CRC errors"),
    (dict(sensor_missing=(0, 400)), ("diff", "answers"), "no-go", "did not answer"),
])
def test_each_fault_has_its_finding_and_fix(kw, key, level, words):
    check = check_rig(_samples(**kw))
    found = next(f for f in check.findings if (f.sensor, f.item) == key and f.level == level)
    assert words in found.value
    assert found.fix  # every problem says what to do
    assert check.go == (level != "no-go")
    if level == "no-go":
        assert check.verdict().startswith("NO-GO") and f"{key[0]} {key[1]}" in check.verdict()


def test_a_window_shorter_than_asked_is_a_warning():
    check = check_rig(_samples(requested_s=10.0))
    window = next(f for f in check.findings if f.item == "window")
    assert window.level == "warning" and "only 5.0 s of the 10 s" in window.value
    assert check_rig(_samples(requested_s=5.0)).figures and not any(
        f.item == "window" for f in check_rig(_samples(requested_s=5.0)).findings)


def test_a_clone_alone_is_a_warning_not_a_no_go():
    check = check_rig(_samples(whoami_seat=0x98, whoami_diff=0x70))
    assert check.go and "2 warning(s)" in check.verdict()


def test_no_config_frame_is_a_no_go():
    check = check_rig(_samples(rate_hz=None, whoami_seat=None, whoami_diff=None, dlpf_cfg=None))
    assert not check.go
    assert _levels(check)[("seat", "who_am_i")] == "no-go"


# -- end to end: tuktuk simulate on a pty ---------------------------------------------------------
@pytest.fixture
def simulate(tmp_path):
    with simulators_at_rest(tmp_path, duration_s=30, prefix="ttySIM") as start:
        yield start


@pytest.mark.slow
@pytest.mark.parametrize("faults, rc, words", [
    ((), 0, ["GO: rig ready", "seat gravity ok", "link loss ok: 0 of"]),
    (("--sensor-fault", "seat:upside-down"), 1,
     ["NO-GO: 1 problem(s): seat gravity", "mounted upside down", "fix: turn the sensor"]),
    (("--sensor-fault", "diff:clone"), 0,
     ["GO: rig ready", "1 warning(s)", "diff who_am_i warning: 0x98"]),
    (("--rate", "100"), 1, ["NO-GO", "streams 100 Hz, the test plan expects 250 Hz"]),
    (("--dropout", "0.05/0.5"), 1, ["NO-GO", "link loss", "frames lost", "fix: bring the laptop"]),
])
def test_check_over_the_virtual_tuktuk(simulate, capsys, faults, rc, words):
    port = simulate(*faults)
    assert main(["check", "--port", port, "--seconds", "3"]) == rc
    out = capsys.readouterr().out
    first = out.splitlines()[0]
    assert first.startswith("GO" if rc == 0 else "NO-GO")
    for word in words:
        assert word in out, out


@pytest.mark.slow
def test_verdict_is_stored_in_the_session_manifest(simulate, tmp_path, capsys):
    from tuktuk_tui.recording.session import Session

    session = Session.create(tmp_path / "rec", "day1")
    session.close()
    port = simulate("--sensor-fault", "diff:upside-down")
    assert main(["check", "--port", port, "--seconds", "3", "--session", str(session.path)]) == 1
    stored = json.loads((session.path / "manifest.json").read_text())["rig_check"]
    assert stored["go"] is False
    assert stored["verdict"] == capsys.readouterr().out.splitlines()[0]
    gravity = next(f for f in stored["findings"] if f["sensor"] == "diff" and
                   f["item"] == "gravity")
    assert gravity["level"] == "no-go"
    assert stored["figures"]["diff"]["mean_g"][2] < -0.9


def test_bad_input_is_one_line(tmp_path, capsys):
    assert main(["check", "--port", str(tmp_path / "none"), "--seconds", "2"]) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and "cannot open" in err
    assert main(["check", "--port", "loop://", "--session", str(tmp_path)]) == 2
    assert "not a session folder" in capsys.readouterr().err


def test_sensor_fault_spec_is_checked(capsys):
    assert main(["simulate", "--sensor-fault", "seat:sideways", "--duration", "1"]) == 2
    assert "seat:upside-down" in capsys.readouterr().err


# -- end to end: the real firmware in simavr ------------------------------------------------------
@pytest.mark.firmware
@pytest.mark.slow
@pytest.mark.parametrize("fault", ["none", "clone", "upside-down"])
def test_check_over_the_firmware_in_simavr(fault, capsys):
    if not (os.path.exists("/usr/include/simavr/sim_avr.h") and os.path.exists("/usr/bin/avr-gcc")):
        if os.environ.get("CI", "").lower() in {"1", "true", "yes"}:
            pytest.fail("simavr / gcc-avr missing")
        pytest.skip("simavr / gcc-avr missing")
    from tuktuk_tui.sim.firmware import FIRMWARE_RANGE_G, FIRMWARE_RATE_HZ, FirmwareSim
    from tuktuk_tui.sim.virtual import raw_counts

    counts, _ = raw_counts(FIRMWARE_RATE_HZ * 20, speed_kmh=0.0, rate_hz=FIRMWARE_RATE_HZ,
                           range_g=FIRMWARE_RANGE_G, seed=7)
    if fault == "upside-down":
        counts[:, 1:3] = -counts[:, 1:3]  # the seat sensor turned over about x
    whoami = {0x69: 0x98} if fault == "clone" else None
    with FirmwareSim(feed=counts, whoami=whoami, seconds=20.0) as sim:
        rc = main(["check", "--port", sim.pty_path, "--seconds", "3"])
    out = capsys.readouterr().out
    if fault == "none":
        assert rc == 0 and out.startswith("GO"), out
    elif fault == "clone":
        assert rc == 0 and "diff who_am_i warning: 0x98" in out, out
    else:
        assert rc == 1 and "seat gravity no-go" in out and "upside down" in out, out
