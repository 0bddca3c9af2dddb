"""Shared fixtures: the repository folder, the real recordings, session builders.

The helpers themselves live in :mod:`tests.support`; these fixtures hand out the ones that
need pytest's scoping or skipping."""

from __future__ import annotations

from pathlib import Path

import pytest

from tests.support import REPO, SHARED, session_with_samples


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


@pytest.fixture
def new_session():
    """:func:`tests.support.session_with_samples` as a fixture."""
    return session_with_samples
