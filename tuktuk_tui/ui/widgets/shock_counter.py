"""The live view's shock counter: shocks of the seat since the lap started, and the last one's size.

One line under the recording panel, e.g. ``shocks 3 (2 road)  last +4.2 m/s²``: how many times
the seat's z passed the shock threshold since the lap's start (how many of them the wheel saw
first, the road's doing), and the last shock's dynamic seat z. The counting is
:class:`analysis.shock_counter.LiveShockCounter`, fed by
:class:`tuktuk_tui.fieldtest.live_shocks.LiveShocks`; this widget only shows its reading.
"""

from __future__ import annotations

from dataclasses import dataclass

from rich.text import Text

from tuktuk_tui.ui.widgets.quiet_static import QuietStatic

__all__ = ["ShockCounter", "ShockReading"]


@dataclass(frozen=True)
class ShockReading:
    """What the counter shows.

    count, road_count : shocks since the lap's start (or the connection, between laps) and how
        many of them the differential saw first.
    last_peak : the last shock's dynamic seat z, m/s² (signed), None before the first.
    settling : the gravity level is still being measured (nothing is counted yet).
    threshold : |dynamic seat z| a shock reaches, m/s².
    """

    count: int
    road_count: int
    last_peak: float | None
    settling: bool
    threshold: float


class ShockCounter(QuietStatic):
    """``shocks N (R road)  last ±P m/s²``, one line; ``-shock`` while the last one is new."""

    DEFAULT_CSS = """
    ShockCounter { height: 1; }
    """
    """One row: it fits under the recording panel at 80×24."""

    def show(self, reading: ShockReading | None) -> None:
        """Redraw (None: no samples yet)."""
        text = Text()
        if reading is None or reading.settling:
            text.append("shocks: settling…", style="dim")
        else:
            text.append("shocks ")
            text.append(str(reading.count), style="bold")
            if reading.road_count:
                text.append(f" ({reading.road_count} road)")
            if reading.last_peak is not None:
                text.append("  last ")
                text.append(f"{reading.last_peak:+.1f}", style="bold")
                text.append(" m/s²")
            elif reading.count == 0:
                text.append(f"  (≥ {reading.threshold:g} m/s²)", style="dim")
        self.show_text(text)
