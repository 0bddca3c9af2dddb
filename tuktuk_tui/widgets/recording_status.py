"""Recording state and free disk space, with the disk-full message when recording stopped."""

from __future__ import annotations

from dataclasses import dataclass

from rich.text import Text

from tuktuk_tui.widgets.quiet_static import QuietStatic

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
    """Two lines: ● REC and the session name; free disk. ``-alert`` when it stopped by itself."""

    DEFAULT_CSS = """
    RecordingStatus { height: auto; min-height: 2; }
    """
    """Intrinsic size only."""

    def show(self, reading: RecordingReading) -> None:
        """Redraw."""
        colours = self.app.theme_variables
        self.set_class(bool(reading.stopped_reason), "-alert")
        text = Text()
        if reading.recording:
            text.append("● REC ", style=f"bold {colours.get('error', '')}")
            text.append(reading.session[:34])
        elif reading.stopped_reason:
            text.append("■ STOPPED ", style=f"bold {colours.get('error', '')}")
            text.append(reading.stopped_reason[:60])
        else:
            text.append("○ not recording", style="dim")
        text.append("\nfree disk ")
        text.append(_size(reading.free_bytes), style="bold")
        self.show_text(text)


def _size(n: int | None) -> str:
    if n is None:
        return "–"
    for unit in ("B", "KB", "MB", "GB", "TB"):
        if n < 1024 or unit == "TB":
            return f"{n:.0f} {unit}" if unit == "B" else f"{n:.1f} {unit}"
        n /= 1024
    return "–"
