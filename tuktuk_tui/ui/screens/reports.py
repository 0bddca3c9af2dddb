"""The reports view: comfort matrix, spectra, modal and tuning reports of one recording.

The numbers are ``analysis.report`` objects built along the one loading path
(:func:`tuktuk_tui.recording.loader.report_data` → hash → :func:`analysis.report.build_report`)
in a thread worker with a progress bar; this screen only renders them (the UI does no
numerics). Tables come from :func:`tuktuk_tui.bundle.writer.report_tables`, plots are drawn in
the terminal with plotext from the report's spectra arrays.
"""

from __future__ import annotations

from pathlib import Path

from textual import work
from textual.app import ComposeResult
from textual.binding import Binding
from textual.message import Message
from textual.widgets import Header, Label, ProgressBar, Static, TabbedContent, TabPane

from tuktuk_tui.ui.screens.base import WorkerScreen
from tuktuk_tui.ui.widgets.key_footer import KeyFooter
from tuktuk_tui.ui.widgets.report_table import ReportTable
from tuktuk_tui.ui.widgets.spectrum_plot import SpectrumPlot

__all__ = ["ReportsScreen", "COMFORT_COLUMNS", "MODAL_COLUMNS", "TUNING_COLUMNS"]

#: The comfort matrix at 80 columns: speed × run × segment with the seat's a_v beside the
#: Annex C label read off it (Wd x, Wd y, Wk z; k = 1, ISO 2631-1 8.2.3), then a_w, MTVV, VDV
#: and crest factor of the vertical axis (Wk), left out first when the terminal is narrow.
COMFORT_COLUMNS = ("lap", "speed_kmh", "run", "segment", "a_v", "label", "a_wz", "mtvv_z",
                   "vdv_z", "crest_z")
#: The modal and tuning tables, most important column first: at 80 columns the last ones are
#: left out by :meth:`ReportTable.show` (the bundle's CSV keeps them all).
MODAL_COLUMNS = ("mode", "model", "measured_low_hz", "measured_high_hz", "model_hz",
                 "difference_pct", "verdict", "tolerance_pct", "predicted_peak_hz",
                 "predicted_difference_pct", "predicted_verdict")
TUNING_COLUMNS = ("lap", "speed_kmh", "run", "a_v_original", "label_original", "a_v_recommended",
                  "label_recommended", "a_w_original", "a_w_recommended", "peak_original",
                  "peak_recommended", "travel_original", "travel_recommended",
                  "tyre_load_original", "tyre_load_recommended")
_RENAME = {"speed_kmh": "km/h", "a_wz": "a_w z", "mtvv_z": "MTVV", "vdv_z": "VDV",
           "crest_z": "crest", "sprung_peak_hz": "sprung Hz", "unsprung_peak_hz": "unsprung Hz",
           "measured_hz": "measured Hz", "model_hz": "model Hz", "difference_pct": "diff %",
           "tolerance_pct": "tol %", "measured_low_hz": "meas lo Hz",
           "measured_high_hz": "meas hi Hz", "a_w_original": "a_w orig",
           "a_v_original": "a_v orig", "a_v_recommended": "a_v rec",
           "a_w_recommended": "a_w rec", "peak_original": "peak orig",
           "peak_recommended": "peak rec", "label_original": "label orig",
           "label_recommended": "label rec", "predicted_peak_hz": "pred. Hz",
           "predicted_difference_pct": "pred. %", "predicted_verdict": "pred.",
           "travel_original": "travel orig", "travel_recommended": "travel rec",
           "tyre_load_original": "tyre N orig", "tyre_load_recommended": "tyre N rec"}


