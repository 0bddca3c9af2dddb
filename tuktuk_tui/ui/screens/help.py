"""The help screen: every key of the screen underneath, plus the app's own, in one table."""

from __future__ import annotations

from textual.app import ComposeResult
from textual.binding import Binding
from textual.containers import VerticalScroll
from textual.screen import ModalScreen, Screen
from textual.widgets import DataTable, Label

__all__ = ["HelpScreen", "key_rows"]

_INTRO = (
    "tuktuk records tuk-tuk ride-comfort laps. Every action is one key; the footer lists the "
    "keys of this screen and ctrl+p searches them. Marks and laps are saved at once; u undoes "
    "the last segment mark."
)


def key_rows(screen: Screen) -> list[tuple[str, str]]:
    """``(key, description)`` for every described binding active on ``screen``: the keys
    tuktuk's screen defines first, then the app's, then Textual's own (focus, copy) and the
    focused widget's (a table's cursor keys filled the first page of the help at 80×24)."""
    rows: list[tuple[int, str, str]] = []
    seen: set[tuple[str, str]] = set()
    own = {(b.action, b.description) for cls in type(screen).__mro__
           if cls.__module__.startswith("tuktuk_tui") for b in vars(cls).get("BINDINGS", ())
           if isinstance(b, Binding)}
    for _key, active in screen.active_bindings.items():
        binding = active.binding
        if not binding.description or (binding.action, binding.description) in seen:
            continue
        seen.add((binding.action, binding.description))
        rank = 0 if (binding.action, binding.description) in own else (
            1 if active.node is screen.app else 2)
        rows.append((rank, screen.app.get_key_display(binding), binding.description))
    rows.sort(key=lambda row: row[0])  # stable: each group keeps its binding order
    return [(key, description) for _rank, key, description in rows]


class HelpScreen(ModalScreen[None]):
    """Keys of the screen it was opened from; ``escape`` (or ``?``) closes it."""

    BINDINGS = [
        Binding("escape,question_mark,q,f1", "close", "Close"),
    ]
    """Any of the usual keys closes the help."""

    def __init__(self, under: Screen, *, name: str | None = None, id: str | None = None,
                 classes: str | None = None) -> None:
        super().__init__(name=name, id=id, classes=classes)
        self.under = under

    def compose(self) -> ComposeResult:
        """Intro, then the key table."""
        with VerticalScroll(id="dialog", classes="dialog help"):
            yield Label(f"[b]Keys: {self.under.title or type(self.under).__name__}[/]",
                        id="help-title")
            yield Label(_INTRO, id="help-intro")
            yield DataTable(id="help-keys", show_cursor=False, zebra_stripes=True)

    def on_mount(self) -> None:
        """Fill the table from the screen underneath."""
        table = self.query_one(DataTable)
        table.add_columns("key", "action")
        for key, description in key_rows(self.under):
            table.add_row(key, description)
        # The dialog scrolls, not the table (whose height is all its rows): at 80x24 the keys
        # go on below the first page, and up/down/page keys must reach them from the start.
        table.can_focus = False
        self.query_one(VerticalScroll).focus()

    def action_close(self) -> None:
        """Back to the screen underneath."""
        self.dismiss(None)
