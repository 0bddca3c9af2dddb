"""The comfort gauge: running Wk r.m.s. (1 s) and a_w since the lap started, against the
ISO 2631-1 Annex C comfort bands in colour."""

from __future__ import annotations

from dataclasses import dataclass

from rich.text import Text

from tuktuk_tui.ui.widgets.quiet_static import QuietStatic

__all__ = ["ComfortGauge", "ComfortReading", "ANNEX_C_SCALE"]

#: Annex C band edges used only to draw the scale (the label itself comes from analysis):
#: (lower edge of the band's own colour, colour variable, short name).
ANNEX_C_SCALE: tuple[tuple[float, str, str], ...] = (
    (0.0, "success", "not uncomf."),
    (0.315, "success", "a little"),
    (0.63, "warning", "fairly"),
    (1.0, "warning", "uncomf."),
    (1.6, "error", "very"),
    (2.5, "error", "extremely"),
)
_SCALE_MAX = 2.5


@dataclass(frozen=True)
class ComfortReading:
    """What the gauge shows (all values from ``analysis.iso2631``)."""

    running_rms: float | None
    """Wk-weighted running r.m.s., τ = 1 s (ISO 2631-1 6.3.1), m/s²."""
    a_w: float | None
    """Wk-weighted r.m.s. since the lap started (ISO 2631-1 6.1), m/s²; None outside a lap."""
    label: str
    """Annex C reaction for the shown value (the paper's first-band rule)."""
    overlap: tuple[str, ...] = ()
    """Every Annex C band that contains the value (the bands overlap by design)."""
    band: int = 0
    """0..5: index of ``label`` in Annex C order, for the colour."""


class ComfortGauge(QuietStatic):
    """A few lines of text and a coloured bar; updated by the live screen's timer."""

    DEFAULT_CSS = """
    ComfortGauge { height: auto; min-height: 5; }
    """
    """Five lines: title, two values, the label, the bar."""

    def show(self, reading: ComfortReading) -> None:
        """Redraw with a new reading; sets the ``band-N`` class so the border takes its colour."""
        for i in range(6):
            self.set_class(i == reading.band, f"band-{i}")
        colours = self.app.theme_variables
        text = Text()
        text.append("comfort  Wk seat z\n", style="bold")
        text.append("1 s  ")
        text.append(_value(reading.running_rms), style="bold")
        text.append("\nlap  ")
        text.append(_value(reading.a_w), style="bold")
        text.append("\n")
        band_colour = colours.get(ANNEX_C_SCALE[min(reading.band, 5)][1], "")
        text.append(reading.label or "–", style=f"bold {band_colour}")
        width = max(10, self.content_size.width or 24)
        if len(reading.overlap) > 1:
            # Annex C bands overlap; the other band is named only when it fits on the label's
            # line: a wrapped label took the bar's row, and the panel below lost its last line.
            also = " (also " + ", ".join(o for o in reading.overlap if o != reading.label) + ")"
            if len(reading.label or "–") + len(also) <= width:
                text.append(also, style="dim")
        text.append("\n")
        shown = reading.a_w if reading.a_w is not None else reading.running_rms
        marker = None if shown is None else min(width - 1, int(shown / _SCALE_MAX * width))
        for column in range(width):
            value = column / width * _SCALE_MAX
            colour = ANNEX_C_SCALE[0][1]
            for edge, name, _ in ANNEX_C_SCALE:
                if value >= edge:
                    colour = name
            style = colours.get(colour, "")
            text.append("█" if column == marker else "▁", style=style)
        self.show_text(text)


def _value(value: float | None) -> str:
    return "  –   m/s²" if value is None else f"{value:5.3f} m/s²"
