"""Fixtures of the firmware tests: the toolchain gate, one build per session, simavr runs
(``simulate``: one harness run of the real firmware with a known feed, decoded with the app's
own decoder; ``build_variant``: the sketch rebuilt with other settings).

The gate follows the team rule: a missing tool skips on a developer's machine and fails in CI
(env CI=true), which installs gcc-avr, avr-libc, arduino-core-avr and libsimavr-dev.
"""

from __future__ import annotations

import os
import shutil
import subprocess
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pytest

from tuktuk_tui.device import protocol as P
from tuktuk_tui.device.decoder import FrameDecoder, SampleBlock
from tuktuk_tui.sim.firmware import FirmwareSim, SimLog, parse_log

REPO = Path(__file__).resolve().parents[2]
FIRMWARE = REPO / "firmware"
BUILD = FIRMWARE / "build"
IN_CI = os.environ.get("CI", "").lower() in {"1", "true", "yes"}
CORE = Path("/usr/share/arduino/hardware/arduino/avr/cores/arduino")
SIMAVR_HEADER = Path("/usr/include/simavr/sim_avr.h")


def _require(ok: bool, message: str) -> None:
    if ok:
        return
    if IN_CI:
        pytest.fail(message)
    pytest.skip(message)


def require_avr_toolchain() -> None:
    """Skip (fail in CI) unless avr-gcc, avr-g++, avr-size, gcc and the Arduino core exist."""
    missing = [t for t in ("avr-gcc", "avr-g++", "avr-size", "gcc") if shutil.which(t) is None]
    _require(not missing, f"missing tools: {', '.join(missing)} (apt-get install gcc-avr avr-libc)")
    _require(CORE.is_dir(), f"Arduino core missing at {CORE} (apt-get install arduino-core-avr)")


def require_simavr() -> None:
    """Skip (fail in CI) unless libsimavr-dev is installed."""
    _require(SIMAVR_HEADER.is_file(), "libsimavr-dev missing (apt-get install libsimavr-dev)")


@dataclass(frozen=True)
class BuildResult:
    """What ``firmware/build.sh`` produced and printed."""

    build_dir: Path
    output: str

    @property
    def elf(self) -> Path:
        return self.build_dir / "tuktuk.elf"

    @property
    def profile_elf(self) -> Path:
        return self.build_dir / "tuktuk_profile.elf"

    @property
    def vectors_tool(self) -> Path:
        return self.build_dir / "tuktuk_vectors"

    @property
    def sim(self) -> Path:
        return self.build_dir / "tuktuk_sim"


@pytest.fixture(scope="session")
def firmware_dir() -> Path:
    """The repository's firmware/ folder."""
    return FIRMWARE


@pytest.fixture
def avr_toolchain() -> None:
    """Gate: the AVR toolchain and the Arduino core (skip, or fail in CI)."""
    require_avr_toolchain()


@pytest.fixture(scope="session")
def simavr(firmware_build: "BuildResult") -> "BuildResult":
    """Gate: libsimavr-dev and the harness built by build.sh; returns the build."""
    require_simavr()
    assert firmware_build.sim.is_file(), f"harness not built:\n{firmware_build.output}"
    return firmware_build


@pytest.fixture(scope="session")
def firmware_build() -> BuildResult:
    """Run ``bash firmware/build.sh`` once per session (the core objects are cached)."""
    require_avr_toolchain()
    proc = subprocess.run(
        ["bash", str(FIRMWARE / "build.sh")], capture_output=True, text=True, timeout=300
    )
    assert proc.returncode == 0, f"build.sh failed:\n{proc.stdout}\n{proc.stderr}"
    return BuildResult(BUILD, proc.stdout + proc.stderr)


# ---- harness runs ----------------------------------------------------------------------------

F_CPU = 16_000_000
RATE = 250
RANGE_G = 4


