"""The exact UNO firmware in simavr with two virtual MPU-6050s.

Each scenario runs the harness once (a few simulated seconds, faster than real time) on the
same ``tuktuk.elf`` that build.sh makes for the board, feeding known accelerations, and the
tests check the firmware's bytes with the app's own decoder.
"""

from __future__ import annotations

import time

import numpy as np
import pytest
import serial

from tuktuk_tui.device import protocol as P
from tuktuk_tui.device.decoder import FrameDecoder, SampleBlock
from tuktuk_tui.sim.firmware import FirmwareSim, SimLog

F_CPU = 16_000_000
RATE = 250
RANGE_G = 4
LSB_PER_G = 32768 / RANGE_G


@pytest.fixture(scope="module")
def clean_run(simulate, tmp_path_factory):
    return simulate(tmp_path_factory.mktemp("clean"), seconds=3.0)


FAULTS = ("oflow:0x68:0.3:0.5", "nack:0x69:0.6:1.2", "stuck:2.5:3.3")


@pytest.fixture(scope="module")
def fault_run(simulate, tmp_path_factory):
    return simulate(tmp_path_factory.mktemp("faults"), seconds=4.5, faults=FAULTS,
                     whoami={0x69: 0x98})


def _writes(log: SimLog, addr: int) -> list[tuple[int, int]]:
    return [(reg, value) for a, reg, value, _ in log.writes if a == addr]


# ---- boot and configuration ------------------------------------------------------------------

def test_boots_and_configures_both_sensors(clean_run):
    # Wake, 1 kHz sampling, 94 Hz filter, ±4 g, DATA_RDY on.
    expected = [(0x6B, 0x01), (0x19, 0x00), (0x1A, 0x02), (0x1C, 0x08), (0x38, 0x01)]
    for addr in (0x68, 0x69):
        assert _writes(clean_run.log, addr) == expected
        first_write = min(c for a, _, _, c in clean_run.log.writes if a == addr)
        # Data are read only after the sensor was woken and configured.
        assert clean_run.log.latches[addr][0, 1] > first_write
    cfg = clean_run.decoder.config
    assert cfg is not None
    assert (cfg.rate_hz, cfg.range_g, cfg.dlpf_cfg, cfg.smplrt_div) == (250, 4, 2, 0)
    assert (cfg.whoami_seat, cfg.whoami_diff, cfg.protocol_version) == (0x68, 0x68, 1)
    assert cfg.firmware == "1.1.0"
    # What each sensor's registers read back after they were written.
    for sensor in cfg.sensors:
        assert (sensor.whoami, sensor.part, sensor.range_g) == (0x68, P.PART_MPU6050, 4)
        assert sensor.state == P.SENSOR_OK | P.SENSOR_READBACK_OK | P.SENSOR_DATA_RDY
        assert (sensor.pwr_mgmt_1, sensor.smplrt_div, sensor.config, sensor.accel_config,
                sensor.int_enable, sensor.i2c_khz_10) == (0x01, 0, 2, 0x08, 0x01, 10)
    texts = clean_run.block.texts
    assert texts[0] == "tuktuk fw 1.1.0 250 Hz seat 4 g diff 4 g dlpf 2"
    assert "seat 0x68 configured" in texts and "diff 0x69 configured" in texts


def test_decoder_accepts_every_frame(clean_run):
    delimiters = clean_run.uart.count(0)
    stats = clean_run.decoder.stats
    # One leading 0x00 at boot (an empty segment), then frames only.
    assert (stats.frames + stats.config_frames + stats.text_frames + stats.sensor_frames
            == delimiters - 1)
    assert stats.crc_errors == stats.length_errors == stats.resyncs == 0
    assert stats.bytes_discarded == stats.lost_frames == stats.unknown_type == 0
    # Config frames (each after the two sensor frames) at start and every 2 s: t = 0 and 2 s;
    # the identification text with each, for a host that connects late.
    assert stats.config_frames == 2 and stats.sensor_frames == 4
    ident = "tuktuk fw 1.1.0 250 Hz seat 4 g diff 4 g dlpf 2"
    assert clean_run.block.texts.count(ident) == 2
    assert clean_run.decoder.stats.tx_dropped_total == 0


