"""The recordings screen: sessions on disk and their laps; open, relabel, export CSV, delete;
mark two or more and compare them; filter the list by the catalog (vehicle, date, setup).

Listing uses :func:`tuktuk_tui.recording.listing.list_sessions`; every change goes through
:class:`tuktuk_tui.recording.session.Session`, whose manifest writes are atomic (acquisition contract), so
a relabel interrupted by a crash never corrupts a recording. Delete asks first (``y``/``n``).
"""

from __future__ import annotations

import shutil
from pathlib import Path

from textual import work
from textual.app import ComposeResult
from textual.binding import Binding
from textual.coordinate import Coordinate
from textual.message import Message
from textual.widgets import DataTable, Header, Label

from tuktuk_tui.errors import InputError
from tuktuk_tui.recording.manifest import lap_label
from tuktuk_tui.ui.screens.base import WorkerScreen
from tuktuk_tui.ui.widgets.key_footer import KeyFooter

__all__ = ["RecordingsScreen", "parse_lap_label", "parse_filter"]


def parse_lap_label(text: str) -> tuple[float, int]:
    """``"30 2"`` or ``"30 km/h run 2"`` → (30.0, 2); InputError otherwise."""
    numbers = [t for t in text.replace("km/h", " ").replace("run", " ").split() if t]
    try:
        speed, run = float(numbers[0]), int(numbers[1])
    except (IndexError, ValueError):
        raise InputError(f"cannot read {text!r}; write the speed and the run, e.g. '30 2'") from None
    if not (1 <= speed <= 120) or not (1 <= run <= 20):
        raise InputError(f"speed must be 1..120 km/h and run 1..20, got {speed:g} and {run}")
    return speed, run