@dataclass(frozen=True)
class Run:
    """One harness run: the UART bytes, what the decoder made of them, and the harness log."""

    uart: bytes
    block: SampleBlock
    decoder: FrameDecoder
    log: SimLog
    frame_cycles: np.ndarray
    accel: np.ndarray  # injected accelerations (m/s²), row per feed row
    feed: np.ndarray   # the counts fed (quantised accel)
    log_text: str = ""


def injected_accel(n: int, seed: int) -> np.ndarray:
    """Accelerations with gravity, a body and a wheel mode and noise (m/s²), some beyond 4 g."""
    rng = np.random.default_rng(seed)
    t = np.arange(n) / RATE
    a = rng.normal(0.0, 0.3, size=(n, 6))
    a[:, 2] += P.G0 + 2.0 * np.sin(2 * np.pi * 1.1 * t)
    a[:, 5] += P.G0 + 12.0 * np.sin(2 * np.pi * 10.5 * t)
    a[:, 3] += 45.0 * (np.arange(n) % 97 == 0)  # rare spikes past +4 g: the sensor clips
    return a


def run_firmware(tmp: Path, seconds: float, faults=(), whoami=None, elf=None, seed=3, extra=(),
             feed: np.ndarray | None = None, feed_range_g: int = RANGE_G, **sim_options) -> Run:
    """Run the harness for ``seconds`` of simulated time; ``feed`` defaults to
    :func:`injected_accel` quantised at ±``feed_range_g``. ``sim_options`` go to
    :class:`FirmwareSim` (``clocks``, ``parts``, ``feed_range``)."""
    n = int(seconds * RATE) + 50
    accel = injected_accel(n, seed)
    if feed is None:
        feed = P.ms2_to_counts(accel, feed_range_g)  # round and clip, like the ADC
    uart, log, times = tmp / "uart.bin", tmp / "log.txt", tmp / "frames.txt"
    sim = FirmwareSim(elf, seconds=seconds, realtime=False, pty=False, feed=feed, faults=faults,
                      whoami=whoami, uart_out=uart, log=log, frame_times=times,
                      extra_args=extra, **sim_options)
    with sim:
        assert sim.wait(timeout=120) == 0
    data = uart.read_bytes()
    decoder = FrameDecoder()
    block = decoder.feed(data)
    cycles = np.array([int(v) for v in times.read_text().split()], dtype=np.int64)
    text = log.read_text()
    return Run(data, block, decoder, parse_log(text), cycles, accel, feed, text)


def build_firmware_variant(firmware_dir: Path, name: str, defines: str) -> Path:
    """``build.sh --sketch-only`` with TT_DEFINES (e.g. the old settings); returns the .elf."""
    env = dict(os.environ, TT_NAME=name, TT_DEFINES=defines)
    subprocess.run(["bash", str(firmware_dir / "build.sh"), "--sketch-only"], env=env, check=True,
                   capture_output=True, timeout=300)
    return firmware_dir / "build" / f"{name}.elf"


def elf_symbol(elf: Path, prefix: str) -> int:
    """Data-space address of a variable (LTO may suffix its name: _ZL3seq.lto_priv.51)."""
    out = subprocess.run(["avr-nm", str(elf)], capture_output=True, text=True, check=True).stdout
    for line in out.splitlines():
        parts = line.split()
        if len(parts) != 3:  # undefined symbols have no address
            continue
        addr, _kind, name = parts
        if name == prefix or name.startswith(prefix + "."):
            return int(addr, 16)
    raise AssertionError(f"{prefix} not in {elf}")


@pytest.fixture(scope="session")
def symbol():
    """:func:`elf_symbol`: a variable's data-space address in a built .elf (for --poke)."""
    return elf_symbol


@pytest.fixture(scope="session")
def simulate(simavr):
    """:func:`run_firmware`, once the harness is built (gate: libsimavr-dev)."""
    return run_firmware


@pytest.fixture(scope="session")
def build_variant(simavr):
    """:func:`build_firmware_variant`: the sketch with other -D settings."""
    return build_firmware_variant
