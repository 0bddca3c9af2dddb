"""The lap panel: current lap, the lap timer against the expected time, current and next segment."""

from __future__ import annotations

from dataclasses import dataclass

from rich.text import Text

from tuktuk_tui.safe_text import printable

from tuktuk_tui.fieldtest.plan import LapTiming
from tuktuk_tui.ui.widgets.quiet_static import QuietStatic

__all__ = ["LapPanel", "LapReading"]


@dataclass(frozen=True)
class LapReading:
    """State of the lap in progress (or of the next pending one)."""

    lap: str
    """``"30 km/h run 1"`` or ``""`` when no lap runs."""
    timing: LapTiming | None
    segment: str | None
    segment_number: int | None
    next_segment: str
    next_pending: str
    """Label of the next planned lap (``"plan complete"`` when none)."""
    done: int
    planned: int


class LapPanel(QuietStatic):
    """Four lines; ``-off`` class when the lap timer is off by more than 10 %."""

    DEFAULT_CSS = """
    LapPanel { height: auto; min-height: 4; }
    """
    """Intrinsic size only."""

    def show(self, reading: LapReading) -> None:
        """Redraw."""
        colours = self.app.theme_variables
        off = bool(reading.timing and reading.timing.off)
        self.set_class(off, "-off")
        text = Text()
        if reading.lap:
            text.append("LAP ", style=f"bold {colours.get('accent', '')}")
            text.append(printable(reading.lap), style="bold")
            text.append("\n")
            if reading.timing:
                text.append(reading.timing.text,
                            style=f"bold {colours.get('error', '')}" if off else "")
            text.append("\nseg ")
            if reading.segment:
                text.append(f"{reading.segment_number}. {printable(reading.segment)}", style="bold")
            else:
                text.append("– (space marks it)", style="dim")  # fits 28 columns
            text.append(f"\nnext {printable(reading.next_segment)}", style="dim")
        else:
            text.append("no lap  ", style="dim")
            text.append(f"{reading.done}/{reading.planned} done\n")
            text.append("next: ")
            text.append(printable(reading.next_pending), style="bold")
            text.append("\nl starts it")
        self.show_text(text)
