"""Where the repository and the shared folder are, and the gate for external tools."""

from __future__ import annotations

import os
import shutil
from pathlib import Path

import pytest

__all__ = ["IN_CI", "REPO", "SHARED", "require_tool"]

REPO = Path(__file__).resolve().parents[2]
SHARED = REPO.parent / "shared"
IN_CI = os.environ.get("CI", "").lower() in {"1", "true", "yes"}


def require_tool(*names: str) -> None:
    """Skip when a tool is missing on a developer's machine; fail in CI, which installs it."""
    missing = [n for n in names if shutil.which(n) is None]
    if missing:
        message = f"missing tools: {', '.join(missing)} (.ci/run installs them with apt-get)"
        if IN_CI:
            pytest.fail(message)
        pytest.skip(message)
