"""Recordings screen (list, laps, relabel, rename, export CSV, delete with confirmation) and
the reports view (workers with progress; comfort matrix, spectra, modal, tuning tabs)."""

from __future__ import annotations

import json

from textual.widgets import TabbedContent

from tuktuk_tui.ui.app import TuktukApp
from tuktuk_tui.ui.screens.recordings import RecordingsScreen
from tuktuk_tui.ui.screens.reports import ReportsScreen

from tests.support import wait_for


async def test_recordings_relabel_rename_export_delete(options, recorded):
    folder = recorded()
    app = TuktukApp(options)
    async with app.run_test(size=(80, 24)) as pilot:
        await pilot.press("o")
        screen = app.screen
        assert isinstance(screen, RecordingsScreen)
        sessions = screen.query_one("#sessions")
        await wait_for(pilot, lambda: sessions.row_count == 1, 5, "the session list")
        laps = screen.query_one("#laps")
        assert laps.row_count == 4  # the lap and its three segments
        assert laps.get_row_at(2)[3] == "left curve 1"

        await pilot.press("tab")  # into the laps table, lap row highlighted
        await pilot.press("n")
        await pilot.press("ctrl+a", "ctrl+k", *"40 2", "enter")
        await pilot.pause()
        manifest = json.loads((folder / "manifest.json").read_text())
        assert (manifest["laps"][0]["speed_kmh"], manifest["laps"][0]["run"]) == (40.0, 2)

        await pilot.press("down", "down")  # segment "left curve 1"
        await pilot.press("m")
        await pilot.press("ctrl+a", "ctrl+k", *"left curve A", "enter")
        await pilot.pause()
        manifest = json.loads((folder / "manifest.json").read_text())
        assert manifest["laps"][0]["segments"][1]["name"] == "left curve A"

        await pilot.press("x")
        out = options.recordings_dir / "exports" / f"{folder.name}.csv"
        await wait_for(pilot, out.exists, 10, "the CSV export")
        lines = out.read_text().splitlines()
        assert lines[0].endswith(",lap,segment") and len(lines) == 1 + 3 * 3333  # recorded from the lap start: 3 × 13.33 s
        assert any(line.endswith(",1,left curve A") for line in lines[:200] + lines[5000:6000])

        await pilot.press("D")
        await pilot.press("n")
        assert folder.exists() and "nothing deleted" in str(screen.query_one("#recordings-message").render())
        await pilot.press("D")
        await pilot.press("y")
        await pilot.pause()
        assert not folder.exists()
        await wait_for(pilot, lambda: sessions.row_count == 0, 5, "the emptied list")
        await pilot.press("n")  # nothing highlighted: a message, no crash
        assert app.screen is screen


async def test_reports_view_renders_the_report_objects(options, recorded):
    folder = recorded(seconds=45.0)
    app = TuktukApp(options)
    async with app.run_test(size=(80, 24)) as pilot:
        await pilot.press("o")
        await wait_for(pilot, lambda: app.screen.query_one("#sessions").row_count == 1, 5, "list")
        await pilot.press("enter")
        reports = app.screen
        assert isinstance(reports, ReportsScreen) and reports.path == folder
        await wait_for(pilot, lambda: reports.report is not None, 60, "the report worker")
        comfort = reports.query_one("#comfort-table")
        columns = [str(c.label) for c in comfort.columns.values()]
        assert columns[:4] == ["lap", "km/h", "run", "segment"] and "label" in columns
        segments = {comfort.get_row_at(i)[3] for i in range(comfort.row_count)}
        assert {"straight 1", "left curve 1", "straight 2"} <= segments
        report_row = next(r for r in reports.report.comfort.rows if r.segment == "left curve 1")
        shown = next(comfort.get_row_at(i) for i in range(comfort.row_count)
                     if comfort.get_row_at(i)[3] == "left curve 1")
        # rendered, not recomputed; the label beside the a_v it was read from
        assert columns[4:6] == ["a_v", "label"]
        assert shown[4] == f"{report_row.a_v.value:.3g}"
        assert shown[5] in (report_row.label, report_row.label.replace("uncomfortable", "uncomf."))
        tabs = reports.query_one(TabbedContent)
        for key, tab in (("s", "spectra"), ("m", "modal"), ("t", "tuning"), ("i", "quality"),
                         ("c", "comfort")):
            await pilot.press(key)
            assert tabs.active == tab
        await pilot.press("n")
        assert tabs.active == "spectra"
        assert "sprung" in reports.query_one("#report-spectrum").caption
        await pilot.press("escape")
        assert isinstance(app.screen, RecordingsScreen)


async def test_reports_view_of_a_broken_folder_says_why(options, tmp_path):
    broken = tmp_path / "not-a-recording"
    broken.mkdir()
    app = TuktukApp(options)
    async with app.run_test(size=(80, 24)) as pilot:
        app.push_screen(ReportsScreen(broken))
        await pilot.pause()
        screen = app.screen
        await wait_for(pilot, lambda: "could not build" in str(screen.query_one("#report-message").render()),
                       20, "the failure message")
        await pilot.press("s", "w", "n")  # keys on an empty report: messages, no crash
        assert app.screen is screen


async def test_open_option_starts_on_the_reports_view(options, recorded):
    folder = recorded(seconds=15.0)
    options.open_recording = folder
    app = TuktukApp(options)
    async with app.run_test(size=(80, 24)) as pilot:
        await pilot.pause()
        assert isinstance(app.screen, ReportsScreen) and app.screen.path == folder
        await wait_for(pilot, lambda: app.screen.report is not None, 60, "the report")
        await pilot.press("escape")
        assert type(app.screen).__name__ == "ConnectScreen"
