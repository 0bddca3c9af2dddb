"""A one-line text prompt (``ModalScreen[str | None]``) for plans, routes and labels."""

from __future__ import annotations

from typing import Callable

from textual.app import ComposeResult
from textual.binding import Binding
from textual.containers import Vertical
from textual.screen import ModalScreen
from textual.widgets import Input, Label

from tuktuk_tui.errors import InputError
from tuktuk_tui.safe_text import literal

__all__ = ["PromptDialog"]


class PromptDialog(ModalScreen["str | None"]):
    """Edit one line; ``enter`` accepts, ``escape`` cancels (returns ``None``).

    ``validate`` (optional) is called with the text; an :class:`InputError` it raises is shown
    under the field and the dialog stays open, so a typo never closes it nor crashes the app.
    """

    BINDINGS = [Binding("escape", "cancel", "Cancel")]
    """Enter is the Input's own submit."""

    def __init__(self, title: str, value: str = "", *, hint: str = "",
                 validate: Callable[[str], object] | None = None,
                 name: str | None = None, id: str | None = None,
                 classes: str | None = None) -> None:
        super().__init__(name=name, id=id, classes=classes)
        self.title_text = title
        self.value = value
        self.hint = hint
        self.validate = validate

    def compose(self) -> ComposeResult:
        """Title, the field, a hint line and an error line."""
        with Vertical(id="dialog", classes="dialog"):
            yield Label(self.title_text, id="prompt-title")
            yield Input(self.value, id="prompt-input")
            yield Label(self.hint or "enter: accept   escape: cancel", id="prompt-hint")
            yield Label("", id="prompt-error", classes="error")

    def on_input_submitted(self, event: Input.Submitted) -> None:
        """Validate and close with the text."""
        event.stop()
        text = event.value.strip()
        if self.validate is not None:
            try:
                self.validate(text)
            except InputError as exc:
                self.query_one("#prompt-error", Label).update(literal(exc))
                return
        self.dismiss(text)

    def action_cancel(self) -> None:
        """Close without a value."""
        self.dismiss(None)
