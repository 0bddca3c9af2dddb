"""One comfort basis everywhere: the live gauge, the comfort table (CSV, Markdown, HTML, the
app's comfort tab) and the tuning table label a lap by the seat's a_v (Wd x, Wd y, Wk z;
k = 1) and show that a_v beside the label, on a seat whose a_w z alone would read lower."""

from __future__ import annotations

import csv
import io
import math

import pytest

from analysis.iso2631 import comfort_reaction
from tuktuk_tui.acquire.ring import RingBuffer
from tuktuk_tui.bundle.columns import column_label
from tuktuk_tui.bundle.document import md_text
from tuktuk_tui.bundle.tables import report_tables
from tuktuk_tui.bundle.writer import make_report, write_bundle
from tuktuk_tui.fieldtest.live_feed import LiveFeed
from tests.support.replay import ReplayAcquisition, swaying_bytes


@pytest.fixture(scope="module")
def swaying(tmp_path_factory):
    """A 30 s lap of the swaying seat, recorded through the live feed; (folder, live label,
    live a_v) of the lap's end."""
    folder = tmp_path_factory.mktemp("recordings")
    ring = RingBuffer(60.0, 1000.0)
    feed = LiveFeed("replay://sway", ring=ring, recordings_dir=folder,
                    acquisition=ReplayAcquisition(ring, source=swaying_bytes, initial_s=2.0))
    feed.start()
    feed.start_lap(30.0, 1, 250.0)
    for name in ("straight 1", "left curve 1", "straight 2"):
        feed.mark_segment(name)
        feed.acquisition.advance(10.0)
        feed.view(spectrum=False)
    reading = feed.view(spectrum=False).comfort
    feed.end_lap()
    path = feed.session.path
    feed.stop()
    return path, reading.label, reading.a_v


@pytest.fixture(scope="module")
def report(swaying):
    return make_report(swaying[0])


def test_the_lap_is_labelled_by_a_v_live_and_in_every_table(swaying, report):
    _folder, live_label, live_a_v = swaying
    lap = report.comfort.laps()[0]
    assert comfort_reaction(lap.axis("z").a_w.value).label == "not uncomfortable"
    assert lap.label == comfort_reaction(lap.a_v.value).label == "a little uncomfortable"
    assert live_label == lap.label and abs(live_a_v - lap.a_v.value) < 0.05 * lap.a_v.value

    tables = {t.name: t for t in report_tables(report)}
    comfort = tables["comfort"]
    h = comfort.headers
    assert h.index("label") == h.index("a_v") + 1  # the value beside its label
    for row in comfort.rows:
        a_v, label = row[h.index("a_v")], row[h.index("label")]
        assert label == comfort_reaction(a_v).label

    tuning = tables["tuning"]
    t = tuning.headers
    assert tuning.rows
    for which in ("original", "recommended"):
        assert t.index(f"label_{which}") == t.index(f"a_v_{which}") + 1
        for row in tuning.rows:
            a_v, a_w = row[t.index(f"a_v_{which}")], row[t.index(f"a_w_{which}")]
            assert math.isfinite(a_v) and a_v > a_w  # the measured sway is in a_v
            assert row[t.index(f"label_{which}")] == comfort_reaction(a_v).label


def test_the_bundle_prints_a_v_beside_the_label(report, tmp_path):
    out = tmp_path / "bundle"
    write_bundle(report, out, ("md", "html"))
    md = (out / "report.md").read_text("utf-8")
    for value, label in (("a_v", "label"), ("a_v_original", "label_original")):
        assert f"| {md_text(column_label(value))} | {md_text(column_label(label))} |" in md
    html = (out / "report.html").read_text("utf-8")
    assert (f">{column_label('a_v')}</th><th" in html
            and html.index(column_label("a_v")) < html.index(column_label("label")))
    rows = list(csv.DictReader(io.StringIO((out / "tables" / "comfort.csv").read_text("utf-8"))))
    lap = next(r for r in rows if r["scope"] == "lap")
    assert lap["label"] == "a little uncomfortable" and float(lap["a_v"]) > float(lap["a_wz"])
