"""One lap's time history and the segments its motion shows, with the helper's marks checked.

Opened from the reports view (``h``) and the recordings view (``h`` on a lap row). A thread
worker reads the lap along the road commands' path
(:func:`tuktuk_tui.recording.road_events.road_events`: the 1 s running r.m.s. and VDV, the
shocks, :func:`analysis.segmentation.find_segments` + ``reconcile``); this screen only shows
them: the chart (:class:`~tuktuk_tui.ui.widgets.time_history_plot.TimeHistoryPlot`) and a table
of the proposed segments, each with the mark that belongs to it and its check (ok, late /
early by more than 1 s, missed), then the extra presses. ``a`` accepts the proposal: the lap's
segments become the proposed ones and the helper's marks are kept in the manifest under
``segments_marked`` (:func:`~tuktuk_tui.recording.road_events.accept_segments`).
"""

from __future__ import annotations

from pathlib import Path
from typing import Callable

from textual import work
from textual.app import ComposeResult
from textual.binding import Binding
from textual.message import Message
from textual.widgets import DataTable, Header, Label

from tuktuk_tui.errors import InputError
from tuktuk_tui.safe_text import literal
from tuktuk_tui.ui.screens.base import WorkerScreen
from tuktuk_tui.ui.widgets.key_footer import KeyFooter
from tuktuk_tui.ui.widgets.time_history_plot import TimeHistoryPlot, picture_of

__all__ = ["LapHistoryScreen", "proposal_rows"]


def proposal_rows(events) -> list[tuple[str, str, str, str, str]]:
    """The table's rows: (from s, found, mark, check, mark s), times from the lap's start.

    One row per proposed segment (its mark and check when the lap has marks), then one per
    extra press.
    """
    t0 = events.lap.t0
    recon = events.reconciliation
    checks = {} if recon is None else {c.boundary_t: c for c in recon.checks
                                       if c.boundary_t is not None}
    rows = []
    for s in events.proposal.segments:
        c = checks.get(s.t_start)
        mark = "" if c is None or c.mark_name is None else c.mark_name
        status = "" if c is None else c.status
        if c is not None and c.delay_s is not None and c.status != "ok":
            status += f" {c.delay_s:+.1f} s"
        rows.append((f"{s.t_start - t0:.1f}", s.label, mark, status,
                     "" if c is None or c.mark_t is None else f"{c.mark_t - t0:.1f}"))
    for c in () if recon is None else recon.checks:
        if c.status == "extra":
            rows.append(("", "(no boundary)", c.mark_name or "", "extra press",
                         f"{c.mark_t - t0:.1f}"))
    return rows


