"""firmware/build.sh builds the UNO sketch from Debian's packages, reports its size and gates
on the UNO's limits (CI fails when the sketch does not build or fit)."""

from __future__ import annotations

import os
import re
import subprocess

FLASH_MAX = 32256  # boards.txt uno.upload.maximum_size (optiboot takes the rest)
RAM_MAX = 2048


def _avr_size(elf) -> tuple[int, int, int]:
    out = subprocess.run(["avr-size", "-B", str(elf)], capture_output=True, text=True, check=True)
    text, data, bss = (int(v) for v in out.stdout.splitlines()[1].split()[:3])
    return text, data, bss


def test_firmware_builds_and_fits_the_uno(firmware_build):
    text, data, bss = _avr_size(firmware_build.elf)
    flash, ram = text + data, data + bss
    assert 2000 < flash <= FLASH_MAX
    # Leave at least 512 B of the 2 KB for the stack (Wire and Serial locals, ISRs).
    assert ram + 512 <= RAM_MAX
    line = re.search(r"tuktuk\.elf flash (\d+) / 32256 B .*RAM (\d+) / 2048 B", firmware_build.output)
    assert line, firmware_build.output
    assert (int(line.group(1)), int(line.group(2))) == (flash, ram)
    hexfile = firmware_build.build_dir / "tuktuk.hex"
    assert hexfile.read_text().startswith(":")
    # The Arduino IDE bundle has the sketch and the protocol files side by side.
    bundle = firmware_build.build_dir / "ide" / "tuktuk"
    assert {p.name for p in bundle.iterdir()} >= {
        "tuktuk.ino", "tuktuk_config.h", "tuktuk_mpu.h", "tuktuk_mpu.cpp", "tuktuk_protocol.c",
        "tuktuk_protocol.h"
    }


def test_sketch_links_the_wire_timeout_and_non_blocking_serial(firmware_build, firmware_dir):
    """The linked firmware holds the Wire timeout machinery and availableForWrite (LTO inlines
    setWireTimeout itself; the stuck-bus simulation test shows it is switched on)."""
    syms = subprocess.run(
        ["avr-nm", "-C", str(firmware_build.elf)], capture_output=True, text=True, check=True
    ).stdout
    assert "twi_handleTimeout" in syms and "twi_timeout_us" in syms
    assert "HardwareSerial::availableForWrite" in syms
    settings = (firmware_dir / "tuktuk" / "tuktuk_config.h").read_text()
    assert "#define TT_RATE_HZ 250" in settings
    # The sensors sample at 1 kHz and the bus runs at 100 kHz for the differential's cable.
    assert "#define TT_SMPLRT_DIV 0" in settings and "#define TT_I2C_HZ 100000L" in settings


def test_build_fails_when_the_ram_gate_is_not_met(avr_toolchain, firmware_dir):
    """The fit gate really fails: demand more free RAM than the UNO has."""
    env = dict(os.environ, TT_NAME="tuktuk_gate", TT_STACK_MARGIN="2000")
    proc = subprocess.run(
        ["bash", str(firmware_dir / "build.sh"), "--sketch-only"], capture_output=True, text=True,
        env=env, timeout=300,
    )
    assert proc.returncode != 0
    assert "leaves less than 2000 B RAM" in proc.stderr


def test_build_refuses_a_bus_too_slow_for_the_sample_clock(avr_toolchain, firmware_dir):
    """Two bursts at 100 kHz take ~1.9 ms: 500 Hz (2 ms) needs the 400 kHz bus."""
    env = dict(os.environ, TT_NAME="tuktuk_slowbus", TT_DEFINES="-DTT_RATE_HZ=500")
    proc = subprocess.run(
        ["bash", str(firmware_dir / "build.sh"), "--sketch-only"], capture_output=True, text=True,
        env=env, timeout=300,
    )
    assert proc.returncode != 0
    assert "TT_I2C_HZ too slow for TT_RATE_HZ" in proc.stderr


def test_build_fails_when_the_sketch_does_not_compile(avr_toolchain, firmware_dir):
    """A compile error (an impossible range) makes build.sh exit non-zero."""
    env = dict(os.environ, TT_NAME="tuktuk_bad", TT_DEFINES="-DTT_RANGE_G=3")
    proc = subprocess.run(
        ["bash", str(firmware_dir / "build.sh"), "--sketch-only"], capture_output=True, text=True,
        env=env, timeout=300,
    )
    assert proc.returncode != 0
    assert "TT_RANGE_G must be 2, 4, 8 or 16" in proc.stderr
