"""The firmware against sensors that behave like real parts, in simavr.

Each virtual MPU-6050 samples on its own clock (±1 % off the UNO's) and keeps its last sample
between updates; one can reset into sleep (a power glitch on its cable) or miss a few
transfers; one can have the MPU-6500 register map; each converts and saturates at its own
range. The old settings (SMPLRT_DIV = 3: the sensors sample at the UNO's 250 Hz) are built
beside the default to show what the fix changes.
"""

from __future__ import annotations

import numpy as np
import pytest

from tuktuk_tui.device import protocol as P

F_CPU = 16_000_000
RATE = 250
#: Seat 1 % fast, differential 1 % slow and started 0.37 ms later: the worst case of two
#: ±1 % oscillators against the UNO's.
CLOCKS = {0x68: 0.01, 0x69: (-0.01, 0.37)}


def _skew_ms(run, skip: int = 50) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Per sample: age of the seat's data, of the differential's (ms, read time minus the
    sensor's sample instant) and the seat-differential skew beyond the fixed read order
    (seat age minus differential age)."""
    n = min(len(run.log.clocks[0x68]), len(run.log.clocks[0x69]), len(run.block))
    ages = []
    for addr in (0x68, 0x69):
        read = run.log.latches[addr][:n, 1]
        sampled = run.log.clocks[addr][:n, 1]
        ages.append((read - sampled)[skip:] / F_CPU * 1e3)
    return ages[0], ages[1], ages[0] - ages[1]


@pytest.fixture(scope="module")
def old_settings_run(simulate, build_variant, firmware_dir, tmp_path_factory):
    elf = build_variant(firmware_dir, "tuktuk_smplrt3", "-DTT_SMPLRT_DIV=3")
    return simulate(tmp_path_factory.mktemp("old"), 4.0, elf=elf, clocks=CLOCKS)


@pytest.fixture(scope="module")
def clocked_run(simulate, tmp_path_factory):
    return simulate(tmp_path_factory.mktemp("clocked"), 4.0, clocks=CLOCKS)


def test_old_settings_beat_against_the_sensor_clocks(old_settings_run):
    """SMPLRT_DIV = 3: each sensor updates at ~250 Hz on its own clock. The slow one is read
    twice between updates (a duplicate), the fast one skips samples, and the skew wanders over
    ±4 ms: the failure the fix removes. The firmware still flags every duplicate."""
    run = old_settings_run
    assert run.log.summary["accel_rate_seat"] == 250.0
    k_seat, k_diff = run.log.clocks[0x68][:, 0], run.log.clocks[0x69][:, 0]
    assert (np.diff(k_diff) == 0).sum() >= 5  # 1 % of 250/s: ~2.5 per second
    assert (np.diff(k_seat) == 2).sum() >= 5  # the seat's skipped samples
    _, _, skew = _skew_ms(run)
    assert skew.max() - skew.min() > 6.0 and np.abs(skew).max() > 3.0
    flagged = (run.block.flags & P.FLAG_DUPLICATE) != 0
    repeats = run.log.summary["repeats_seat"] + run.log.summary["repeats_diff"]
    assert flagged.sum() == repeats > 0
    assert run.decoder.stats.duplicate_samples == flagged.sum()


def test_sampling_at_1_khz_keeps_the_skew_under_1_ms_and_no_duplicate(clocked_run):
    run = clocked_run
    block = run.block
    assert run.log.summary["accel_rate_seat"] == run.log.summary["accel_rate_diff"] == 1000.0
    age_seat, age_diff, skew = _skew_ms(run)
    # Data at most one sensor period old (1 ms, 1.0101 ms for the slow one).
    assert age_seat.max() < 1.0 and age_diff.max() < 1.0102
    assert np.abs(skew).max() < 1.0
    assert not np.any(block.flags & P.FLAG_DUPLICATE)
    assert run.log.summary["repeats_seat"] == run.log.summary["repeats_diff"] == 0
    assert run.decoder.stats.duplicate_samples == 0
    np.testing.assert_array_equal(block.seq, np.arange(len(block)))
    # The values are the feed at each sensor's own sampling instant.
    n = len(block)
    np.testing.assert_array_equal(block.counts[:, :3], run.feed[run.log.latches[0x68][:n, 0], :3])
    np.testing.assert_array_equal(block.counts[:, 3:], run.feed[run.log.latches[0x69][:n, 0], 3:])
    # The sensor frames say duplicates are detected (DATA_RDY on) and none were seen.
    for sensor in run.decoder.config.sensors:
        assert sensor.state & P.SENSOR_DATA_RDY and sensor.duplicates == 0


def test_a_sensor_reset_into_sleep_is_lost_within_100_ms_and_comes_back(simulate, tmp_path):
    """A brown-out on the differential's cable at 1.0 s: the part wakes up asleep
    (PWR_MGMT_1 = 0x40) and still acknowledges. No DATA_RDY for 5 reads: lost, re-initialised
    at once, and streaming again."""
    run = simulate(tmp_path, 2.5, clocks=CLOCKS, faults=("sleep:0x69:1.0",))
    block, log = run.block, run.log
    glitch = next(int(f.split()[2]) for f in log.faults if f.startswith("sleep 0x69"))
    offset = block.t[0] - log.latches[0x68][0, 1] / F_CPU  # micros vs simulated time
    t = block.t - offset
    t_glitch = glitch / F_CPU
    assert 1.0 <= t_glitch < 1.0 + 1.5 / RATE
    diff_ok = (block.flags & P.FLAG_DIFF_OK) != 0
    after = t > t_glitch
    # Not one new sample is passed off as fresh: flagged duplicate, then not OK.
    fresh_after = after & diff_ok & ((block.flags & P.FLAG_DUPLICATE) == 0)
    lost_at = t[after & ~diff_ok][0]
    assert lost_at - t_glitch < 0.1
    back_at = t[after & (t > lost_at) & diff_ok][0]
    assert not np.any(fresh_after & (t < back_at))
    assert back_at - t_glitch < 0.1  # one register per period: ~7 periods after the loss
    assert np.all(diff_ok[t > back_at + 0.01])
    assert np.all(block.flags[t > back_at + 0.01] & P.FLAG_DUPLICATE == 0)
    assert np.all(block.flags & P.FLAG_SEAT_OK)  # the seat never noticed
    again = [(reg, v) for a, reg, v, c in log.writes if a == 0x69 and c > glitch]
    assert again == [(0x6B, 0x01), (0x19, 0x00), (0x1A, 0x02), (0x1C, 0x08), (0x38, 0x01)]
    texts = " | ".join(block.texts)
    assert "diff 0x69 stopped sampling (reset?): re-init" in texts
    assert "diff 0x69 back: reconfigured" in texts
    diff = run.decoder.config.sensors[1]
    assert diff.lost == 1 and diff.state & P.SENSOR_OK


def test_a_short_glitch_costs_flagged_samples_not_a_lost_sensor(simulate, tmp_path):
    """Two missed transfers on a noisy cable: those samples are flagged, the sensor is not
    declared lost (that takes three in a row) and is not re-initialised."""
    run = simulate(tmp_path, 1.5, faults=("glitch:0x69:1.0:1.006",))
    block = run.block
    missing = (block.flags & P.FLAG_DIFF_OK) == 0
    assert 1 <= missing.sum() <= 2
    assert not any("not answering" in text for text in block.texts)
    assert [w for w in run.log.writes if w[0] == 0x69 and w[3] > F_CPU] == []
    assert run.decoder.config.sensors[1].lost == 0
    np.testing.assert_array_equal(block.seq, np.arange(len(block)))


def test_a_6500_family_clone_gets_its_filter_in_accel_config2(simulate, tmp_path):
    """WHO_AM_I 0x70: the accelerometer filter is A_DLPF_CFG in ACCEL_CONFIG2 (0x1D); left at
    its reset value it would pass 218 Hz at 250 Hz sampling. Written, read back, reported."""
    run = simulate(tmp_path, 1.0, parts={0x69: "6500"})
    diff_writes = [(reg, v) for a, reg, v, _ in run.log.writes if a == 0x69]
    assert (0x1D, 0x02) in diff_writes
    assert not any(a == 0x68 and reg == 0x1D for a, reg, _, _ in run.log.writes)
    assert run.log.summary["accel_bw_diff"] == 99.0  # RM-MPU-6500 4.7, A_DLPF_CFG = 2
    assert run.log.summary["accel_bw_seat"] == 94.0  # MPU-6050, DLPF_CFG = 2
    seat, diff = run.decoder.config.sensors
    assert (diff.whoami, diff.part, diff.accel_config2) == (0x70, P.PART_MPU6500, 0x02)
    assert diff.state & P.SENSOR_READBACK_OK
    assert (seat.part, seat.accel_config2) == (P.PART_MPU6050, 0)
    assert "diff 0x69 WHO_AM_I 0x70: 6500 map, filter 0x1D" in run.block.texts
    manifest = run.decoder.config.as_dict()["sensors"]["diff"]
    assert manifest["part"] == "MPU-6500 family"
    assert manifest["registers_read_back"]["accel_config2"] == "0x02"


def test_each_sensor_has_its_own_range_and_clipped_samples_are_flagged(
        simulate, build_variant, firmware_dir, tmp_path):
    """Seat ±4 g, differential ±16 g: a 10 g pothole on the differential is measured, the same
    on the seat clips at 4 g and is flagged; the decoder scales each by its own range."""
    elf = build_variant(firmware_dir, "tuktuk_diff16", "-DTT_RANGE_DIFF_G=16")
    n = 400
    g = np.zeros((n, 6))
    g[:, 2] = g[:, 5] = 1.0
    bump = (np.arange(n) % 50) == 25
    g[bump, 2] = g[bump, 5] = 10.0
    feed = np.rint(g * 2048).astype(np.int16)  # counts at ±16 g
    run = simulate(tmp_path, 1.2, elf=elf, feed=feed, feed_range=16)
    block, cfg = run.block, run.decoder.config
    assert [(a, v) for a, reg, v, _ in run.log.writes if reg == 0x1C] == [
        (0x68, 0x08), (0x69, 0x18)]
    assert (cfg.range_g, cfg.range_diff_g) == (4, 16)
    assert cfg.as_dict()["range_diff_g"] == 16 and cfg.as_dict()["range_seat_g"] == 4
    assert block.texts[0] == "tuktuk fw 1.1.0 250 Hz seat 4 g diff 16 g dlpf 2"
    rows = run.log.latches[0x68][: len(block), 0]
    hit = bump[rows]
    assert hit.sum() >= 5
    np.testing.assert_allclose(block.diff[hit, 2], 10.0 * P.G0, rtol=1e-3)
    np.testing.assert_allclose(block.seat[hit, 2], 32767 / 8192 * P.G0, rtol=1e-9)
    np.testing.assert_allclose(block.diff[~hit, 2], P.G0, rtol=1e-3)
    saturated = (block.flags & P.FLAG_SATURATED) != 0
    np.testing.assert_array_equal(saturated, hit)
    assert run.decoder.stats.saturated_samples == hit.sum()


def test_the_watchdog_restarts_a_hung_firmware(simavr, simulate, symbol, tmp_path):
    """A hang: the Wire timeout switched off (poked to 0 at 1.0 s) and the bus stuck at 1.2 s,
    so the TWI wait loop never ends. The 250 ms watchdog resets the UNO: the line is silent
    for ~0.25 s, then the firmware boots again and streams (a restart for the decoder)."""
    timeout_us = symbol(simavr.elf, "twi_timeout_us")
    run = simulate(tmp_path, 2.5, faults=("stuck:1.2:1.3",),
                   extra=["--poke", f"{timeout_us:x}:4:0@1.0"])
    assert int(run.log.summary["wdtcsr"]) == 0x0C  # WDE, WDP2: 250 ms, on again after boot
    times = run.frame_cycles / F_CPU
    silence = np.diff(times)
    longest = int(np.argmax(silence))
    assert 1.19 < times[longest] < 1.21  # the last frame before the hang
    assert 0.25 <= silence[longest] < 0.30
    ident = "tuktuk fw 1.1.0 250 Hz seat 4 g diff 4 g dlpf 2"
    assert run.block.texts.count(ident) == 2  # boot, the reboot (no periodic one in between)
    assert run.decoder.stats.restarts == 1 and run.decoder.stats.crc_errors == 0
    for addr in (0x68, 0x69):  # configured at boot and again after the reset
        assert len([w for w in run.log.writes if w[0] == addr]) == 10
    after = times[-1] - times[longest + 1]
    assert after > 0.9 and len(run.block) > (1.2 + 0.9) * RATE


@pytest.mark.parametrize("options, words", [
    ({"clocks": {0x70: 0.01}}, "bad sensor clock 0x70"),
    ({"clocks": {0x69: 0.6}}, "offset a fraction within ±0.5"),
    ({"parts": {0x69: "9250"}}, "only '6500'"),
    ({"faults": ("sleep:0x69",)}, "sleep:0x69:1.5 (address, time)"),
])
def test_bad_sensor_options_are_one_clear_error(options, words):
    from tuktuk_tui.errors import InputError
    from tuktuk_tui.sim.firmware import FirmwareSim

    with pytest.raises(InputError) as err:
        FirmwareSim(seconds=1.0, realtime=False, pty=False, **options)
    assert words in str(err.value) and "\n" not in str(err.value)
