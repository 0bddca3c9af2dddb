"""The lap history view at 80×24: the time history chart and the segment proposal of a lap,
opened from the recordings and the reports views; ``a`` writes the proposal into the manifest
and keeps the helper's marks under ``segments_marked``; in tmux the chart fits the terminal."""

from __future__ import annotations

import json
import os
import shutil
import subprocess
import sys
from pathlib import Path

import pytest
from textual.widgets import DataTable

from tuktuk_tui.ui.app import TuktukApp
from tuktuk_tui.ui.screens.lap_history import LapHistoryScreen
from tuktuk_tui.ui.screens.recordings import RecordingsScreen
from tuktuk_tui.ui.screens.reports import ReportsScreen
from tuktuk_tui.ui.widgets.time_history_plot import KEY, TimeHistoryPlot

from tests.support import require_tool, wait_for, wait_until
from tests.support.screen import screen_lines

DEMO = Path(__file__).resolve().parents[2] / "recordings" / "demo-paper-plan"


@pytest.fixture
def demo_copy(recordings) -> Path:
    """The demo recording in the test's recordings folder, lap 1's marks made imperfect: one
    late by 2 s, one left out (a missed mark), one pressed where nothing begins (extra)."""
    folder = recordings / DEMO.name
    shutil.copytree(DEMO, folder)
    manifest = json.loads((folder / "manifest.json").read_text("utf-8"))
    marks = manifest["laps"][0]["segments"]
    marks[3]["t"] += 2.0
    del marks[5]
    marks.append({"name": "pothole?", "t": 24.5})
    marks.sort(key=lambda m: m["t"])
    (folder / "manifest.json").write_text(json.dumps(manifest, indent=1), "utf-8")
    return folder


def _expected(folder: Path, lap: int):
    """What the view must show, computed here without the view."""
    from analysis.segmentation import find_segments, reconcile
    from analysis.time_history import lap_time_history
    from tuktuk_tui.recording.lap_signals import read_laps

    x = read_laps(folder, lap)[0]
    proposal = find_segments(x.seat, x.fs, speed_kmh=x.speed_kmh, t0=x.t0)
    return x, lap_time_history(x.seat, x.fs, t0=x.t0), reconcile(proposal, x.marks)


async def test_recordings_h_shows_the_chart_and_the_checked_marks_and_a_accepts(options,
                                                                                demo_copy):
    lap, history, recon = _expected(demo_copy, 1)
    assert {"late", "missed", "extra"} <= {c.status for c in recon.checks}
    marks_before = json.loads((demo_copy / "manifest.json").read_text("utf-8"))["laps"][0][
        "segments"]
    app = TuktukApp(options)
    async with app.run_test(size=(80, 24)) as pilot:
        app.push_screen(RecordingsScreen())
        await pilot.pause()
        recordings = app.screen
        await wait_for(pilot, lambda: recordings.query_one("#laps").row_count > 1, 20,
                       "the laps of the demo")
        await pilot.press("h")
        await wait_for(pilot, lambda: isinstance(app.screen, LapHistoryScreen)
                       and app.screen.events is not None, 60, "lap 1 read")
        view = app.screen
        await pilot.pause()
        text = "\n".join(lines := screen_lines(app))
        assert f"lap 1 20 km/h  MTVV z {history.mtvv['z']:.2f}" in text, text
        assert f"VDV z {history.vdv_total['z']:.2f}" in text, text
        # the chart fits 80×24: its time axis and its key are on the screen, above the table
        assert KEY in text, text
        assert any("└" in row and "┘" in row for row in lines), text
        assert view.query_one(TimeHistoryPlot).size.height >= 10
        counts = ", ".join(f"{recon.count(k)} {k}" for k in ("ok", "late", "early", "missed",
                                                            "extra"))
        assert f"marks: {counts}" in text, text
        table = view.query_one("#proposal", DataTable)
        statuses = [str(table.get_row_at(i)[3]) for i in range(table.row_count)]
        assert table.row_count == len(recon.checks)
        late = next(c for c in recon.checks if c.status == "late")
        assert f"late {late.delay_s:+.1f} s" in statuses
        assert "missed" in statuses and "extra press" in statuses
        await pilot.press("a")
        await wait_for(pilot, lambda: "segments written" in view.query_one(
            "#history-message").content, 10, "the accept")
        manifest = json.loads((demo_copy / "manifest.json").read_text("utf-8"))
        # the manifest keeps device seconds: the proposal's times from the first sample, plus
        # the device clock there
        assert [(m["name"], round(m["t"], 6)) for m in manifest["laps"][0]["segments"]] == [
            (n, round(t + lap.record_t0, 6)) for n, t in recon.accepted]
        assert lap.record_t0 == pytest.approx(1.873)
        assert manifest["segments_marked"]["1"] == marks_before
        assert manifest["laps"][1]["segments"] != []  # the other laps keep their marks
        # the proposal read again: now every boundary has its mark, on time
        await wait_for(pilot, lambda: view.events is not None and view.events.reconciliation
                       .count("ok") == len(recon.accepted), 60, "the checks against the new marks")
        await pilot.press("right_square_bracket")  # the next lap
        await wait_for(pilot, lambda: view.events is not None and view.events.lap.lap == 2, 60,
                       "lap 2 read")
        await pilot.pause()
        assert "lap 2 20 km/h  MTVV z" in "\n".join(screen_lines(app))
        await pilot.press("escape")
        await wait_for(pilot, lambda: app.screen is recordings, 5, "back to the recordings")
        await wait_for(pilot, lambda: recordings.query_one("#laps").row_count >= 1
                       + len(recon.accepted), 10, "the lap's new segments listed")


