"""The app at 80×24: panels keep their last line, the footer shows the main keys, help and
palette list them, tables are not cut mid-cell, and a relabel of the recording in progress is
kept by the live session."""

from __future__ import annotations

import json

from textual.content import Content

from tuktuk_tui.ui.app import TuktukApp
from tuktuk_tui.ui.screens.connect import ConnectScreen
from tuktuk_tui.ui.screens.help import HelpScreen
from tuktuk_tui.ui.screens.live import LiveScreen
from tuktuk_tui.ui.screens.recordings import RecordingsScreen
from tuktuk_tui.ui.screens.reports import ReportsScreen
from tuktuk_tui.ui.widgets.key_footer import KeyFooter

from tests.support import wait_for
from tests.support.screen import screen_lines


def _footer_keys(screen) -> list[str]:
    return [k.description for k in screen.query_one(KeyFooter).children if k.display]


async def test_live_side_panels_keep_every_line_while_recording(options, replay_feed):
    app = TuktukApp(options)
    feed = replay_feed()
    async with app.run_test(size=(80, 24)) as pilot:
        app.push_screen(LiveScreen("replay://seed-1", feed=feed))
        await pilot.pause()
        live = app.screen
        await pilot.press("l")  # recording starts: "● REC" and a dated folder name
        await pilot.pause()
        live.redraw()
        await pilot.pause()
        lines = screen_lines(app)
        text = "\n".join(lines)
        assert feed.session.path.name in text
        # the recording panel's last line (it was pushed out by the wrapped session name)
        assert "free disk 11.5 GB" in text, text
        # the lap panel's last line and the gauge's scale (lost when a label wrapped)
        assert "next straight 1" in text, text
        assert any("┃" in line and "━" in line for line in lines), text
        assert any(".315" in line and "2.5" in line for line in lines), text
        await pilot.press("space")
        feed.acquisition.advance(2)
        await pilot.press("e")
        assert len(live.message) <= 80  # the lap-end line, warning included, is not cut


async def test_main_keys_are_in_the_footer_and_first_in_the_help(options, recorded):
    recorded()
    options.list_ports = lambda: []
    app = TuktukApp(options)
    async with app.run_test(size=(80, 24)) as pilot:
        assert isinstance(app.screen, ConnectScreen)
        assert "Connect" in _footer_keys(app.screen)  # enter, though the ports table has focus
        await pilot.press("o")
        screen = app.screen
        assert isinstance(screen, RecordingsScreen)
        await wait_for(pilot, lambda: screen.query_one("#sessions").row_count == 1, 5, "the list")
        keys = {k.description: k.key_display for k in screen.query_one(KeyFooter).children}
        assert "Open report" in keys and keys["Delete"] == "D"
        await pilot.press("question_mark")
        assert isinstance(app.screen, HelpScreen)
        table = app.screen.query_one("#help-keys")
        actions = [table.get_row_at(i)[1] for i in range(table.row_count)]
        assert actions[0] == "Open report", actions
        assert actions.index("Delete") < actions.index("Cursor up")  # screen keys before the table's
        await pilot.press("escape")
        await pilot.press("enter")  # enter on the focused sessions table opens the reports
        await wait_for(pilot, lambda: isinstance(app.screen, ReportsScreen), 5, "the reports view")


async def test_palette_titles_show_their_key(options, replay_feed):
    app = TuktukApp(options)
    async with app.run_test(size=(80, 24)) as pilot:
        app.push_screen(LiveScreen("replay", feed=replay_feed()))
        await pilot.pause()
        titles = [c.title for c in app.get_system_commands(app.screen)]
        assert "Lap start (l)" in titles
        for title in titles:  # the palette renders titles as markup: nothing may vanish
            assert Content.from_markup(title).plain == title, title


async def test_report_tables_fit_80_columns(options, recorded):
    folder = recorded()
    app = TuktukApp(options)
    async with app.run_test(size=(80, 24)) as pilot:
        app.push_screen(ReportsScreen(folder))
        screen = app.screen
        await wait_for(pilot, lambda: screen.report is not None, 60, "the report")
        await pilot.pause()
        comfort = screen.query_one("#comfort-table")
        assert comfort.get_row_at(0)[0] == "all"  # the whole recording's row says so
        assert "a_w z" in [str(c.label) for c in comfort.columns.values()]
        for name in ("comfort", "modal", "tuning"):
            await pilot.press(name[0])
            await pilot.pause()
            table = screen.query_one(f"#{name}-table")
            # every column drawn fits: nothing cut mid-label at the right edge
            assert table.virtual_size.width <= table.size.width, name
        method = screen.query_one("#tuning-text")  # the tuning tab is active: laid out
        assert method.size.height >= method.get_content_height(app.size, app.size,
                                                               method.size.width)
        labels = [str(c.label) for c in screen.query_one("#modal-table").columns.values()]
        assert labels[:2] == ["mode", "model"] and "verdict" in labels
        tuning = [str(c.label) for c in screen.query_one("#tuning-table").columns.values()]
        assert tuning[3:7] == ["a_v orig", "label orig", "a_v rec", "label rec"]


