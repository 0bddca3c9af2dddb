"""The README is the front door: its test command is the one CI runs, and what it links exists."""

from __future__ import annotations

import re

from tests.support.tools import REPO

README = (REPO / "README.md").read_text(encoding="utf-8")


def test_the_readme_test_command_is_what_ci_runs():
    ci = [line for line in (REPO / ".ci/run").read_text().splitlines()
          if "pytest" in line and not line.lstrip().startswith("#")]
    assert len(ci) == 1
    assert ci[0].strip() in README.splitlines()


def test_every_link_of_the_readme_and_docs_is_inside_the_repository():
    for page in [REPO / "README.md", *sorted((REPO / "docs").glob("*.md"))]:
        text = page.read_text(encoding="utf-8")
        for target in re.findall(r"\]\(([^)#]+)\)", text):
            assert not target.startswith(("/", "..", "http")), (page.name, target)
            assert (page.parent / target).exists(), (page.name, target)


def test_the_readme_names_the_docs_and_every_command():
    from tuktuk_tui.cli import COMMANDS

    for doc in ("docs/field-guide.md", "docs/method.md", "docs/recording-format.md"):
        assert f"]({doc})" in README
    for name in COMMANDS:
        assert f"`tuktuk {name}`" in README, name
