"""The route screen: the segment order of the lap (editable) and the marks of the lap in progress.

``space`` / digits / ``u`` work here as on the live screen; ``[`` and ``]`` move the highlighted
segment earlier or later; ``E`` edits the whole order as one comma-separated line.
"""

from __future__ import annotations

from textual.app import ComposeResult
from textual.binding import Binding
from textual.screen import Screen
from textual.widgets import DataTable, Header, Label

from tuktuk_tui.errors import InputError
from tuktuk_tui.fieldtest.route import RouteTemplate
from tuktuk_tui.safe_text import literal
from tuktuk_tui.ui.widgets.key_footer import KeyFooter

__all__ = ["RouteScreen"]


class RouteScreen(Screen[None]):
    """Segments in driving order with the time each was marked in the open lap."""

    TITLE = "Route"
    BINDINGS = [
        Binding("space", "next_segment", "Next seg", priority=True),
        Binding("u", "undo_mark", "Undo mark"),
        Binding("left_square_bracket", "move(-1)", "Move up"),
        Binding("right_square_bracket", "move(1)", "Move down"),
        Binding("E", "edit_route", "Edit order"),
        Binding("escape,g", "back", "Back"),
        *[Binding(str(n % 10), f"jump_segment({n})", f"Segment {n}", show=False)
          for n in range(1, 11)],
    ]
    """Marking keys as on the live screen, plus order editing."""

    def compose(self) -> ComposeResult:
        """Route name, table, message."""
        yield Header(icon="")
        yield Label("", id="route-line", classes="section-title")
        yield DataTable(id="route", cursor_type="row", zebra_stripes=True)
        yield Label("", id="route-message")
        yield KeyFooter(compact=True)

    def on_mount(self) -> None:
        """Columns and rows."""
        self.query_one(DataTable).add_columns("#", "segment", "marked at (s into lap)")
        self.fill()

    def fill(self) -> None:
        """Rebuild the rows."""
        route: RouteTemplate = self.app.route
        lap = self.app.field_test.open_lap()
        marks: dict[str, float] = {}
        if lap:
            for mark in lap.get("segments", []):
                marks[mark["name"]] = float(mark["t"]) - float(lap["t_start"])
        self.query_one("#route-line", Label).update(literal(
            f"route: {route.name}, {len(route.segments)} segments" +
            ("" if lap else "  (marks appear here during a lap)")))  # fits 80 columns
        table = self.query_one(DataTable)
        cursor = table.cursor_row
        table.clear()
        for number, segment in enumerate(route.segments, start=1):
            at = marks.get(segment)
            table.add_row(str(number), literal(segment), "" if at is None else f"{at:7.1f}")
        if table.row_count:
            table.move_cursor(row=min(max(cursor, 0), table.row_count - 1))

    def _say(self, text: str) -> None:
        self.query_one("#route-message", Label).update(literal(text))

    def _run(self, action, *args) -> None:
        try:
            said = action(*args)
        except InputError as exc:
            said = str(exc)
            self.app.bell()
        self._say(said)
        self.fill()

    def action_next_segment(self) -> None:
        """Mark the next segment now."""
        self._run(self.app.field_test.next_segment)

    def action_jump_segment(self, number: int) -> None:
        """Mark segment ``number`` now."""
        self._run(self.app.field_test.jump_segment, number)

    def action_undo_mark(self) -> None:
        """Remove the last mark."""
        self._run(self.app.field_test.undo_mark)

    def action_move(self, offset: int) -> None:
        """Move the highlighted segment earlier (−1) or later (+1) in the route."""
        table = self.query_one(DataTable)
        route: RouteTemplate = self.app.route
        row = table.cursor_row
        if not (0 <= row < len(route.segments)):
            return
        self.app.route = route.moved(route.segments[row], offset)
        self.fill()
        table.move_cursor(row=max(0, min(len(route.segments) - 1, row + offset)))
        self._say(f"{route.segments[row]} moved")

    def action_edit_route(self) -> None:
        """Edit the segment order as one comma-separated line."""
        from tuktuk_tui.ui.dialogs.prompt import PromptDialog

        def done(text: str | None) -> None:
            if text:
                self.app.route = RouteTemplate.parse(text, name=self.app.route.name)
                self.fill()
                self._say("route changed")

        self.app.push_screen(
            PromptDialog("Route: segments in driving order, comma-separated",
                         self.app.route.describe(), validate=RouteTemplate.parse),
            done,
        )

    def action_back(self) -> None:
        """Back."""
        self.dismiss(None)
