"""The app's compare view: the recordings' differences rendered from a worker, keys n and
escape, test checks and labels shown as text (never as markup)."""

from __future__ import annotations


from textual.widgets import DataTable, Label, Static

from tuktuk_tui.ui.app import AppOptions, TuktukApp
from tuktuk_tui.ui.screens.compare import COLUMNS, CompareScreen
from tuktuk_tui.ui.screens.recordings import RecordingsScreen

from tests.support import wait_for

from .conftest import PAIRED_SEEDS


async def test_compare_view_shows_verdicts_and_steps(study, tmp_path):
    soft, hard = study["paired"][PAIRED_SEEDS[0]]
    other = study["paired"][PAIRED_SEEDS[1]][1]
    app = TuktukApp(AppOptions(recordings_dir=study["root"], disk_free=lambda _p: 10 ** 10))
    async with app.run_test(size=(80, 24)) as pilot:
        screen = CompareScreen([soft, hard, other], n_boot=300)
        await app.push_screen(screen)
        await wait_for(pilot, lambda: screen.result is not None, 120.0, what="the comparison")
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
        await wait_for(pilot, lambda: app.screen is not screen, 120.0, what="back")


async def test_compare_view_says_why_it_could_not_compare(study, tmp_path):
    soft = study["paired"][PAIRED_SEEDS[0]][0]
    app = TuktukApp(AppOptions(recordings_dir=study["root"], disk_free=lambda _p: 10 ** 10))
    async with app.run_test(size=(80, 24)) as pilot:
        screen = CompareScreen([soft, tmp_path / "[b]gone"], n_boot=300)
        await app.push_screen(screen)
        message = screen.query_one("#compare-message", Label)
        await wait_for(pilot, lambda: "could not compare" in str(message.render()), 120.0, what="error")
        # The path's brackets are shown as typed, not taken as markup.
        assert "[b]gone" in str(message.render())


async def test_recordings_list_marks_two_and_compares_them(study):
    soft, hard = study["paired"][PAIRED_SEEDS[0]]
    app = TuktukApp(AppOptions(recordings_dir=study["root"], disk_free=lambda _p: 10 ** 10))
    async with app.run_test(size=(80, 24)) as pilot:
        screen = RecordingsScreen(study["root"])
        await app.push_screen(screen)
        await wait_for(pilot, lambda: screen.sessions, 120.0, what="the sessions")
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
        await wait_for(pilot, lambda: isinstance(app.screen, CompareScreen), 120.0, what="the compare view")
        assert app.screen.paths[:2] == [soft, hard]


async def test_recordings_list_filters_by_the_catalog(study, catalog):
    soft = study["paired"][PAIRED_SEEDS[0]][0]
    app = TuktukApp(AppOptions(recordings_dir=study["root"], disk_free=lambda _p: 10 ** 10))
    async with app.run_test(size=(80, 24)) as pilot:
        screen = RecordingsScreen(study["root"])
        await app.push_screen(screen)
        await wait_for(pilot, lambda: len(screen.sessions) == 50, 120.0, what="the 50 sessions")
        await pilot.press("slash")
        await pilot.press(*f"vehicle=SOFT-{PAIRED_SEEDS[0]} catalog={catalog}")
        await pilot.press("enter")
        await wait_for(pilot, lambda: len(screen.sessions) == 1, 120.0, what="the filtered list")
        assert screen.sessions[0][0] == soft
        await pilot.press("slash")
        await pilot.press("enter")  # an empty filter shows every recording again
        await wait_for(pilot, lambda: len(screen.sessions) == 50, 120.0, what="every session again")
