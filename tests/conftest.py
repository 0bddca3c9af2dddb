"""Shared fixtures: where ../shared is, the real recordings, and the firmware toolchain gate."""

from __future__ import annotations

import os
import shutil
from pathlib import Path

import numpy as np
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


def session_with_samples(root, name: str, t, seat, diff=None, *, keep=None, rate_hz: int = 250,
                         range_g: int = 4):
    """A real session folder ``root/name`` holding these samples (both sensors flagged ok).

    ``diff`` defaults to a copy of ``seat``; ``keep`` is a mask of the rows that arrived (the
    others are lost: their sequence numbers are skipped, as on the radio). The session is
    returned open: the test adds laps, gaps or closes it.
    """
    from tuktuk_tui.device.decoder import SampleBlock
    from tuktuk_tui.recording.session import Session

    t = np.asarray(t, dtype=float)
    seat = np.asarray(seat, dtype=float)
    diff = seat.copy() if diff is None else np.asarray(diff, dtype=float)
    seq = np.arange(t.size, dtype=np.int64)
    if keep is not None:
        seq, t, seat, diff = seq[keep], t[keep], seat[keep], diff[keep]
    s = Session.create(root, name, created="2026-01-05T10:00:00Z",
                       device={"rate_hz": rate_hz, "range_g": range_g})
    s.write_samples(SampleBlock(seq, t, seat, diff, np.full(t.size, 0x03, np.uint8)))
    return s


@pytest.fixture
def new_session():
    """:func:`session_with_samples` (importlib mode: test modules cannot import conftest)."""
    return session_with_samples
