"""The app's compare view: the recordings' differences rendered from a worker, keys n and
escape, test checks and labels shown as text (never as markup)."""

from __future__ import annotations

import time

from textual.widgets import DataTable, Label, Static

from tuktuk_tui.ui.app import AppOptions, TuktukApp
from tuktuk_tui.ui.screens.compare import COLUMNS, CompareScreen
from tuktuk_tui.ui.screens.recordings import RecordingsScreen

from .conftest import PAIRED_SEEDS


async def _wait(pilot, condition, timeout=120.0, what="condition"):
    """Poll between pilot pauses until ``condition()`` holds (the worker runs under load)."""
    deadline = time.monotonic() + timeout
    while not condition():
        assert time.monotonic() < deadline, f"timed out waiting for {what}"
        await pilot.pause(0.1)


async def test_compare_view_shows_verdicts_and_steps(study, tmp_path):
    soft, hard = study["paired"][PAIRED_SEEDS[0]]
    other = study["paired"][PAIRED_SEEDS[1]][1]
    app = TuktukApp(AppOptions(recordings_dir=study["root"], disk_free=lambda _p: 10 ** 10))
    async with app.run_test(size=(80, 24)) as pilot:
        screen = CompareScreen([soft, hard, other], n_boot=300)
        await app.push_screen(screen)
        await _wait(pilot, lambda: screen.result is not None, what="the comparison")
        table = screen.query_one("#compare-table", DataTable)
        assert tuple(str(c.label) for c in table.columns.values()) == COLUMNS
        rows = [[str(c) for c in table.get_row_at(i)] for i in range(table.row_count)]
        a_v = {r[1]: r for r in rows if r[0] == "a_v"}
        assert set(a_v) == {"30", "40", "all"}
        assert all(r[6] == "worse" for r in a_v.values())
        head = str(screen.query_one("#compare-head", Static).render())
        assert "field-hard − field-soft" in head and "1 of 2" in head
        assert "same speeds, segments" in head
        assert "k_s" in str(screen.query_one("#compare-message", Label).render())
        await pilot.press("n")
        assert "2 of 2" in str(screen.query_one("#compare-head", Static).render())
        await pilot.press("escape")
        await _wait(pilot, lambda: app.screen is not screen, what="back")


async def test_compare_view_says_why_it_could_not_compare(study, tmp_path):
    soft = study["paired"][PAIRED_SEEDS[0]][0]
    app = TuktukApp(AppOptions(recordings_dir=study["root"], disk_free=lambda _p: 10 ** 10))
    async with app.run_test(size=(80, 24)) as pilot:
        screen = CompareScreen([soft, tmp_path / "[b]gone"], n_boot=300)
        await app.push_screen(screen)
        message = screen.query_one("#compare-message", Label)
        await _wait(pilot, lambda: "could not compare" in str(message.render()), what="error")
        # The path's brackets are shown as typed, not taken as markup.
        assert "[b]gone" in str(message.render())


async def test_recordings_list_marks_two_and_compares_them(study):
    soft, hard = study["paired"][PAIRED_SEEDS[0]]
    app = TuktukApp(AppOptions(recordings_dir=study["root"], disk_free=lambda _p: 10 ** 10))
    async with app.run_test(size=(80, 24)) as pilot:
        screen = RecordingsScreen(study["root"])
        await app.push_screen(screen)
        await _wait(pilot, lambda: screen.sessions, what="the sessions")
        await pilot.press("c")  # nothing marked: the line says what to do
        assert "mark two or more" in str(screen.query_one("#recordings-message", Label).render())
        table = screen.query_one("#sessions", DataTable)
        for path in (soft, hard):
            row = [p for p, _ in screen.sessions].index(path)
            table.move_cursor(row=row)
            await pilot.press("space")
        assert screen.marked == [soft, hard]
        assert str(table.get_cell_at((row, 0))).startswith("[2] ")  # shown literally
        await pilot.press("c")
        await _wait(pilot, lambda: isinstance(app.screen, CompareScreen), what="the compare view")
        assert app.screen.paths[:2] == [soft, hard]


async def test_recordings_list_filters_by_the_catalog(study, catalog):
    soft = study["paired"][PAIRED_SEEDS[0]][0]
    app = TuktukApp(AppOptions(recordings_dir=study["root"], disk_free=lambda _p: 10 ** 10))
    async with app.run_test(size=(80, 24)) as pilot:
        screen = RecordingsScreen(study["root"])
        await app.push_screen(screen)
        await _wait(pilot, lambda: len(screen.sessions) == 50, what="the 50 sessions")
        await pilot.press("slash")
        await pilot.press(*f"vehicle=SOFT-{PAIRED_SEEDS[0]} catalog={catalog}")
        await pilot.press("enter")
        await _wait(pilot, lambda: len(screen.sessions) == 1, what="the filtered list")
        assert screen.sessions[0][0] == soft
        await pilot.press("slash")
        await pilot.press("enter")  # an empty filter shows every recording again
        await _wait(pilot, lambda: len(screen.sessions) == 50, what="every session again")
