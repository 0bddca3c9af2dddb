"""Source, tests, benchmarks and docs explain; they do not narrate, and they stand alone.

No history (issue numbers, quality-pass labels, "this session", commit ids): that belongs in
commit messages. No pointer to documents outside the repository (the team's shared folder,
its spec/ pages, the design notes): a fact is stated where it is used or in docs/. The tests
may read the real recordings of the shared folder (and skip without them), so that one
folder may be named.

The allow-list holds the files of other owners that still carry such text today; an entry
that is clean fails the test, so the list only shrinks.
"""

from __future__ import annotations

import re

import pytest

from tests.support.tools import REPO

ROOTS = ("tuktuk_tui", "analysis", "tests", "bench", "docs", "firmware")
TOP_FILES = ("README.md", ".ci/run", "pyproject.toml")
SUFFIXES = {".py", ".md", ".c", ".h", ".ino", ".sh", ".tcss", ".txt"}
SKIP_PARTS = {"build", "__pycache__", "__snapshots__"}

HISTORY = re.compile(
    r"(?i:\bissues? #?\d+|\bthis session\b|\bcommit [0-9a-f]{7,})|\b" + "Q" + r"A\b"
    # a commit id: 7-40 lower-case hex digits with at least one letter and one digit
    r"|(?<![-\w])(?=[0-9a-f]*[a-f])(?=[0-9a-f]*\d)[0-9a-f]{7,40}(?![-\w])")
OUTSIDE = re.compile(r"\.\./shared\b(?!/realdata)|\bshared/(?!realdata)\w|(?<![\w/])spec/\w"
                     r"|\b(?:DESIGN|STYLE|acquisition|paper)\.md\b")

# Files that still carry such text (none today; an entry must go once it is clean).
KNOWN: set[str] = set()


def _files() -> list[str]:
    found = [name for name in TOP_FILES if (REPO / name).is_file()]
    for root in ROOTS:
        for path in sorted((REPO / root).rglob("*")):
            rel = path.relative_to(REPO)
            if path.is_file() and path.suffix in SUFFIXES and not SKIP_PARTS & set(rel.parts):
                found.append(rel.as_posix())
    return [f for f in found if f != "tests/test_source_text.py"]


def _offences(rel: str) -> list[str]:
    text = (REPO / rel).read_text(encoding="utf-8", errors="replace")
    return [f"{rel}:{n}: {line.strip()[:100]}" for n, line in enumerate(text.splitlines(), 1)
            if HISTORY.search(line) or OUTSIDE.search(line)]


def _owned_by_others(rel: str) -> bool:
    return rel in KNOWN


def test_no_history_and_no_pointer_outside_the_repository():
    found = [o for rel in _files() if not _owned_by_others(rel) for o in _offences(rel)]
    assert not found, "state the fact, or move the story to a commit message:\n" + "\n".join(found)


def test_the_allow_list_holds_only_files_that_still_need_it():
    clean = sorted(rel for rel in KNOWN if (REPO / rel).is_file() and not _offences(rel))
    assert not clean, f"remove from KNOWN: {clean}"


@pytest.mark.parametrize("line", [
    "# fixed in " + "issue 11", "seen by " + "Q" + "A in tmux", "as recorded in this session",
    "see ../shared/spec/iso.md", "the numbers of spec/paper.md", "DESIGN.md says",
    "reverted by 523950a",
])
def test_the_check_sees_history_and_outside_pointers(line):
    assert HISTORY.search(line) or OUTSIDE.search(line)


@pytest.mark.parametrize("line", [
    "ISO 2631-1 clause 6.3.1 (paper eq. 35)", "../shared/realdata is absent: skipped",
    "0x1D0F is the CRC's initial value", "a session folder holds samples.csv",
    'SPP_UUID = "00001101-0000-1000-8000-00805f9b34fb"',
])
def test_the_check_leaves_facts_alone(line):
    assert not (HISTORY.search(line) or OUTSIDE.search(line))
