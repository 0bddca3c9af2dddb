"""Recording state and free disk space, with the disk-full message when recording stopped."""

from __future__ import annotations

from dataclasses import dataclass

from rich.text import Text

from tuktuk_tui.ui.widgets.quiet_static import QuietStatic

__all__ = ["RecordingStatus", "RecordingReading"]


@dataclass(frozen=True)
class RecordingReading:
    """What the panel shows."""

    recording: bool
    session: str
    free_bytes: int | None
    stopped_reason: str = ""
    """Why recording stopped by itself (disk full, write error): shown until recording resumes."""


class RecordingStatus(QuietStatic):
    """Three lines: ● REC, the session name, free disk. ``-alert`` when it stopped by itself.

    The session name has a line of its own: after "● REC " a dated folder name is wider than
    the 28 columns the side panel has at 80×24, and a wrapped name pushed "free disk" out of
    the panel.
    """

    DEFAULT_CSS = """
    RecordingStatus { height: auto; min-height: 3; }
    """
    """Intrinsic size only."""

    def show(self, reading: RecordingReading) -> None:
        """Redraw."""
        colours = self.app.theme_variables
        self.set_class(bool(reading.stopped_reason), "-alert")
        text = Text()
        width = self.content_size.width
        if reading.recording:
            text.append("● REC", style=f"bold {colours.get('error', '')}")
            text.append("\n" + _fit(reading.session, width))
        elif reading.stopped_reason:
            # the reason matters most here: two rows of it (the panel has room for them)
            text.append("■ STOPPED", style=f"bold {colours.get('error', '')}")
            text.append("\n" + _fit(reading.stopped_reason, 2 * width if width > 0 else 60))
        else:
            text.append("○ not recording\n", style="dim")
        text.append("\nfree disk ")
        text.append(_size(reading.free_bytes), style="bold")
        self.show_text(text)


def _fit(name: str, width: int) -> str:
    """``name`` cut to ``width`` columns with an ellipsis (the full name is in Recordings)."""
    if width <= 0 or len(name) <= width:
        return name
    return name[: max(1, width - 1)] + "…"


def _size(n: int | None) -> str:
    if n is None:
        return "–"
    for unit in ("B", "KB", "MB", "GB", "TB"):
        if n < 1024 or unit == "TB":
            return f"{n:.0f} {unit}" if unit == "B" else f"{n:.1f} {unit}"
        n /= 1024
    return "–"
