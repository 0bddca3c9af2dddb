"""Firmware timing budget per sample and the highest sustainable sample rate.

Runs the profiling build of the real firmware (``tuktuk_profile.elf``: GPIOR0 marks around
each stage, one cycle each) in the simavr harness, which timestamps the marks and every
interrupt routine in CPU cycles (16 MHz), then sweeps the sample clock (TT_RATE_HZ builds) to
find where frames start to be dropped for lack of UART room.

Notes on the simulator: simavr 1.6 times a TWI byte as 9 SCL periods from TWBR (22.5 us at
400 kHz) and its UART sends 11 bit times per byte (a parity bit 8N1 does not have), i.e.
10 695 B/s at the UNO's 117 647 baud instead of 11 765 B/s; the sweep is scaled accordingly.

Run: ``.venv/bin/python bench/bench_firmware.py``
"""

from __future__ import annotations

import os
import subprocess
import sys
import tempfile
from pathlib import Path

import numpy as np

REPO = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(REPO))

from tuktuk_tui.device.decoder import FrameDecoder  # noqa: E402
from tuktuk_tui.sim.firmware import ensure_built, parse_log  # noqa: E402

F_CPU = 16e6
LINE_BPS_NOMINAL = 115200 / 10          # 11 520 B/s: 480 frames/s of 24 B
SIM_UART_BPS = 16e6 / 1496              # measured: 1496 cycles per byte in simavr 1.6
UNO_UART_BPS = 16e6 / (8 * 17) / 10     # U2X, UBRR 16: 117 647 baud, +2.1 %


def _harness(elf: Path, seconds: float, extra: list[str], tmp: Path) -> tuple[str, bytes]:
    build = ensure_built()
    log, uart = tmp / "log.txt", tmp / "uart.bin"
    subprocess.run(
        [str(build / "tuktuk_sim"), "--no-pty", "--seconds", str(seconds), "--log", str(log),
         "--uart-out", str(uart), *extra, str(elf)],
        check=True, capture_output=True,
    )
    return log.read_text(), uart.read_bytes()


def _build_rate(rate: int) -> Path:
    name = f"tuktuk_bench_{rate}"
    # Above ~315 Hz two bursts need the 400 kHz bus (build.sh refuses them at 100 kHz).
    env = dict(os.environ, TT_NAME=name, TT_DEFINES=f"-DTT_RATE_HZ={rate} -DTT_I2C_HZ=400000L")
    subprocess.run(["bash", str(REPO / "firmware" / "build.sh"), "--sketch-only"], env=env,
                   check=True, capture_output=True)
    return REPO / "firmware" / "build" / f"{name}.elf"


def budget(tmp: Path) -> dict[str, dict[str, float]]:
    """Per-stage cycle statistics of the profiling build at 250 Hz (3 s simulated)."""
    build = ensure_built()
    text, _ = _harness(build / "tuktuk_profile.elf", 3.0, ["--profile-isr"], tmp)
    return parse_log(text).profile


def sweep(rates: list[int], tmp: Path, seconds: float = 3.0) -> list[tuple[int, int, int, float]]:
    """(rate, samples, frames dropped, line use) per sample-clock setting."""
    rows = []
    for rate in rates:
        elf = _build_rate(rate)
        text, uart = _harness(elf, seconds, [], tmp)
        dec = FrameDecoder()
        block = dec.feed(uart)
        cfg = dec.config
        n_samples = int(block.seq[-1] - block.seq[0] + 1) if len(block) else 0
        dropped = n_samples - len(block)
        use = rate * 24 / SIM_UART_BPS
        rows.append((rate, n_samples, dropped, use))
        assert cfg is not None and cfg.rate_hz == rate
    return rows


def main() -> None:
    """Print the timing budget table and the rate sweep."""
    with tempfile.TemporaryDirectory() as d:
        tmp = Path(d)
        prof = budget(tmp)
        us = {k: v["mean_us"] for k, v in prof.items()}
        bytes_per_sample = 24
        uart_isr = us["isr_usart_udre"] * bytes_per_sample
        twi_isr_per_sample = prof["isr_twi"]["count"] / prof["sample_period"]["count"] * \
            us["isr_twi"]
        timer0 = us["isr_timer0_ovf"] * (1e6 / 250 / 1024)
        stages = [
            ("I2C seat burst (7 B, 400 kHz, blocking Wire)", us["seat_i2c"]),
            ("I2C diff burst (7 B, 400 kHz, blocking Wire)", us["diff_i2c"]),
            ("frame build: pack + CRC + COBS", us["frame_build"]),
            ("  of which CRC-16 over 20 B", us["crc20"]),
            ("  of which COBS over 22 B", us["cobs22"]),
            ("UART enqueue (Serial.write 24 B)", us["uart_enqueue"]),
            ("UART UDRE interrupts (24 x %.2f us)" % us["isr_usart_udre"], uart_isr),
            ("timer0 (micros) interrupts per 4 ms", timer0),
        ]
        print("Timing budget per sample (simavr, 16 MHz, mean over 3 s at 250 Hz)")
        print(f"{'stage':50s} {'us':>8s}")
        for name, v in stages:
            print(f"{name:50s} {v:8.1f}")
        total = (us["seat_i2c"] + us["diff_i2c"] + us["frame_build"] + us["uart_enqueue"]
                 + uart_isr + timer0)
        cpu_only = total - us["seat_i2c"] - us["diff_i2c"] + twi_isr_per_sample
        print(f"{'total per sample (I2C blocking + CPU)':50s} {total:8.1f}")
        print(f"{'  CPU only (I2C as TWI ISR time)':50s} {cpu_only:8.1f}")
        print(f"sample clock: mean period {us['sample_period']:.2f} us, "
              f"min {prof['sample_period']['min'] / 16:.2f}, "
              f"max {prof['sample_period']['max'] / 16:.2f} us")
        print()
        print("Bounds on the sample rate:")
        print(f"  line 115200 8N1, 24 B/frame: {LINE_BPS_NOMINAL / 24:.0f} frames/s nominal "
              f"({UNO_UART_BPS / 24:.0f} at the UNO's real 117647 baud)")
        print(f"  I2C, two bursts back to back: {1e6 / (us['seat_i2c'] + us['diff_i2c']):.0f} Hz")
        print(f"  CPU + blocking I2C per sample: {1e6 / total:.0f} Hz")
        print()
        rates = [250, 333, 400, 420, 440, 460, 480, 500]
        print("Sweep in simavr (its UART: %.0f B/s = %.0f frames/s):" % (
            SIM_UART_BPS, SIM_UART_BPS / 24))
        print(f"{'rate':>6s} {'samples':>8s} {'dropped':>8s} {'drop %':>7s} {'line use':>9s}")
        for rate, n, dropped, use in sweep(rates, tmp):
            print(f"{rate:6d} {n:8d} {dropped:8d} {100 * dropped / max(n, 1):7.2f} "
                  f"{100 * use:8.1f}%")


if __name__ == "__main__":
    main()
