"""``tuktuk report --paper``: booktabs tables, a methods paragraph from the provenance, PDFs."""

from __future__ import annotations

import csv
import io
import os
import re
import subprocess
import sys
from pathlib import Path

import pytest

from tests.support.hostile_session import write_hostile_session

from tuktuk_tui.bundle.paper import latex_escape  # noqa: E402

REPO = Path(__file__).resolve().parents[2]


def _report(recording, out, epoch="1767614400"):
    env = dict(os.environ)
    env["SOURCE_DATE_EPOCH"] = epoch
    res = subprocess.run([sys.executable, "-m", "tuktuk_tui", "report", str(recording), "--out",
                          str(out), "--paper", "--format", "md"], cwd=REPO, capture_output=True,
                         text=True, env=env, timeout=600)
    assert res.returncode == 0, res.stderr
    return out


@pytest.fixture(scope="module")
def recording(tmp_path_factory):
    return write_hostile_session(tmp_path_factory.mktemp("rec") / "2026-01-05_tuk-tuk_hostile")


@pytest.fixture(scope="module")
def bundle(recording, tmp_path_factory):
    return _report(recording, tmp_path_factory.mktemp("out") / "report")


def _balanced(tex: str) -> bool:
    depth = 0
    for c in re.sub(r"\\[{}]", "", tex):
        depth += {"{": 1, "}": -1}.get(c, 0)
        if depth < 0:
            return False
    return depth == 0


def test_tables_are_booktabs_with_the_csv_numbers(bundle):
    tex = (bundle / "paper" / "tables.tex").read_text(encoding="utf-8")
    assert tex.count(r"\begin{table}") == 4  # comfort, modal, tuning parameters, tuning
    assert tex.count(r"\toprule") == tex.count(r"\midrule") == tex.count(r"\bottomrule") == 4
    assert r"\hline" not in tex and _balanced(tex)
    for label in ("tab:comfort", "tab:modal", "tab:tuning-parameters", "tab:tuning"):
        assert rf"\label{{{label}}}" in tex
    # Comfort rows: one per lap, a_v as in the CSV, rounded to 3 significant digits.
    rows = list(csv.DictReader(io.StringIO((bundle / "tables" / "comfort.csv").read_text("utf-8"))))
    laps = [r for r in rows if r["scope"] == "lap"]
    body = tex.split(r"\label{tab:comfort}")[1].split(r"\bottomrule")[0].split(r"\midrule")[1]
    lines = [line for line in body.strip().splitlines() if line.strip()]
    assert len(lines) == len(laps)
    for line, lap in zip(lines, laps):
        cells = [c.strip() for c in line.rstrip("\\ ").split("&")]
        assert cells[0] == lap["lap"] and cells[9] == f"{float(lap['a_v']):.3g}"
        assert cells[10] == lap["label"]  # the reaction beside the a_v it was read from


def test_methods_paragraph_comes_from_the_provenance(bundle):
    text = (bundle / "paper" / "methods.tex").read_text(encoding="utf-8")
    for fact in ("ISO 2631-1:1997", "$W_d$", "$W_k$", "250~Hz", "Welch", "2500 samples", "0.5--3.0~Hz",
                 "resolution 0.1 Hz", "sprung band", "Annex C", "SHA-256", "numpy"):
        assert fact in text, fact
    assert _balanced(text)


def test_paper_figures_are_vector_pdfs(bundle):
    pdfs = sorted((bundle / "paper" / "figures").glob("*.pdf"))
    laps = [p.stem for p in pdfs if p.stem.startswith("time_history_lap")]
    assert laps, "each lap's time history is a figure of the paper pack too"
    assert [p.stem for p in pdfs if p.stem not in laps] == [
        "comfort", "modal", "psd", "segments", "transmissibility", "tuning"]
    for pdf in pdfs:
        data = pdf.read_bytes()
        assert data.startswith(b"%PDF") and b"/CreationDate" not in data
    assert sorted(p.stem for p in (bundle / "figures").glob("*.svg")) == [p.stem for p in pdfs]


def test_two_paper_packs_are_the_same_bytes(recording, bundle, tmp_path):
    again = _report(recording, tmp_path / "report")
    for sub in ("paper", "figures"):
        first = {p.relative_to(bundle): p.read_bytes() for p in (bundle / sub).rglob("*") if p.is_file()}
        second = {p.relative_to(again): p.read_bytes() for p in (again / sub).rglob("*") if p.is_file()}
        assert first == second, sub


def test_latex_escape_keeps_user_text_literal():
    assert latex_escape("$\\invalidcmd{$ 50% & #1") == (
        r"\$\textbackslash{}invalidcmd\{\$ 50\% \& \#1")
    assert latex_escape("tab\there") == "tabhere"
