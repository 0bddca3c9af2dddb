"""Link health: frames/s, lost frames, CRC errors, reconnects, silence and the link state."""

from __future__ import annotations

from dataclasses import dataclass

from rich.text import Text

from tuktuk_tui.safe_text import printable

from tuktuk_tui.ui.widgets.quiet_static import QuietStatic

__all__ = ["LinkHealth", "LinkReading"]


@dataclass(frozen=True)
class LinkReading:
    """Figures from the acquisition's statistics, as the panel shows them."""

    state: str
    """``connecting`` / ``streaming`` / ``reconnecting`` / ``silent`` / ``closed``."""
    frames_per_s: float
    lost_percent: float
    crc_errors: int
    reconnects: int
    silence_s: float
    port: str = ""
    detail: str = ""
    gaps: int = 0
    """Gaps written to the session (link losses, missing frames)."""


class LinkHealth(QuietStatic):
    """Four lines; the state word takes the ``-bad`` class when the link is not streaming."""

    DEFAULT_CSS = """
    LinkHealth { height: auto; min-height: 4; }
    """
    """Intrinsic size only; colours in tuktuk.tcss."""

    def show(self, reading: LinkReading) -> None:
        """Redraw with new figures."""
        bad = reading.state != "streaming"
        self.set_class(bad, "-bad")
        colours = self.app.theme_variables
        text = Text()
        text.append("link ", style="bold")
        text.append(reading.state.upper() if bad else reading.state,
                    style=f"bold {colours.get('error' if bad else 'success', '')}")
        if reading.detail:
            # the rest of the state line only: a wrapped detail pushed the recording panel's
            # last line out of the side column at 80×24
            room = (self.content_size.width or 40) - len(text.plain) - 1
            if room >= 4:
                shown = printable(reading.detail)
                detail = shown if len(shown) <= room else shown[: room - 1] + "…"
                text.append(f" {detail}", style="dim")
        text.append(f"\n{reading.frames_per_s:4.0f} fr/s  lost {reading.lost_percent:.1f} %")
        text.append(f"\nCRC {reading.crc_errors}  reconn {reading.reconnects}  gaps {reading.gaps}")
        text.append(f"\nsilence {reading.silence_s:.1f} s")
        self.show_text(text)
