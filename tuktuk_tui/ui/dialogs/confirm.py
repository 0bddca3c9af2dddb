"""A yes/no confirmation dialog (``ModalScreen[bool]``), e.g. before deleting a recording."""

from __future__ import annotations

from textual.app import ComposeResult
from textual.binding import Binding
from textual.containers import Vertical
from textual.screen import ModalScreen
from textual.widgets import Label

__all__ = ["ConfirmDialog"]


class ConfirmDialog(ModalScreen[bool]):
    """Ask one question; ``y`` answers True, ``n`` or ``escape`` False."""

    BINDINGS = [
        Binding("y", "answer(True)", "Yes"),
        Binding("n", "answer(False)", "No"),
        Binding("escape", "answer(False)", "Cancel", show=False),
    ]
    """One key each; nothing is deleted unless ``y`` is pressed."""

    def __init__(self, question: str, *, name: str | None = None, id: str | None = None,
                 classes: str | None = None) -> None:
        super().__init__(name=name, id=id, classes=classes)
        self.question = question

    def compose(self) -> ComposeResult:
        """The question and the two keys."""
        with Vertical(id="dialog", classes="dialog"):
            yield Label(self.question, id="question")
            yield Label("[b]y[/] yes    [b]n[/] no", id="keys")

    def action_answer(self, answer: bool) -> None:
        """Close with the answer."""
        self.dismiss(answer)