class RecordingsScreen(WorkerScreen):
    """Two tables: sessions (top) and the highlighted session's laps and segments (bottom)."""

    TITLE = "Recordings"
    BINDINGS = [
        # priority: the focused table would take enter itself (DataTable's select), and the
        # footer would then not list the screen's most important key
        Binding("enter", "open", "Open report", priority=True),
        Binding("tab", "switch_table", "Sessions/laps", show=False),
        Binding("n", "relabel_lap", "Relabel lap"),
        Binding("m", "relabel_segment", "Rename seg"),
        Binding("x", "export_csv", "Export CSV"),
        Binding("h", "lap_history", "Lap history"),
        Binding("D,delete", "delete", "Delete"),
        Binding("r", "rescan", "Rescan"),
        Binding("space", "mark", "Mark"),
        Binding("c", "compare", "Compare"),
        Binding("slash", "filter", "Filter"),
        Binding("escape", "back", "Back"),
    ]
    """``n``/``m`` act on the highlighted lap/segment row of the lower table; ``space`` marks a
    session for ``c`` (compare), ``/`` filters the list by the catalog."""

    class SessionsListed(Message):
        """The scan of the recordings folder finished."""

        def __init__(self, sessions: list[tuple[Path, dict]]) -> None:
            super().__init__()
            self.sessions = sessions

    class Filtered(Message):
        """The catalog answered a filter: the session folder names to show."""

        def __init__(self, names: set[str], text: str) -> None:
            super().__init__()
            self.names = names
            self.text = text

    class Exported(Message):
        """A CSV was written."""

        def __init__(self, path: Path) -> None:
            super().__init__()
            self.path = path

    def __init__(self, root: Path | None = None, *, name: str | None = None,
                 id: str | None = None, classes: str | None = None) -> None:
        super().__init__(name=name, id=id, classes=classes)
        self.root = root
        self.sessions: list[tuple[Path, dict]] = []
        self.lap_rows: list[tuple[int, int | None]] = []  # (lap id, segment index or None)
        self._quiet_rescan = False  # the next listing keeps the message of the action before
        self.marked: list[Path] = []  # the sessions ``c`` compares, in the order marked
        self.shown: set[str] | None = None  # folder names the catalog filter keeps (None: all)

    def compose(self) -> ComposeResult:
        """Sessions, laps, message."""
        yield Header(icon="")
        yield Label("", id="recordings-root", classes="section-title")
        yield DataTable(id="sessions", cursor_type="row", zebra_stripes=True)
        yield Label("laps and segments (tab switches tables)", id="recordings-laps-title",
                    classes="section-title")
        yield DataTable(id="laps", cursor_type="row", zebra_stripes=True)
        yield Label("", id="recordings-message")
        yield KeyFooter(compact=True)

    def on_mount(self) -> None:
        """Columns, then scan."""
        if self.root is None:
            self.root = Path(self.app.options.recordings_dir)
        self.query_one("#recordings-root", Label).update(f"recordings in {self.root}")
        self.query_one("#sessions", DataTable).add_columns("session", "laps", "duration", "started")
        self.query_one("#laps", DataTable).add_columns("lap", "km/h", "run", "segment", "from s", "to s")
        self.query_one("#sessions", DataTable).focus()
        self.action_rescan()

    def say(self, text: str) -> None:
        """Message line."""
        self.query_one("#recordings-message", Label).update(text)

    # -- listing -------------------------------------------------------------------------
    def action_rescan(self) -> None:
        """List the sessions again."""
        self._scan()

    @work(thread=True, exclusive=True, exit_on_error=False, group="recordings")
    def _scan(self) -> None:
        self.post_message(self.SessionsListed(_list(self.root)))

    def on_recordings_screen_sessions_listed(self, message: SessionsListed) -> None:
        """Fill the sessions table."""
        self.sessions = [s for s in message.sessions
                         if self.shown is None or s[0].name in self.shown]
        table = self.query_one("#sessions", DataTable)
        cursor = table.cursor_row
        table.clear()
        for path, summary in self.sessions:
            duration = summary.get("duration_s")
            table.add_row(self._session_name(path, summary),
                          str(summary["laps"]),
                          "" if duration is None else f"{float(duration):.0f} s",
                          str(summary.get("created", ""))[:19])
        if table.row_count:
            table.move_cursor(row=min(max(cursor, 0), table.row_count - 1))
        if self._quiet_rescan:
            self._quiet_rescan = False
        else:
            self.say(f"{len(self.sessions)} recording(s)" if self.sessions else
                     f"no recordings in {self.root} yet: connect and press r or l to record")
        self.fill_laps()  # after the count: an interrupted recording's line stays visible

    def _session_name(self, path: Path, summary: dict) -> str:
        """The session column: the folder name, damaged and compare marks beside it."""
        mark = f"[{self.marked.index(path) + 1}] " if path in self.marked else ""
        return mark + path.name + (" (damaged)" if summary.get("error") else
                                   " (interrupted)" if summary.get("status") == "interrupted"
                                   else "")

    def selected(self) -> tuple[Path, dict]:
        """The highlighted session's folder and manifest; InputError when there is none."""
        table = self.query_one("#sessions", DataTable)
        if not self.sessions or not (0 <= table.cursor_row < len(self.sessions)):
            raise InputError("no recording highlighted")
        path = self.sessions[table.cursor_row][0]
        try:
            return path, _manifest(path)
        except OSError as exc:
            raise InputError(f"cannot read {path.name}: {exc}") from exc

    def on_data_table_row_highlighted(self, event: DataTable.RowHighlighted) -> None:
        """A new session highlighted: show its laps."""
        if event.data_table.id == "sessions":
            self.fill_laps()

    def fill_laps(self) -> None:
        """Rows of laps and, indented, their segments."""
        table = self.query_one("#laps", DataTable)
        table.clear()
        self.lap_rows = []
        try:
            _path, manifest = self.selected()
        except InputError as exc:
            if self.sessions:
                self.say(str(exc))
            return
        from tuktuk_tui.recording.repair import interrupted_line
        from tuktuk_tui.safe_text import literal

        if interrupted_line(manifest):
            self.say(literal(interrupted_line(manifest)))
        for lap in manifest.get("laps", []):
            end = lap.get("t_end")
            t0 = float(lap["t_start"])
            table.add_row(str(lap["id"]), f"{float(lap['speed_kmh']):g}", str(lap["run"]), "",
                          "0.0", "" if end is None else f"{float(end) - t0:.1f}")
            self.lap_rows.append((int(lap["id"]), None))
            marks = lap.get("segments", [])
            for i, mark in enumerate(marks):
                nxt = marks[i + 1]["t"] if i + 1 < len(marks) else end
                table.add_row("", "", "", mark["name"], f"{float(mark['t']) - t0:.1f}",
                              "" if nxt is None else f"{float(nxt) - t0:.1f}")
                self.lap_rows.append((int(lap["id"]), i))

    def _selected_lap_row(self) -> tuple[int, int | None]:
        table = self.query_one("#laps", DataTable)
        if not self.lap_rows or not (0 <= table.cursor_row < len(self.lap_rows)):
            raise InputError("no lap highlighted: tab moves to the laps table")
        return self.lap_rows[table.cursor_row]

    # -- actions -------------------------------------------------------------------------
    def _guarded(self, action) -> None:
        try:
            action()
        except InputError as exc:
            self.say(str(exc))
            self.app.bell()

    def action_switch_table(self) -> None:
        """Move focus between the two tables."""
        sessions = self.query_one("#sessions", DataTable)
        (self.query_one("#laps", DataTable) if sessions.has_focus else sessions).focus()

    def on_data_table_row_selected(self, event: DataTable.RowSelected) -> None:
        """Enter on a session opens its report."""
        event.stop()
        if event.data_table.id == "sessions":
            self.action_open()

    def action_open(self) -> None:
        """Open the highlighted recording's reports."""
        def open_() -> None:
            from tuktuk_tui.ui.screens.reports import ReportsScreen

            path, _ = self.selected()
            self.app.push_screen(ReportsScreen(path))
        self._guarded(open_)

    def action_relabel_lap(self) -> None:
        """Change the highlighted lap's speed and run."""
        from tuktuk_tui.ui.dialogs.prompt import PromptDialog

        def ask() -> None:
            path, manifest = self.selected()
            lap_id, _ = self._selected_lap_row()
            lap = next(lap for lap in manifest["laps"] if int(lap["id"]) == lap_id)

            def done(text: str | None) -> None:
                if text:
                    speed, run = parse_lap_label(text)

                    def relabel() -> None:
                        self._session(path).relabel_lap(lap_id, speed_kmh=speed, run=run)
                        self.say(f"lap {lap_id} is now {lap_label(speed, run)}")
                        self._rescan_keeping_message()
                    self._guarded(relabel)

            self.app.push_screen(PromptDialog(
                f"Lap {lap_id}: speed (km/h) and run", f"{float(lap['speed_kmh']):g} {lap['run']}",
                hint="e.g. 30 2   enter: accept   escape: cancel", validate=parse_lap_label), done)
        self._guarded(ask)

    def action_relabel_segment(self) -> None:
        """Rename the highlighted segment mark."""
        from tuktuk_tui.ui.dialogs.prompt import PromptDialog

        def ask() -> None:
            path, manifest = self.selected()
            lap_id, index = self._selected_lap_row()
            if index is None:
                raise InputError("highlight a segment row (under its lap) to rename it")
            lap = next(lap for lap in manifest["laps"] if int(lap["id"]) == lap_id)
            old = lap["segments"][index]["name"]

            def valid(text: str) -> None:
                if not text or len(text) > 40:
                    raise InputError("a segment name is 1..40 characters")

            def done(text: str | None) -> None:
                if text:

                    def rename() -> None:
                        self._session(path).rename_segment(lap_id, index, text)
                        self.say(f"lap {lap_id}: {old} → {text}")
                        self._rescan_keeping_message()
                    self._guarded(rename)

            self.app.push_screen(PromptDialog(f"Lap {lap_id}, segment {index + 1}: name", old,
                                              validate=valid), done)
        self._guarded(ask)

    def action_lap_history(self) -> None:
        """The highlighted lap's time history and segment proposal (``a`` there accepts it)."""
        def open_() -> None:
            from tuktuk_tui.ui.screens.lap_history import LapHistoryScreen

            path, manifest = self.selected()
            laps = [int(lap["id"]) for lap in manifest.get("laps", [])]
            if not laps:
                raise InputError(f"{path.name} has no laps")
            lap = self._selected_lap_row()[0] if self.lap_rows else laps[0]
            def back(_result) -> None:  # an accepted proposal changed the laps' segments
                self.fill_laps()

            self.app.push_screen(LapHistoryScreen(path, laps, lap, session_for=self._session),
                                 back)
        self._guarded(open_)

    def action_export_csv(self) -> None:
        """Write the highlighted recording's samples, with lap and segment columns, as CSV."""
        def start() -> None:
            path, _ = self.selected()
            self.say(f"exporting {path.name}…")
            self._export(path)
        self._guarded(start)

    @work(thread=True, exclusive=True, exit_on_error=False, group="export")
    def _export(self, path: Path) -> None:
        # Exports go beside the sessions, not inside one: a file added to a recording folder
        # would change the recording's hash in its report's provenance.
        out_dir = Path(self.root) / "exports"
        out_dir.mkdir(parents=True, exist_ok=True)
        out = out_dir / f"{path.name}.csv"
        _session(path).export_csv(out)
        self.post_message(self.Exported(out))

    def on_recordings_screen_exported(self, message: Exported) -> None:
        """Say where the file is."""
        self.say(f"wrote {message.path}")

    def worker_failed(self, worker, error: BaseException) -> None:
        """Show the failure on the message line."""
        self.say(f"{worker.group} failed: {error}")

    def action_delete(self) -> None:
        """Delete the highlighted recording after a y/n confirmation."""
        from tuktuk_tui.ui.dialogs.confirm import ConfirmDialog

        def ask() -> None:
            path, _ = self.selected()
            if self.recording_now(path) is not None:
                raise InputError(f"{path.name} still recording: stop it first (r on the "
                                 "live screen)")

            def done(yes: bool | None) -> None:
                if yes:
                    if not (path / "manifest.json").is_file():
                        self.say(f"{path} is not a recording; nothing deleted")
                        return
                    shutil.rmtree(path)
                    self.say(f"deleted {path.name}")
                    self._rescan_keeping_message()
                else:
                    self.say("nothing deleted")

            self.app.push_screen(ConfirmDialog(f"Delete recording {path.name} for good?"), done)
        self._guarded(ask)

    def action_mark(self) -> None:
        """Mark (or unmark) the highlighted session for the compare view."""
        def mark() -> None:
            path, _ = self.selected()
            if path in self.marked:
                self.marked.remove(path)
            else:
                self.marked.append(path)
            table = self.query_one("#sessions", DataTable)
            for row, (p, summary) in enumerate(self.sessions):
                table.update_cell_at(Coordinate(row, 0), self._session_name(p, summary))
            self.say(f"{len(self.marked)} marked" + (": c compares them, the first is the "
                     "reference" if len(self.marked) > 1 else ": mark one more to compare"))
        self._guarded(mark)

    def action_compare(self) -> None:
        """Compare the marked sessions (the first marked is the reference)."""
        if len(self.marked) < 2:
            self.say("mark two or more recordings with space, then c compares them")
            self.app.bell()
            return
        from tuktuk_tui.ui.screens.compare import CompareScreen

        self.app.push_screen(CompareScreen(list(self.marked)))

    def action_filter(self) -> None:
        """Ask for vehicle / date / setup and list only the sessions the catalog matches."""
        from tuktuk_tui.ui.dialogs.prompt import PromptDialog

        def done(text: str | None) -> None:
            if text is None:
                return
            if not text.strip():
                self.shown = None
                self.action_rescan()
                return
            self._guarded(lambda: self._filter(text, *parse_filter(text, self.root)))

        self.app.push_screen(PromptDialog(
            "Filter by the catalog", "", validate=lambda t: t.strip() and parse_filter(t, self.root),
            hint="vehicle=… date=YYYY-MM-DD setup=… [catalog=DIR]; empty: all"), done)

    @work(thread=True, exclusive=True, exit_on_error=False, group="filter")
    def _filter(self, text: str, catalog: Path, fields: dict) -> None:
        from tuktuk_tui.recording.catalog import catalog_filter

        self.post_message(self.Filtered(catalog_filter(catalog, **fields), text))

    def on_recordings_screen_filtered(self, message: Filtered) -> None:
        """Show only the sessions the filter kept."""
        self.shown = message.names
        self._quiet_rescan = True
        self.say(f"{len(message.names)} recording(s) match {message.text.strip()} "
                 "(/ then enter on an empty line shows all)")
        self.action_rescan()

    def action_back(self) -> None:
        """Back."""
        self.dismiss(None)

    def _rescan_keeping_message(self) -> None:
        """List again after a change, leaving the change's confirmation on the message line."""
        self._quiet_rescan = True
        self.action_rescan()

    def recording_now(self, path: Path):
        """The live screen's open :class:`~tuktuk_tui.recording.session.Session` when ``path`` is the
        recording in progress (the live screen stays under this one), else None."""
        feed = self._live_feed(path)
        return feed.session if feed is not None else None

    def _live_feed(self, path: Path):
        for screen in self.app.screen_stack:
            feed = getattr(screen, "feed", None)
            session = getattr(feed, "session", None)
            if session is not None and Path(session.path).resolve() == Path(path).resolve():
                return feed
        return None

    def _session(self, path: Path):
        """The session to change: the live one when ``path`` is being recorded.

        A second :class:`Session` opened on a recording in progress would write its manifest
        beside the live one's, and the live session's next save (a lap, a mark, a gap) would
        silently put the old labels back.
        """
        return self.recording_now(path) or _session(path)


