"""Shared fixtures: where ../shared is, the real recordings, and the firmware toolchain gate."""

from __future__ import annotations

import os
import shutil
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[1]
SHARED = REPO.parent / "shared"
IN_CI = os.environ.get("CI", "").lower() in {"1", "true", "yes"}


@pytest.fixture(scope="session")
def repo_dir() -> Path:
    """The repository's top folder."""
    return REPO


@pytest.fixture(scope="session")
def realdata_dir() -> Path:
    """../shared/realdata, or skip: the recordings are never copied into this repository."""
    path = SHARED / "realdata"
    if not path.is_dir():
        pytest.skip("../shared/realdata is absent (fresh clone without the shared folder)")
    return path


def require_tool(*names: str) -> None:
    """Skip when a tool is missing on a developer's machine; fail in CI, which installs it."""
    missing = [n for n in names if shutil.which(n) is None]
    if missing:
        message = f"missing tools: {', '.join(missing)} (apt-get install the firmware toolchain)"
        if IN_CI:
            pytest.fail(message)
        pytest.skip(message)
