"""The test-plan screen: the planned laps, which are done, and the keys to drive the next one.

The paper's matrix is the default (20/30/40 km/h × 2 runs × 700 m); ``E`` edits it as one line.
Done/pending comes from the session's manifest (through the app's field test), so it survives
a restart; ``l`` and ``e`` are the field test's actions, as on the live screen.
"""

from __future__ import annotations

from textual.app import ComposeResult
from textual.binding import Binding
from textual.screen import Screen
from textual.widgets import DataTable, Header, Label

from tuktuk_tui.errors import InputError
from tuktuk_tui.fieldtest.plan import TestPlan
from tuktuk_tui.safe_text import literal
from tuktuk_tui.ui.widgets.key_footer import KeyFooter

__all__ = ["PlanScreen"]


class PlanScreen(Screen[None]):
    """Table of planned laps with their state and timing verdict."""

    TITLE = "Test plan"
    BINDINGS = [
        Binding("l", "start_lap", "Lap start"),
        Binding("e", "end_lap", "Lap end"),
        Binding("E", "edit_plan", "Edit plan"),
        Binding("escape,p", "back", "Back"),
    ]
    """``l`` (or ``enter``) drives the highlighted lap, the next one to drive when the screen
    opens, a done or off-time one to repeat it; ``e`` ends it; ``E`` (shift+e) edits the plan."""

    def compose(self) -> ComposeResult:
        """Plan line, table, message."""
        yield Header(icon="")
        yield Label("", id="plan-line", classes="section-title")
        yield DataTable(id="plan", cursor_type="row", zebra_stripes=True)
        yield Label("", id="plan-message")
        yield KeyFooter(compact=True)

    def on_mount(self) -> None:
        """Columns and rows; refreshed every second while a lap runs (the timer)."""
        table = self.query_one(DataTable)
        table.add_columns("#", "lap", "expected", "state", "duration", "timing")
        self.fill(follow=True)
        self.set_interval(1.0, self.fill)

    def fill(self, follow: bool = False) -> None:
        """Rebuild the rows from the plan and the session's laps; ``follow`` highlights the
        next lap to drive."""
        field = self.app.field_test
        plan: TestPlan = field.plan
        laps = field.laps()
        open_lap = field.open_lap()
        self.query_one("#plan-line", Label).update(literal(f"plan: {plan.describe()}"))
        table = self.query_one(DataTable)
        cursor = table.cursor_row
        table.clear()
        next_pending = plan.next_pending(laps)
        if follow and next_pending is not None:
            cursor = plan.laps.index(next_pending)  # the lap to drive next is highlighted
        for i, state in enumerate(plan.states(laps), start=1):
            if open_lap is not None and state.lap_id == open_lap.get("id"):
                status = "DRIVING"
            elif state.done:
                status = "done"
            elif state.to_repeat:
                status = "to repeat"
            elif state.planned == next_pending:
                status = "next"
            else:
                status = "pending"
            timing = state.timing
            verdict = ""
            if timing is not None:
                verdict = f"{timing.deviation:+.0%}" + (" OFF >10 %" if timing.off else " ok")
            table.add_row(
                str(i), state.planned.label, f"{state.planned.expected_s:.0f} s", status,
                "" if state.duration_s is None else f"{state.duration_s:.1f} s", verdict,
            )
        if table.row_count:
            table.move_cursor(row=min(cursor, table.row_count - 1))

    def action_start_lap(self) -> None:
        """Start the highlighted lap (a done or off-time one is driven again); the next
        pending one when nothing is highlighted."""
        self.action_start_highlighted()

    def action_start_highlighted(self) -> None:
        """Start the lap of the highlighted row (repeat a lap: highlight it, press l)."""
        table = self.query_one(DataTable)
        laps = self.app.field_test.plan.laps
        row = table.cursor_row
        planned = laps[row] if 0 <= row < len(laps) and table.row_count else None
        self._run(lambda: self.app.field_test.start_lap(planned))

    def action_end_lap(self) -> None:
        """End the running lap."""
        self._run(self.app.field_test.end_lap)

    def _run(self, action) -> None:
        try:
            said = action()
        except InputError as exc:
            said = str(exc)
            self.app.bell()
        self.query_one("#plan-message", Label).update(literal(said))
        self.fill(follow=True)

    def on_data_table_row_selected(self, event: DataTable.RowSelected) -> None:
        """``enter`` on a row drives that lap."""
        event.stop()
        self.action_start_highlighted()

    def action_edit_plan(self) -> None:
        """Edit the plan as one line, e.g. ``20 30 40 x2 700m``."""
        from tuktuk_tui.ui.dialogs.prompt import PromptDialog

        def done(text: str | None) -> None:
            if text:
                self.app.plan = TestPlan.parse(text)
                self.query_one("#plan-message", Label).update("plan changed")
                self.fill()

        self.app.push_screen(
            PromptDialog("Test plan: speeds (km/h), xRUNS, DISTANCEm", self.app.plan.describe(),
                         hint="e.g. 20 30 40 x2 700m   enter: accept   escape: cancel",
                         validate=TestPlan.parse),
            done,
        )

    def action_back(self) -> None:
        """Back to the previous screen."""
        self.dismiss(None)
