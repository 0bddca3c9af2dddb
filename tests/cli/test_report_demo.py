"""``tuktuk report`` on the shipped demo recording (recordings/demo-paper-plan)."""

from __future__ import annotations

import json
import sys
from pathlib import Path

import pytest

from tuktuk_tui.cli import main

DEMO = Path(__file__).resolve().parents[2] / "recordings" / "demo-paper-plan"


@pytest.fixture(scope="module")
def demo_bundle(tmp_path_factory):
    # The demo is part of the repository: its absence is a failure.
    assert (DEMO / "manifest.json").is_file(), "recordings/demo-paper-plan is missing"
    out = tmp_path_factory.mktemp("demo-report")
    assert main(["report", str(DEMO), "--out", str(out)]) == 0
    return out, json.loads((out / "report.json").read_text("utf-8"))["report"]


def test_demo_bundle_has_every_part(demo_bundle):
    out, _ = demo_bundle
    for name in ("report.md", "report.html", "report.json", "tables/comfort.csv",
                 "tables/comfort_segments.csv", "tables/agreement.csv", "tables/exposure.csv",
                 "tables/modal.csv", "tables/tuning.csv", "tables/data_quality.csv"):
        assert (out / name).is_file(), name
    assert sorted(p.name for p in (out / "figures").glob("*.png")) == [
        "comfort.png", "modal.png", "psd.png", "segments.png",
        *(f"time_history_lap{n}.png" for n in range(1, 7)), "transmissibility.png", "tuning.png"]


def test_demo_numbers_are_those_of_the_paper_plan(demo_bundle):
    _, r = demo_bundle
    laps = [row for row in r["comfort"]["rows"] if row["scope"] == "lap"]
    assert sorted({(row["speed_kmh"], row["run"]) for row in laps}) == [
        (20.0, 1), (20.0, 2), (30.0, 1), (30.0, 2), (40.0, 1), (40.0, 2)]
    # Faster is rougher (same road): a_v grows with speed.
    by_speed = {}
    for row in laps:
        by_speed.setdefault(row["speed_kmh"], []).append(row["a_v"]["value"])
    assert max(by_speed[20.0]) < min(by_speed[30.0]) and max(by_speed[30.0]) < min(by_speed[40.0])
    for s in r["spectra"]["speeds"]:
        assert 0.5 < s["sprung_peak_hz"]["value"] < 3.0
        assert 5.0 < s["unsprung_peak_hz"]["value"] < 20.0
    checks = {(c["model"], c["mode"]): c["passed"] for c in r["modal"]["checks"]}
    assert checks[("normal", "body (sprung)")] is False  # Table II fails the paper's own rule
    assert r["tuning"]["available"] and len(r["tuning"]["rows"]) == 6
    assert len(r["provenance"]["recording_sha256"]) == 64
