"""A bundle is safe to share: labels stay text in Markdown, CSV cells never run as formulas
(bundle tables and ``tuktuk export``), and mathtext in a label neither crashes nor typesets.
"""

from __future__ import annotations

import csv
import io
import os
import subprocess
import sys
from pathlib import Path

import pytest

from tests.support.hostile_session import HOSTILE_NAMES, write_hostile_session

from tuktuk_tui.csv_cells import FORMULA_PREFIXES, csv_field, safe_text  # noqa: E402

REPO = Path(__file__).resolve().parents[2]


def _cli(*args, cwd=REPO):
    env = dict(os.environ)
    env.pop("TUKTUK_DEBUG", None)
    return subprocess.run([sys.executable, "-m", "tuktuk_tui", *args], cwd=cwd,
                          capture_output=True, text=True, env=env, timeout=600)


@pytest.fixture(scope="module")
def recording(tmp_path_factory):
    return write_hostile_session(tmp_path_factory.mktemp("rec") / "2026-01-05_tuk-tuk_hostile")


@pytest.fixture(scope="module")
def bundle(recording, tmp_path_factory):
    out = tmp_path_factory.mktemp("out") / "report"
    res = _cli("report", str(recording), "--out", str(out), "--format", "md,html,json")
    # A segment named $\invalidcmd{$ used to crash the figures (mathtext): now exit 0.
    assert res.returncode == 0, res.stderr
    assert "internal error" not in res.stderr
    return out


def _tokens(tokens):
    for tok in tokens:
        yield tok
        yield from _tokens(tok.children or ())


def test_markdown_renders_labels_as_text_in_commonmark(bundle):
    from markdown_it import MarkdownIt

    text = (bundle / "report.md").read_text(encoding="utf-8")
    md = MarkdownIt("commonmark").enable("table")
    tokens = list(_tokens(md.parse(text)))
    kinds = {t.type for t in tokens}
    assert "html_inline" not in kinds and "html_block" not in kinds
    assert "link_open" not in kinds
    images = [t.attrs.get("src") for t in tokens if t.type == "image"]
    assert images and all(src.startswith("figures/") and src.endswith(".png") for src in images)
    rendered = md.render(text)
    for bad in ("<script", "<iframe", "<img src=x", "<img src=\"http", "href="):
        assert bad not in rendered
    # ... and every name is still there to read, as text.
    plain = "".join(t.content for t in tokens if t.type == "text")
    for name in ("<script>alert(1)</script>", "![i](http://example.com/x.png)",
                 "toll road $5 to $10"):
        assert name in plain


def _text_cells(path: Path):
    for row in csv.reader(io.StringIO(path.read_text(encoding="utf-8"))):
        for cell in row:
            try:
                float(cell)
            except ValueError:
                yield cell


def test_no_csv_cell_of_the_bundle_starts_like_a_formula(bundle):
    tables = sorted((bundle / "tables").glob("*.csv"))
    assert tables
    cells = [c for t in tables for c in _text_cells(t)]
    assert not [c for c in cells if c.startswith(FORMULA_PREFIXES)]
    # The hostile names are there, neutralised with a leading quote.
    assert "'=cmd|'/c calc'!A1" in cells and "'@SUM(A1)" in cells and "'+SUM(1;2)" in cells


def test_export_quotes_and_neutralises_labels(recording, tmp_path):
    out = tmp_path / "all.csv"
    res = _cli("export", str(recording), "--out", str(out))
    assert res.returncode == 0, res.stderr
    text = out.read_text(encoding="utf-8")
    rows = list(csv.reader(io.StringIO(text)))
    labels = {r[-1] for r in rows[1:]}
    assert "'=HYPERLINK(\"http://x\";\"y\")" in labels and "'@SUM(A1)" in labels
    assert not [x for x in labels if x.startswith(FORMULA_PREFIXES)]
    # Read as a ';' spreadsheet would: no field there begins with a formula either.
    for line in text.splitlines()[1:]:
        for field in line.split(";"):
            assert not field.lstrip('"').startswith(("=", "@", "+")), line


def test_csv_helper_follows_the_owasp_rule():
    for name in HOSTILE_NAMES:
        assert not safe_text(name).startswith(FORMULA_PREFIXES)
    assert safe_text("left curve 2") == "left curve 2"
    assert csv_field('a "b", c') == '"a ""b"", c"'
    assert csv_field("x;y") == '"x;y"'
    assert safe_text("\r\rx") == "'\r\rx"