async def test_relabel_and_delete_of_the_recording_in_progress(options, replay_feed):
    app = TuktukApp(options)
    feed = replay_feed()
    async with app.run_test(size=(80, 24)) as pilot:
        app.push_screen(LiveScreen("replay://seed-1", feed=feed))
        await pilot.pause()
        await pilot.press("l")
        feed.acquisition.advance(3)
        await pilot.press("e")
        folder = feed.session.path
        await pilot.press("o")
        screen = app.screen
        await wait_for(pilot, lambda: screen.query_one("#sessions").row_count == 1, 5, "the list")
        await pilot.press("tab", "n")
        await pilot.press("ctrl+a", "ctrl+k", *"40 2", "enter")
        await pilot.pause()
        assert "is now 40 km/h run 2" in str(screen.query_one("#recordings-message").render())
        await pilot.press("D")  # refused while it records: no dialog, the folder stays
        assert app.screen is screen and folder.exists()
        assert "still recording" in str(screen.query_one("#recordings-message").render())
        await pilot.press("escape")
        assert feed.laps()[0]["speed_kmh"] == 40.0  # the live screen's cached laps follow
        feed.acquisition.advance(1)
        await pilot.press("l")  # the live session saves its manifest again
        laps = json.loads((folder / "manifest.json").read_text())["laps"]
        assert (laps[0]["speed_kmh"], laps[0]["run"]) == (40.0, 2)  # the relabel was kept
        assert len(laps) == 2


async def test_traces_draw_both_envelopes_without_plotext(options):
    import numpy as np

    from tuktuk_tui.ui.widgets.trace_plot import TracePlot

    app = TuktukApp(options)
    async with app.run_test(size=(80, 24)) as pilot:
        app.push_screen(LiveScreen("replay://none"))
        await pilot.pause()
        traces = app.screen.query_one(TracePlot)
        t = np.arange(2500) / 250.0
        seat = np.zeros((2500, 3))
        diff = np.zeros((2500, 3))
        seat[:, 2] = 9.80665 + 1.0 * np.sin(2 * np.pi * 1.0 * t)  # ±1 m/s² body motion
        diff[:, 2] = 9.80665 + 8.0 * np.sin(2 * np.pi * 10.0 * t)  # ±8 m/s² wheel hop
        traces.show(t, seat, diff)
        text = traces.render()
        lines = text.plain.split("\n")
        assert len(lines) == traces.content_size.height  # title, plot rows, time axis
        assert "seat" in lines[0] and "diff" in lines[0]
        # the seat's own scale on top (±1), the differential's at the bottom (±8)
        assert lines[1].lstrip().startswith("1┤") and lines[-2].lstrip().startswith("-8┤")
        assert lines[-1].strip().startswith("-10.0 s") and lines[-1].rstrip().endswith("0")
        primary = app.theme_variables["primary"]
        accent = app.theme_variables["accent"]
        styles = {str(span.style) for span in text.spans}
        assert any(primary in s for s in styles) and any(accent in s for s in styles)
        # the wheel's envelope fills its panel's height in every column (10 Hz in 0.2 s bins)
        plot_rows = [line[6:] for line in lines[-4:-1]]  # the differential's 3 rows at 80x24
        assert all(row.strip(" ") == row for row in plot_rows) and all(" " not in r for r in plot_rows)
        assert traces.last_t == t[-1]


async def test_tuning_method_is_shown_whole_at_120x40(options, recorded):
    folder = recorded()
    app = TuktukApp(options)
    async with app.run_test(size=(120, 40)) as pilot:
        app.push_screen(ReportsScreen(folder))
        screen = app.screen
        await wait_for(pilot, lambda: screen.report is not None, 60, "the report")
        await pilot.press("t")
        await pilot.pause()
        method = screen.query_one("#tuning-text")
        needed = method.get_content_height(app.size, app.size, method.size.width)
        assert needed > 3 and method.size.height >= needed  # was cut to 3 rows (max-height 60 %)