def test_streams_at_the_configured_rate_within_1_percent_of_simulated_time(clean_run):
    block, log = clean_run.block, clean_run.log
    n = len(block)
    assert abs(n - 3.0 * RATE) < 20  # 3 s minus the 55 ms boot
    np.testing.assert_array_equal(block.seq, np.arange(n))  # no sample lost or dropped
    # The harness's clock: the cycle at which the seat sensor was read for each sample.
    read_s = log.latches[0x68][:n, 1] / F_CPU
    rate_sim = (n - 1) / (read_s[-1] - read_s[0])
    assert abs(rate_sim / RATE - 1) < 0.01
    # The firmware's clock (micros in the frames) against simulated time.
    rate_fw = (n - 1) / (block.t[-1] - block.t[0])
    assert abs(rate_fw / RATE - 1) < 0.01
    slope = np.polyfit(read_s, block.t, 1)[0]
    assert abs(slope - 1) < 0.01
    # Fixed clock: every period 4 ms, jitter only from interrupts (< 20 us).
    assert np.max(np.abs(np.diff(block.t) - 1 / RATE)) < 20e-6
    # Sample frames leave the UART at the sample rate as well (harness cycle of each delimiter).
    kinds = np.array([P.cobs_decode(seg)[0] if seg else 0
                      for seg in clean_run.uart.split(b"\x00")[:-1]])
    sample_frames = clean_run.frame_cycles[kinds == P.FRAME_SAMPLE][-n // 2:]
    rate_line = (len(sample_frames) - 1) * F_CPU / (sample_frames[-1] - sample_frames[0])
    assert abs(rate_line / RATE - 1) < 0.01


def test_decoded_accelerations_equal_the_injected_ones_after_quantisation(clean_run):
    block, n = clean_run.block, len(clean_run.block)
    # Sample k holds the k-th read of each sensor = feed row k.
    np.testing.assert_array_equal(clean_run.log.latches[0x68][:n, 0], np.arange(n))
    np.testing.assert_array_equal(block.counts, clean_run.feed[:n])
    expected = clean_run.feed[:n].astype(np.float64) / LSB_PER_G * P.G0
    np.testing.assert_allclose(np.hstack([block.seat, block.diff]), expected, rtol=0, atol=1e-9)
    # Against the unquantised input: within half an LSB, except where the sensor clips.
    injected = clean_run.accel[:n]
    full_scale = 32767 / LSB_PER_G * P.G0
    inside = np.abs(injected) < full_scale
    decoded = np.hstack([block.seat, block.diff])
    half_lsb = 0.5 / LSB_PER_G * P.G0
    assert np.all(np.abs(decoded - injected)[inside] <= half_lsb + 1e-9)
    assert (~inside).sum() > 0 and np.all(np.abs(decoded[~inside]) >= full_scale - 1e-9)
    # Every sample fresh (no duplicate flag); the clipped ones, and only those, flagged.
    clipped = ((block.counts == 32767) | (block.counts == -32768)).any(axis=1)
    assert clipped.sum() > 0
    np.testing.assert_array_equal(block.flags, np.where(clipped, 3 | P.FLAG_SATURATED, 3))
    assert clean_run.log.summary["scl_falls"] == 0


# ---- faults --------------------------------------------------------------------------------

def _window(block: SampleBlock, t0: float, t1: float) -> np.ndarray:
    """Samples whose reads happened inside [t0, t1) of simulated time (micros offset removed)."""
    return (block.t >= t0) & (block.t < t1)


def test_firmware_keeps_running_through_every_fault(fault_run):
    block = fault_run.block
    n = len(block)
    np.testing.assert_array_equal(block.seq, np.arange(n))  # the clock never stopped
    assert abs(n - 4.5 * RATE) < 20
    # The longest sample period stays well below two periods, even with the bus stuck.
    assert np.max(np.diff(block.t)) < 1.5 / RATE
    stats = fault_run.decoder.stats
    assert stats.crc_errors == stats.length_errors == stats.bytes_discarded == 0
    assert stats.lost_frames == 0 and stats.tx_dropped_total == 0


def test_a_nacking_sensor_is_flagged_and_reconfigured_when_it_returns(fault_run):
    block, log = fault_run.block, fault_run.log
    offset = block.t[0] - fault_run.log.latches[0x68][0, 1] / F_CPU  # micros vs sim time
    t = block.t - offset
    during = (t > 0.61) & (t < 1.19)
    assert during.sum() > 140
    assert np.all(block.flags[during] & P.FLAG_DIFF_OK == 0)
    assert np.all(block.flags[during] & P.FLAG_SEAT_OK != 0)
    assert np.all(block.counts[during, 3:] == 0)
    # Retries once a second: back within 1.1 s after the sensor answers again.
    back = (t > 1.2 + 1.05) & (t < 2.5)
    assert back.sum() > 0 and np.all(block.flags[back] & P.FLAG_DIFF_OK != 0)
    assert "nack 0x69 on" in " ".join(log.faults)
    # The sensor came back asleep (power-on state): only the firmware's re-init makes its
    # data flow again, and they are the feed's rows again, in order.
    ok_after = np.flatnonzero((t > 1.2) & (block.flags & P.FLAG_DIFF_OK != 0) & (t < 2.5))
    rows = block.counts[ok_after, 3:]
    k0 = int(np.flatnonzero((fault_run.feed[:, 3:] == rows[0]).all(axis=1))[0])
    np.testing.assert_array_equal(rows, fault_run.feed[k0 : k0 + len(rows), 3:])
    # Reconfigured as at boot: the same five writes again after the fault.
    nack_end = 1.2 * F_CPU
    again = [(reg, v) for a, reg, v, c in log.writes if a == 0x69 and nack_end < c < 2.5 * F_CPU]
    assert again == [(0x6B, 0x01), (0x19, 0x00), (0x1A, 0x02), (0x1C, 0x08), (0x38, 0x01)]
    texts = " | ".join(block.texts)
    assert "diff 0x69 not answering" in texts and "diff 0x69 back: reconfigured" in texts


def test_a_stuck_bus_is_flagged_and_the_firmware_recovers(fault_run):
    block = fault_run.block
    offset = block.t[0] - fault_run.log.latches[0x68][0, 1] / F_CPU
    t = block.t - offset
    during = (t > 2.51) & (t < 3.29)
    assert np.all(block.flags[during] & (P.FLAG_SEAT_OK | P.FLAG_DIFF_OK) == 0)
    # The timeout is flagged on the frame that hit it (or the next one sent).
    first = np.flatnonzero(t >= 2.5 - 1 / RATE)[0]
    assert np.any(block.flags[first : first + 3] & P.FLAG_I2C_TIMEOUT)
    assert "i2c timeout (bus stuck?): bus cleared" in block.texts
    after = (t > 3.3 + 1.05) & (t < 4.5)
    assert after.sum() > 0
    assert np.all(block.flags[after] & (P.FLAG_SEAT_OK | P.FLAG_DIFF_OK) == 3)
    assert fault_run.log.summary["stuck_twcr_writes"] > 0
    # Each timeout is followed at once by a bus clear that finds SDA held low and clocks SCL
    # 9 times: 3 failed samples (one timeout each, the other sensor skipped), then one retry
    # per sensor inside the fault.
    falls = int(fault_run.log.summary["scl_falls"])
    assert falls % 9 == 0 and 3 * 9 <= falls <= 6 * 9, falls
    first_fall = min(int(line.split()[1]) for line in fault_run.log_text.splitlines()
                     if line.startswith("scl_fall"))
    assert 2.5 * F_CPU < first_fall < (2.5 + 1.5 / RATE) * F_CPU  # right after the timeout


def test_fifo_overflow_and_clone_whoami_are_reported(fault_run):
    block = fault_run.block
    offset = block.t[0] - fault_run.log.latches[0x68][0, 1] / F_CPU
    t = block.t - offset
    oflow = (t > 0.31) & (t < 0.49)
    assert np.all(block.flags[oflow] & P.FLAG_SEAT_FIFO_OVERFLOW)
    assert not np.any(block.flags[~((t > 0.29) & (t < 0.51))] & P.FLAG_SEAT_FIFO_OVERFLOW)
    assert not np.any(block.flags & P.FLAG_DIFF_FIFO_OVERFLOW)
    # A clone's WHO_AM_I: warned once, announced in the config frame, and still used.
    assert fault_run.decoder.config.whoami_diff == 0x98
    assert block.texts.count("diff 0x69 WHO_AM_I 0x98: clone? continuing") == 1
    assert np.all(block.flags[t < 0.6] & P.FLAG_DIFF_OK)


# ---- the pty, as the app opens the HC-05 --------------------------------------------------------

def test_uart_on_a_pty_reads_like_the_hc05(simavr, tmp_path):
    """pyserial opens the harness's pty like /dev/rfcomm0 and receives intact frames that are
    exactly the firmware's bytes (a contiguous part of the UART stream)."""
    uart = tmp_path / "uart.bin"
    rng = np.random.default_rng(5)
    feed = P.ms2_to_counts(rng.normal(0.0, 2.0, size=(800, 6)) + [0, 0, P.G0, 0, 0, P.G0],
                           RANGE_G)
    # Real time, as the HC-05 delivers it (and a slow reader cannot fall behind the harness).
    sim = FirmwareSim(seconds=2.0, realtime=True, pty=True, feed=feed, uart_out=uart)
    received = bytearray()
    with sim:
        assert sim.pty_path and sim.pty_path.startswith("/dev/")
        port = serial.serial_for_url(sim.pty_path, baudrate=115200, timeout=0.1)
        deadline = time.monotonic() + 30
        try:
            while time.monotonic() < deadline:
                received += port.read(4096)
        except serial.SerialException:
            # The harness ended (its 2 s) and closed the pty: like an HC-05 link lost.
            assert sim.process.wait(timeout=10) == 0
        finally:
            port.close()
        assert sim.wait(timeout=30) == 0
    dec = FrameDecoder()
    block = dec.feed(bytes(received))
    assert len(block) > 150  # of ~490: the port may open late on a busy machine
    assert dec.stats.crc_errors == dec.stats.length_errors == 0
    assert np.all(np.diff(block.seq) == 1)
    start = received.index(0) + 1
    assert bytes(received[start:]) in uart.read_bytes()


# ---- the launcher: the virtual tuk-tuk's sensor model as the feed, real time -------------------

def test_launcher_feeds_the_virtual_tuktuk_model_in_real_time(simavr, tmp_path):
    """``FirmwareSim`` with its default feed (the virtual tuk-tuk) paced to the wall clock: the
    firmware's frames carry exactly the model's counts, at 250 frames per wall second."""
    from tuktuk_tui.sim.virtual import VirtualTukTuk

    uart = tmp_path / "uart.bin"
    sim = FirmwareSim(seconds=1.5, realtime=True, pty=False, uart_out=uart, seed=11,
                      speed_kmh=40.0)
    t0 = time.monotonic()
    with sim:
        assert sim.wait(timeout=60) == 0
    wall = time.monotonic() - t0
    assert wall >= 1.45  # paced: simavr alone runs this about 3x faster than real time
    block = FrameDecoder().feed(uart.read_bytes())
    assert abs(len(block) - 1.45 * RATE) < 15
    model = VirtualTukTuk(40.0, "C", 11, RATE, RANGE_G)
    expected = np.vstack([model.counts(250)[0] for _ in range(2)])
    np.testing.assert_array_equal(block.counts, expected[: len(block)])
    # The differential (unsprung) sees the wheel hop: more vibration than the seat.
    assert block.diff[:, 2].std() > block.seat[:, 2].std()


def test_module_entry_prints_the_pty_and_rejects_a_bad_fault(simavr, repo_dir):
    import subprocess
    import sys

    ok = subprocess.run(
        [sys.executable, "-m", "tuktuk_tui.sim.firmware", "--duration", "0.5",
         "--fault", "nack:0x69:0.2:inf"],
        capture_output=True, text=True, timeout=60, cwd=repo_dir,
    )
    assert ok.returncode == 0, ok.stderr
    # As 'tuktuk simulate': the first line on stdout is the port to open.
    assert ok.stdout.splitlines()[0].startswith("/dev/pts/")
    assert "tuktuk.elf in simavr" in ok.stderr
    bad = subprocess.run(
        [sys.executable, "-m", "tuktuk_tui.sim.firmware", "--fault", "nack:0x70:1:2"],
        capture_output=True, text=True, timeout=60, cwd=repo_dir,
    )
    assert bad.returncode == 2
    assert bad.stderr.count("\n") == 1 and "bad firmware fault 'nack:0x70:1:2'" in bad.stderr


def test_the_sample_clock_is_set_by_one_define(simulate, build_variant, firmware_dir, tmp_path):
    """Rebuilt with -DTT_RATE_HZ=100 (and ±8 g): the sensors still sample at 1 kHz
    (SMPLRT_DIV 0), ACCEL_CONFIG 0x10, 100 frames/s."""
    elf = build_variant(firmware_dir, "tuktuk_test_100", "-DTT_RATE_HZ=100 -DTT_RANGE_G=8")
    run = simulate(tmp_path, 1.5, elf=elf)
    assert _writes(run.log, 0x68) == [(0x6B, 0x01), (0x19, 0), (0x1A, 0x02), (0x1C, 0x10),
                                      (0x38, 0x01)]
    cfg = run.decoder.config
    assert (cfg.rate_hz, cfg.smplrt_div, cfg.range_g, cfg.range_diff_g) == (100, 0, 8, 8)
    assert np.allclose(np.diff(run.block.t), 0.01, atol=20e-6)
    np.testing.assert_allclose(run.block.seat, run.feed[: len(run.block), :3] / 4096 * P.G0,
                               atol=1e-9)


def test_module_entry_out_writes_the_firmware_bytes(simavr, repo_dir, tmp_path):
    import subprocess
    import sys

    out = tmp_path / "fw.bin"
    proc = subprocess.run(
        [sys.executable, "-m", "tuktuk_tui.sim.firmware", "--duration", "1.0", "--out", str(out),
         "--fault", "nack:0x68:0.5:inf"],
        capture_output=True, text=True, timeout=60, cwd=repo_dir,
    )
    assert proc.returncode == 0, proc.stderr
    assert proc.stdout == ""
    dec = FrameDecoder()
    block = dec.feed(out.read_bytes())
    assert abs(len(block) - 0.95 * RATE) < 10 and dec.stats.crc_errors == 0
    late = block.t > block.t[0] + 0.5
    assert np.all(block.flags[late] & P.FLAG_SEAT_OK == 0)
    assert np.all(block.flags & P.FLAG_DIFF_OK)


def test_tuktuk_record_records_the_firmware_like_an_hc05(simavr, repo_dir, tmp_path):
    """End to end through the CLI: 'tuktuk simulate --firmware' on a pty, 'tuktuk record'
    on that pty into a session folder, as with the real HC-05."""
    import json
    import subprocess
    import sys

    tuktuk = [sys.executable, "-m", "tuktuk_tui"]
    sim = subprocess.Popen(tuktuk + ["simulate", "--firmware", "--duration", "14"],
                           stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                           cwd=repo_dir)
    try:
        port = sim.stdout.readline().strip()
        assert port.startswith("/dev/pts/"), sim.stderr.read()
        rec = subprocess.run(
            # 6 s: even at half real time (a busy machine) past the config frame at 2 s.
            tuktuk + ["record", "--port", port, "--duration", "6", "--root", str(tmp_path),
                      "--session", "fw", "--json"],
            capture_output=True, text=True, timeout=60, cwd=repo_dir,
        )
        assert rec.returncode == 0, rec.stderr
    finally:
        sim.terminate()
        sim.wait(timeout=30)
        sim.stdout.close()
        sim.stderr.close()
    (folder,) = [p for p in tmp_path.iterdir() if p.is_dir()]
    manifest = json.loads((folder / "manifest.json").read_text())
    text = json.dumps(manifest)
    assert "250" in text and "1.1.0" in text  # the firmware's config frame reached the manifest
    rows = (folder / "samples.csv").read_text().splitlines()
    assert rows[0].startswith("seq,t_s,seat_x")
    assert len(rows) - 1 > 1.5 * RATE
    dec = FrameDecoder()
    dec.feed((folder / "raw.bin").read_bytes())
    assert dec.stats.crc_errors == 0 and dec.stats.lost_frames == 0


def test_simulate_firmware_rejects_options_that_the_firmware_fixes(repo_dir):
    """Bad combinations are one line on stderr and exit 2, before anything is built or run."""
    import subprocess
    import sys

    for extra, words in ((["--rate", "100"], "rate and range are the firmware's"),
                         (["--corrupt", "1e-3"], "--corrupt is not available with --firmware"),
                         (["--firmware-fault", "stuck:1"], "bad firmware fault 'stuck:1'")):
        proc = subprocess.run(
            [sys.executable, "-m", "tuktuk_tui", "simulate", "--firmware", "--duration", "1",
             *extra], capture_output=True, text=True, timeout=60, cwd=repo_dir,
        )
        assert proc.returncode == 2, proc.stderr
        assert proc.stderr.count("\n") == 1 and words in proc.stderr


def test_no_sensor_at_all_still_streams_flagged_frames(simulate, tmp_path):
    """Both sensors missing from power-up: the clock runs, every frame says so."""
    run = simulate(tmp_path, 1.3, faults=("nack:0x68:0:inf", "nack:0x69:0:inf"))
    block = run.block
    assert abs(len(block) - 1.25 * RATE) < 10
    np.testing.assert_array_equal(block.seq, np.arange(len(block)))
    assert np.all(block.flags == 0) and np.all(block.counts == 0)
    assert (run.decoder.config.whoami_seat, run.decoder.config.whoami_diff) == (0, 0)
    assert "seat 0x68 not answering: retry 1/s" in block.texts
    assert "diff 0x69 not answering: retry 1/s" in block.texts
    assert run.log.writes == ()  # nothing was configured
    assert run.log.summary["nacks_seat"] >= 2  # boot and the retry after 1 s


def test_a_full_tx_buffer_drops_and_flags_frames_without_blocking_the_clock(
        simulate, build_variant, firmware_dir, tmp_path):
    """At 500 Hz the line (446 frames/s in simavr) cannot carry every frame: the firmware
    drops the ones that do not fit, flags the next frame sent, counts them in the config
    frame, and its sample clock stays exactly 2 ms."""
    # Two bursts per 2 ms need the 400 kHz bus (build.sh refuses 500 Hz at 100 kHz).
    elf = build_variant(firmware_dir, "tuktuk_test_500", "-DTT_RATE_HZ=500 -DTT_I2C_HZ=400000L")
    run = simulate(tmp_path, 2.5, elf=elf)
    block, dec = run.block, run.decoder
    gaps = np.diff(block.seq)
    assert gaps.min() >= 1 and (gaps > 1).sum() > 20
    # The clock never waited for the UART: time between received frames = missing periods.
    np.testing.assert_allclose(np.diff(block.t), gaps * 0.002, atol=20e-6)
    after_gap = np.r_[False, gaps > 1]
    dropped_flag = (block.flags & P.FLAG_TX_DROPPED) != 0
    np.testing.assert_array_equal(dropped_flag, after_gap)
    # The config frame at 2 s counts the drops before it (wrapping u16 counter).
    cfg = dec.config
    assert cfg.rate_hz == 500 and cfg.smplrt_div == 0
    assert cfg.seq > 900  # the periodic one, sent although the line is saturated
    attempted = int(cfg.seq - block.seq[0])
    # (The last sample frame before it may still be waiting for room then: not counted yet.)
    missing = attempted - int((block.seq < cfg.seq).sum())
    assert missing - 1 <= cfg.tx_dropped_total <= missing
    # Every frame that was sent is intact.
    assert dec.stats.crc_errors == dec.stats.length_errors == dec.stats.bytes_discarded == 0


def test_micros_and_seq_wrap_without_a_hiccup(simavr, simulate, symbol, tmp_path):
    """micros() (u32, 71.6 min) and seq (u16, 262 s at 250 Hz) brought near their wrap during
    boot: the clock, the config period and the decoder's unwrapping all carry on across it."""
    elf = simavr.elf
    overflow = symbol(elf, "timer0_overflow_count")  # micros = (overflows * 256 + TCNT0) * 4
    seq = symbol(elf, "_ZL3seq")
    start_us = 2**32 - 1_000_000
    run = simulate(tmp_path, 3.2, extra=[
        "--poke", f"{overflow:x}:4:{start_us // 1024}@0.02",
        "--poke", f"{seq:x}:2:{65536 - 200}@0.02",
    ])
    block, dec = run.block, run.decoder
    n = len(block)
    assert abs(n - 3.15 * RATE) < 15
    np.testing.assert_array_equal(np.diff(block.seq), np.ones(n - 1))
    assert block.seq[0] == 65536 - 200 and block.seq[-1] > 65536 + 500  # unwrapped
    assert np.max(np.abs(np.diff(block.t) - 1 / RATE)) < 20e-6  # steady across the wrap
    assert block.t[-1] - block.t[0] > 3.0
    # The raw micros really wrapped: from just below 2^32 us to past it.
    assert block.t[0] * 1e6 > start_us and block.t[-1] * 1e6 > 2**32 + 1_000_000
    # Config frames at start and 2 s later, on either side of the micros wrap (at ~1 s).
    assert dec.stats.config_frames == 2 and dec.config.seq == (65536 - 200 + 500) % 65536
    np.testing.assert_array_equal(block.counts, run.feed[:n])