class ReportsScreen(WorkerScreen):
    """Tabs over one report; ``w`` writes the publishable bundle beside the recording."""

    TITLE = "Reports"
    BINDINGS = [
        Binding("c", "tab('comfort')", "Comfort"),
        Binding("s", "tab('spectra')", "Spectra"),
        Binding("m", "tab('modal')", "Modal"),
        Binding("t", "tab('tuning')", "Tuning"),
        Binding("i", "tab('quality')", "Quality"),
        Binding("n", "next_speed", "Next speed"),
        Binding("h", "lap_history", "Lap history"),
        Binding("w", "write_bundle", "Write report"),
        Binding("escape", "back", "Back"),
    ]
    """One key per tab; ``n`` steps through the speeds on the spectra tab."""

    class Progressed(Message):
        """A step of the report finished (``step`` of ``total``)."""

        def __init__(self, step: int, total: int, what: str) -> None:
            super().__init__()
            self.step, self.total, self.what = step, total, what

    class ReportBuilt(Message):
        """The report is ready."""

        def __init__(self, report) -> None:
            super().__init__()
            self.report = report

    class BundleWritten(Message):
        """The report bundle was written."""

        def __init__(self, paths: list[Path]) -> None:
            super().__init__()
            self.paths = paths

    def __init__(self, path: Path | str, *, name: str | None = None, id: str | None = None,
                 classes: str | None = None) -> None:
        super().__init__(name=name, id=id, classes=classes)
        self.path = Path(path)
        self.report = None
        self.speed_index = 0
        self.sub_title = self.path.name  # before the header mounts (see LiveScreen)

    def compose(self) -> ComposeResult:
        """Progress line, then the tabs."""
        yield Header(icon="")
        yield ProgressBar(total=3, show_eta=False, id="report-progress")
        with TabbedContent(id="report-tabs"):
            with TabPane("Comfort", id="comfort"):
                yield ReportTable(id="comfort-table", zebra_stripes=True, cursor_type="row")
            with TabPane("Spectra", id="spectra"):
                yield Label("", id="spectra-line")
                yield SpectrumPlot(id="report-spectrum")
            with TabPane("Modal", id="modal"):
                yield Static("", id="modal-verdict")
                yield ReportTable(id="modal-table", zebra_stripes=True)
            with TabPane("Tuning", id="tuning"):
                yield Static("", id="tuning-text")
                yield ReportTable(id="tuning-table", zebra_stripes=True)
            with TabPane("Quality", id="quality"):
                yield Static("", id="quality-text")
                yield ReportTable(id="quality-table", zebra_stripes=True)
        yield Label("", id="report-message")
        yield KeyFooter(compact=True)

    def on_mount(self) -> None:
        """Start building the report."""
        self._build()

    @work(thread=True, exclusive=True, exit_on_error=False, group="report")
    def _build(self) -> None:
        from analysis.report import build_report
        from tuktuk_tui import __version__
        from tuktuk_tui.bundle.writer import generated_at_now, recording_files, refuse_links_out
        from tuktuk_tui.recording.loader import report_data

        self.post_message(self.Progressed(0, 3, "loading the recording…"))
        refuse_links_out(self.path)  # as tuktuk report: only the recording's own files
        data = report_data(self.path)
        self.post_message(self.Progressed(1, 3, "hashing the files…"))
        files = recording_files(self.path)
        self.post_message(self.Progressed(2, 3, "evaluating ISO 2631-1, spectra, modal, tuning…"))
        report = build_report(data, files=files, tool_version=__version__,
                              generated_at=generated_at_now())
        self.post_message(self.Progressed(3, 3, "done"))
        self.post_message(self.ReportBuilt(report))

    def on_reports_screen_progressed(self, message: Progressed) -> None:
        """Advance the bar."""
        self.query_one(ProgressBar).update(total=message.total, progress=message.step)
        self.say(message.what)

    def on_reports_screen_report_built(self, message: ReportBuilt) -> None:
        """Render every tab."""
        from tuktuk_tui.bundle.tables import report_tables

        self.report = report = message.report
        tables = {t.name: t for t in report_tables(report)}
        empty = type(next(iter(tables.values())))("none", "", ("",), ()) if tables else None

        def table(name: str):
            return tables.get(name, empty)

        width = self.app.size.width
        self.query_one("#comfort-table", ReportTable).show(
            table("comfort"), COMFORT_COLUMNS, _RENAME, width=width, blank={"lap": "all"})
        modal = report.modal
        self.query_one("#modal-verdict", Static).update(
            modal.verdict if modal.available else f"modal report not available: {modal.reason}")
        self.query_one("#modal-table", ReportTable).show(table("modal"), MODAL_COLUMNS, _RENAME,
                                                         width=width)
        tuning = report.tuning
        self.query_one("#tuning-text", Static).update(
            tuning.method if tuning.available else f"tuning report not available: {tuning.reason}")
        self.query_one("#tuning-table", ReportTable).show(table("tuning"), TUNING_COLUMNS,
                                                          _RENAME, width=width)
        quality = report.data_quality
        self.query_one("#quality-text", Static).update(
            f"fs {quality.fs_measured:.1f} Hz (nominal {quality.fs_nominal:g}), jitter r.m.s. "
            f"{quality.jitter_rms_s * 1e3:.2f} ms" +
            ("".join(f"\n! {w}" for w in quality.warnings)))
        self.query_one("#quality-table", ReportTable).show(table("data_quality"), width=width)
        self.show_spectrum()
        self.action_tab(self.query_one(TabbedContent).active or "comfort")
        self.query_one(ProgressBar).display = False
        self.say(f"report ready: {len(report.comfort.rows)} comfort rows; "
                 "c s m t i switch tabs, w writes the bundle")

    def show_spectrum(self) -> None:
        """Draw the spectrum of the selected speed (``n`` cycles)."""
        import numpy as np

        report = self.report
        line = self.query_one("#spectra-line", Label)
        if report is None or not report.spectra.available or not report.spectra.speeds:
            reason = report.spectra.reason if report is not None else "building…"
            line.update(f"spectra not available: {reason}")
            return
        speeds = report.spectra.speeds
        s = speeds[self.speed_index % len(speeds)]
        speed = "all laps" if s.speed_kmh is None else f"{s.speed_kmh:g} km/h"
        line.update(f"{speed} (laps {' '.join(map(str, s.lap_ids)) or '–'})  "
                    f"n: next of {len(speeds)}  PSD (m/s²)²/Hz")
        sprung = s.sprung_peak_hz.value if s.sprung_peak_hz.valid else None
        unsprung = s.unsprung_peak_hz.value if s.unsprung_peak_hz.valid else None
        self.query_one("#report-spectrum", SpectrumPlot).show(
            np.asarray(s.frequency_hz), np.asarray(s.psd_seat_z), np.asarray(s.psd_diff_z),
            sprung, unsprung)

    def say(self, text: str) -> None:
        """Message line."""
        self.query_one("#report-message", Label).update(text)

    def worker_failed(self, worker, error: BaseException) -> None:
        """Show why the report could not be built; the rest of the app goes on."""
        what = "write the report bundle" if worker.group == "bundle" else "build the report"
        self.say(f"could not {what}: {error}")

    def action_tab(self, tab: str) -> None:
        """Switch tab; its table takes the focus, so the arrow and page keys scroll it at once
        (with the tab strip focused, a long comfort matrix showed its first laps only)."""
        self.query_one(TabbedContent).active = tab
        tables = self.query_one(f"#{tab}", TabPane).query(ReportTable)
        if tables:
            self.set_focus(tables.first())

    def action_next_speed(self) -> None:
        """Next speed's spectrum."""
        self.speed_index += 1
        self.action_tab("spectra")
        self.show_spectrum()

    def action_write_bundle(self) -> None:
        """Write Markdown, HTML and JSON (with PNG figures) into ``<recording>/report/``."""
        if self.report is None:
            self.say("the report is still being built")
            return
        self.say("writing the report bundle…")
        self._write()

    @work(thread=True, exclusive=True, exit_on_error=False, group="bundle")
    def _write(self) -> None:
        from tuktuk_tui.bundle.writer import refuse_links_out, write_bundle
        from tuktuk_tui.recording.road_events import road_events_or_reason

        # The CLI's check: a `report` (or any entry) linking out of the recording is refused,
        # so the bundle never lands in, or replaces, a folder elsewhere.
        refuse_links_out(self.path)
        road, _why_not = road_events_or_reason(self.path)  # the document says what is missing
        self.post_message(self.BundleWritten(write_bundle(self.report, self.path / "report",
                                                          road=road)))

    def on_reports_screen_bundle_written(self, message: BundleWritten) -> None:
        """Say where."""
        self.say(f"wrote {len(message.paths)} files to {self.path / 'report'}")

    def action_lap_history(self) -> None:
        """The laps' time history and segment proposal (``[`` / ``]`` step through the laps)."""
        from tuktuk_tui.ui.screens.lap_history import LapHistoryScreen

        if self.report is None:
            self.say("the report is still being built")
            return
        laps = [r.lap_id for r in self.report.comfort.laps()]
        self.app.push_screen(LapHistoryScreen(self.path, laps))

    def action_back(self) -> None:
        """Back."""
        self.dismiss(None)
