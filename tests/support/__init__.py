"""Helpers shared by the tests: waiting for a condition, tool gates, recording builders.

Importable as ``tests.support`` (pytest's ``pythonpath`` puts the repository on ``sys.path``),
so no test inserts paths or copies a helper.
"""

from tests.support.sessions import session_with_samples
from tests.support.tools import IN_CI, REPO, SHARED, require_tool
from tests.support.waiting import wait_for, wait_until

__all__ = ["IN_CI", "REPO", "SHARED", "require_tool", "session_with_samples", "wait_for",
           "wait_until"]