def parse_filter(text: str, root: Path | None) -> tuple[Path, dict]:
    """``"vehicle=tuk 7 date=2026-01-05"`` → (catalog folder, fields); InputError otherwise.

    The catalog is ``catalog=DIR``, else ``<recordings>/catalog`` or ``./catalog`` where one
    exists (``tuktuk catalog build`` writes it).
    """
    import re

    keys = ("vehicle", "date", "setup", "catalog")
    parts = re.split(r"\s*\b(" + "|".join(keys) + r")=", " " + text.strip())
    if parts[0].strip():
        raise InputError(f"'{parts[0].strip()}': write vehicle=…, date=…, setup=… (catalog=DIR)")
    fields = {k: v.strip() for k, v in zip(parts[1::2], parts[2::2]) if v.strip()}
    folder = fields.pop("catalog", None)
    candidates = [Path(folder)] if folder else [p for p in (Path(root or ".") / "catalog",
                                                             Path("catalog")) if p.is_dir()]
    if not candidates:
        raise InputError("no catalog here: build one with `tuktuk catalog build RECORDINGS "
                         "--out RECORDINGS/catalog`, or give catalog=DIR")
    return candidates[0], fields


def _session(path: Path):
    from tuktuk_tui.recording.session import Session

    return Session.open(path)


def _list(root: Path) -> list[tuple[Path, dict]]:
    """(folder, summary) per session, newest first; the summary comes from ``list_sessions``."""
    from tuktuk_tui.recording.listing import list_sessions

    return [(info.path, {"laps": info.laps, "duration_s": info.duration_s,
                         "created": info.created, "status": info.status, "error": info.error})
            for info in list_sessions(root)]


def _manifest(path: Path) -> dict:
    return _session(path).manifest
