"""The compare view: two or more recordings, each against the first (the reference).

The numbers are those of ``tuktuk compare`` (:func:`tuktuk_tui.cli.compare.compare_paths`:
per-lap metrics, hierarchical bootstrap, verdicts, checks of the test), computed in a thread
worker; this screen only renders them (the UI does no numerics itself). One table per
comparison: metric, speed, A, B, B − A, the 95 % interval and the verdict; above it the checks
of the test itself and the method. ``n`` steps to the next comparison when more than two
recordings were picked.
"""

from __future__ import annotations

import math
from pathlib import Path
from typing import Sequence

from rich.markup import escape
from rich.text import Text
from textual import work
from textual.app import ComposeResult
from textual.binding import Binding
from textual.message import Message
from textual.widgets import DataTable, Header, Label, Static

from tuktuk_tui.ui.screens.base import WorkerScreen
from tuktuk_tui.ui.widgets.key_footer import KeyFooter

__all__ = ["CompareScreen", "COLUMNS"]

#: The compare table's columns (fits 80 columns with short metric names).
COLUMNS = ("metric", "km/h", "A", "B", "B−A", "95 % interval", "verdict")


def _num(v, sign: bool = False) -> str:
    if v is None or (isinstance(v, float) and not math.isfinite(v)):
        return "-"
    return f"{v:+.3g}" if sign else f"{v:.3g}"


class CompareScreen(WorkerScreen):
    """Differences of setups with intervals and verdicts; ``n`` next comparison."""

    TITLE = "Compare"
    BINDINGS = [
        Binding("n", "next_comparison", "Next"),
        Binding("escape", "back", "Back"),
    ]
    """``n`` shows the next recording against the reference; escape goes back."""

    class ComparisonsMade(Message):
        """``tuktuk compare``'s result (a JSON-ready dict) is ready."""

        def __init__(self, result: dict) -> None:
            super().__init__()
            self.result = result

    def __init__(self, paths: Sequence[Path | str], *, n_boot: int = 2000,
                 name: str | None = None, id: str | None = None,
                 classes: str | None = None) -> None:
        super().__init__(name=name, id=id, classes=classes)
        self.paths = [Path(p) for p in paths]
        self.n_boot = n_boot
        self.result: dict | None = None
        self.index = 0
        self.sub_title = " vs ".join(p.name for p in self.paths[:2])

    def compose(self) -> ComposeResult:
        """Checks and method above the table; a message line; the keys."""
        yield Header(icon="")
        yield Static("", id="compare-head")
        yield DataTable(id="compare-table", zebra_stripes=True, cursor_type="row")
        yield Label("comparing… (bootstrap over runs and segments)", id="compare-message")
        yield KeyFooter(compact=True)

    def on_mount(self) -> None:
        """Start the comparison."""
        self._compare()

    @work(thread=True, exclusive=True, exit_on_error=False, group="compare")
    def _compare(self) -> None:
        from tuktuk_tui.cli.compare import compare_paths

        self.post_message(self.ComparisonsMade(compare_paths(self.paths, n_boot=self.n_boot)))

    def on_compare_screen_comparisons_made(self, message: ComparisonsMade) -> None:
        """Render the first comparison."""
        self.result = message.result
        self.index = 0
        self._show()

    def _show(self) -> None:
        from tuktuk_tui.cli.compare import printable

        res = self.result
        c = res["comparisons"][self.index]
        a, b = printable(res["reference"]["setup"]), printable(c["recording"]["setup"])
        checks = [printable(k["text"]) for k in c["checks"]]
        head = [f"[b]{escape(b)} − {escape(a)}[/b]  ({self.index + 1} of "
                f"{len(res['comparisons'])}; lower is better)"]
        head += ([f"[$warning]the test differs:[/] {escape(t)}" for t in checks] if checks
                 else ["same speeds, segments, sensor rate and range, road input"])
        head += [f"[$warning]{escape(printable(w))}[/]" for w in c["peak_warnings"]]
        head.append(escape(f"{c['n_boot']} resamples; {c['method']}"))
        self.query_one("#compare-head", Static).update("\n".join(head))
        table = self.query_one("#compare-table", DataTable)
        table.clear(columns=True)
        table.add_columns(*COLUMNS)
        for d in c["differences"]:
            speed = "all" if d["speed_kmh"] is None else f"{d['speed_kmh']:g}"
            verdict = d["verdict"] + (f" (~{d['runs_needed']} runs)" if d["runs_needed"] else "")
            cells = (d["metric"], speed, _num(d["a"]), _num(d["b"]),
                     _num(d["difference"], sign=True),
                     f"[{_num(d['low'], True)}, {_num(d['high'], True)}]", verdict)
            table.add_row(*(Text(v) for v in cells))
        params = "; ".join(f"{p['name']} {_num(p['difference'], True)} {p['unit']} "
                           f"({p['verdict']})" for p in c["parameters"])
        self.query_one("#compare-message", Label).update(Text(f"identified: {params}"))

    def action_next_comparison(self) -> None:
        """The next recording against the reference (wraps)."""
        if self.result and len(self.result["comparisons"]) > 1:
            self.index = (self.index + 1) % len(self.result["comparisons"])
            self._show()

    def action_back(self) -> None:
        """Back to the recordings."""
        self.app.pop_screen()

    def worker_failed(self, worker, error: BaseException) -> None:
        """Say on the message line why the comparison could not be made."""
        self.query_one("#compare-message", Label).update(
            Text(f"could not compare: {error}"))
