"""The reports view's ``w`` never writes through a link out of the recording (as tuktuk report)."""

from __future__ import annotations

from tuktuk_tui.ui.app import TuktukApp
from tuktuk_tui.ui.screens.reports import ReportsScreen

from tests.support import wait_for


def _message(screen) -> str:
    return str(screen.query_one("#report-message").render())


async def test_w_refuses_a_report_link_pointing_outside(options, recorded, tmp_path):
    folder = recorded()
    elsewhere = tmp_path / "elsewhere"
    elsewhere.mkdir()
    (elsewhere / "thesis.md").write_text("years of work\n")
    options.open_recording = folder
    app = TuktukApp(options)
    async with app.run_test(size=(80, 24)) as pilot:
        await wait_for(pilot, lambda: isinstance(app.screen, ReportsScreen), 10, "the reports")
        screen = app.screen
        await wait_for(pilot, lambda: screen.report is not None, 90, "the report")
        (folder / "report").symlink_to(elsewhere, target_is_directory=True)
        await pilot.press("w")
        await wait_for(pilot, lambda: "could not write" in _message(screen), 30,
                       "the refusal", shows=lambda: _message(screen))
        said = _message(screen)
        assert "report links outside the recording" in said and "\n" not in said.strip()
    assert sorted(p.name for p in elsewhere.iterdir()) == ["thesis.md"]
    assert (elsewhere / "thesis.md").read_text() == "years of work\n"
    assert (folder / "report").is_symlink()  # the link itself is left as it was


async def test_a_recording_with_a_link_out_is_not_reported(options, recorded, tmp_path):
    folder = recorded()
    other = tmp_path / "other.csv"
    other.write_text("seq,t_s\n")
    (folder / "extra.csv").symlink_to(other)
    options.open_recording = folder
    app = TuktukApp(options)
    async with app.run_test(size=(80, 24)) as pilot:
        await wait_for(pilot, lambda: isinstance(app.screen, ReportsScreen), 10, "the reports")
        screen = app.screen
        await wait_for(pilot, lambda: "could not build" in _message(screen), 60, "the refusal",
                       shows=lambda: _message(screen))
        assert "extra.csv links outside the recording" in _message(screen)