async def test_reports_h_opens_the_lap_history_of_the_first_lap(options, recorded):
    folder = recorded()
    app = TuktukApp(options)
    async with app.run_test(size=(80, 24)) as pilot:
        app.push_screen(ReportsScreen(folder))
        await pilot.pause()
        reports = app.screen
        await wait_for(pilot, lambda: reports.report is not None, 60, "the report")
        await pilot.press("h")
        await wait_for(pilot, lambda: isinstance(app.screen, LapHistoryScreen)
                       and app.screen.events is not None, 60, "lap 1 read")
        text = "\n".join(screen_lines(app))
        assert "lap 1 30 km/h  MTVV z" in text, text
        # three marks, none where the replay's straight road shows a boundary: one found
        # segment from the lap's start, its mark ok, the two others extra presses
        assert "marks: 1 ok, 0 late, 0 early, 0 missed, 2 extra" in text, text
        await pilot.press("right_square_bracket")
        assert "only one lap" in str(app.screen.query_one("#history-message").content)


def test_tmux_lap_history_fits_80x24(recordings):
    require_tool("tmux")
    shutil.copytree(DEMO, recordings / DEMO.name)
    tuktuk = Path(sys.executable).with_name("tuktuk")
    session = f"tuktuk-history-{os.getpid()}"
    tmux = ["tmux", "-L", session]

    def screen() -> str:
        return subprocess.run(tmux + ["capture-pane", "-p", "-t", session], capture_output=True,
                              text=True).stdout

    try:
        subprocess.run(tmux + ["new-session", "-d", "-s", session, "-x", "80", "-y", "24",
                               f"env TERM=xterm-256color {tuktuk} --recordings {recordings}"],
                       check=True)
        wait_until(lambda: "Detected ports" in screen(), timeout=30, what="the connect screen",
                   shows=screen, poll_s=0.2)
        subprocess.run(tmux + ["send-keys", "-t", session, "o"], check=True)
        wait_until(lambda: DEMO.name in screen(), timeout=30, what="the recordings list",
                   shows=screen, poll_s=0.2)
        subprocess.run(tmux + ["send-keys", "-t", session, "h"], check=True)
        wait_until(lambda: "MTVV z" in screen() and "marks:" in screen(), timeout=90,
                   what="lap 1's chart and checks", shows=screen, poll_s=0.5)
        rows = screen().splitlines()
        assert len(rows) <= 24 and all(len(r) <= 80 for r in rows)
        text = "\n".join(rows)
        assert KEY in text and "Accept segments" in text, text
        top = next(i for i, r in enumerate(rows) if "MTVV z" in r)
        bottom = next(i for i, r in enumerate(rows) if KEY in r)
        assert bottom - top >= 10, text  # the chart keeps ten rows at 80×24
    finally:
        subprocess.run(tmux + ["kill-server"], capture_output=True)
