"""Fixtures of the firmware tests: the toolchain gate, one build per session, simavr runs.

The gate follows the team rule: a missing tool skips on a developer's machine and fails in CI
(env CI=true), which installs gcc-avr, avr-libc, arduino-core-avr and libsimavr-dev.
"""

from __future__ import annotations

import os
import shutil
import subprocess
from dataclasses import dataclass
from pathlib import Path

import pytest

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
