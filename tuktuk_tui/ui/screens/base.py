"""The base of screens that run thread workers: forwards worker state to the app.

``Worker.StateChanged`` does not bubble (it goes to the node that started the worker), so each
such screen hands it to :meth:`tuktuk_tui.ui.app.TuktukApp.worker_state_changed`, the one place
where worker failures become a notification.
"""

from __future__ import annotations

from textual.screen import Screen
from textual.worker import Worker

__all__ = ["WorkerScreen"]


class WorkerScreen(Screen[None]):
    """A screen whose workers' failures are handled by the app in one place."""

    def on_worker_state_changed(self, event: Worker.StateChanged) -> None:
        """Forward to the app."""
        self.app.worker_state_changed(event)

    def worker_failed(self, worker: Worker, error: BaseException) -> None:
        """Called by the app after it notified; screens show the error where it belongs."""