class LapHistoryScreen(WorkerScreen):
    """Time history chart above, the segment proposal below; ``a`` accepts it."""

    TITLE = "Lap history"
    BINDINGS = [
        Binding("a", "accept", "Accept segments"),
        Binding("right_square_bracket", "lap(1)", "Next lap"),
        Binding("left_square_bracket", "lap(-1)", "Prev lap"),
        Binding("escape", "back", "Back"),
    ]
    """``a`` writes the proposal into the manifest; ``[`` / ``]`` step through the laps."""

    DEFAULT_CSS = """
    LapHistoryScreen #history-plot { height: 1fr; min-height: 10; }
    LapHistoryScreen #proposal { height: 7; }
    LapHistoryScreen #history-message { height: 1; color: $warning; text-style: bold; }
    """

    class Loaded(Message):
        """The worker's :class:`~tuktuk_tui.recording.road_events.LapEvents`."""

        def __init__(self, events) -> None:
            super().__init__()
            self.events = events

    def __init__(self, path: Path | str, lap_ids: list[int], lap_id: int | None = None, *,
                 session_for: Callable[[Path], object] | None = None,
                 name: str | None = None, id: str | None = None,
                 classes: str | None = None) -> None:
        super().__init__(name=name, id=id, classes=classes)
        self.path = Path(path)
        self.lap_ids = list(lap_ids)
        self.lap_id = lap_id if lap_id is not None else (self.lap_ids[0] if self.lap_ids else None)
        self.session_for = session_for
        """The session to change for a path (the recordings view passes the live one when the
        recording is in progress); default: the folder's own."""
        self.events = None
        self._note = ""
        self.sub_title = self.path.name

    def compose(self) -> ComposeResult:
        """Chart, proposal table, message line, keys."""
        yield Header(icon="")
        yield TimeHistoryPlot(id="history-plot")
        yield DataTable(id="proposal", zebra_stripes=True, cursor_type="row")
        yield Label("", id="history-message")
        yield KeyFooter(compact=True)

    def on_mount(self) -> None:
        """Columns, then read the lap."""
        self.query_one(DataTable).add_columns("from s", "found", "mark", "check", "mark s")
        self._reload()

    def _reload(self) -> None:
        if self.lap_id is None:
            self.say("this recording has no laps: record one (l on the live screen)")
            return
        self.events = None
        self.say(f"reading lap {self.lap_id}…")
        self._load(self.lap_id)

    @work(thread=True, exclusive=True, exit_on_error=False, group="lap-history")
    def _load(self, lap_id: int) -> None:
        from tuktuk_tui.recording.road_events import road_events

        self.post_message(self.Loaded(road_events(self.path, lap_id, propose=True).laps[0]))

    def on_lap_history_screen_loaded(self, message: Loaded) -> None:
        """Draw the chart and fill the proposal table."""
        events = message.events
        if events.lap.lap != self.lap_id:
            return  # a lap the user has already stepped away from
        self.events = events
        self.query_one(TimeHistoryPlot).show(picture_of(events, self.app.size.width),
                                             events.history_reason)
        table = self.query_one(DataTable)
        table.clear()
        for row in proposal_rows(events):
            table.add_row(*(literal(x) for x in row))
        recon = events.reconciliation
        note, self._note = self._note, ""
        if note:
            self.say(note)
        elif recon is None:
            self.say(f"{len(events.proposal.segments)} segments found, no marks; a writes them")
        else:
            counts = ", ".join(f"{recon.count(k)} {k}" for k in ("ok", "late", "early",
                                                                "missed", "extra"))
            self.say(f"marks: {counts}; a accepts the proposal")

    def say(self, text: str) -> None:
        """Message line."""
        self.query_one("#history-message", Label).update(literal(text))

    def worker_failed(self, worker, error: BaseException) -> None:
        """Why the lap could not be read."""
        self.say(f"could not read lap {self.lap_id}: {error}")

    def action_accept(self) -> None:
        """Write the proposed segments into the manifest (the helper's marks are kept)."""
        from tuktuk_tui.recording.road_events import MARKED_KEY, accept_segments

        if self.events is None or self.events.proposal is None:
            self.say("the proposal is still being computed")
            return
        try:
            session = (self.session_for or _session)(self.path)
            written = accept_segments(session, self.lap_id, self.events)
        except InputError as exc:
            self.say(str(exc))
            self.app.bell()
            return
        self._note = (f"lap {self.lap_id}: {len(written)} segments written; the marks are "
                      f"kept under {MARKED_KEY}")
        self.say(self._note)
        self._load(self.lap_id)  # the checks again, against the marks now in the manifest

    def action_lap(self, step: int) -> None:
        """Previous / next lap."""
        if len(self.lap_ids) < 2 or self.lap_id not in self.lap_ids:
            self.say("only one lap")
            return
        k = (self.lap_ids.index(self.lap_id) + step) % len(self.lap_ids)
        self.lap_id = self.lap_ids[k]
        self._reload()

    def action_back(self) -> None:
        """Back."""
        self.dismiss(None)


def _session(path: Path):
    from tuktuk_tui.recording.session import Session

    return Session.open(path)
