"""The comfort gauge: the seat's total value a_v (Wd x, Wd y, Wk z; k = 1, ISO 2631-1 6.5 and
8.2.3), running (1 s) and since the lap started, its Annex C label printed next to the value it
was read from, and a scale of the Annex C bands drawn as a two-row ladder so that their
overlaps show (0.5-0.63 is both "a little" and "fairly")."""

from __future__ import annotations

import math
from dataclasses import dataclass

from rich.text import Text

from tuktuk_tui.ui.widgets.quiet_static import QuietStatic

__all__ = ["ComfortGauge", "ComfortReading", "BAND_COLOURS", "SCALE_M_S2", "scale_column",
           "comfort_line"]

#: Theme colour of each Annex C band, in Annex C order (not uncomfortable … extremely).
BAND_COLOURS = ("success", "success", "warning", "warning", "error", "error")
#: The scale runs logarithmically over these a_v (m/s²): the Annex C edges grow by about 1.6
#: per band, so every band gets about the same width, and a tuk-tuk's 0.2-0.8 m/s² is the
#: middle of the scale rather than its first few columns.
SCALE_M_S2 = (0.2, 3.2)
#: The edges written under the scale (the others show where the ladder's rows change).
_TICKS = (0.315, 0.63, 1.0, 1.6, 2.5)


@dataclass(frozen=True)
class ComfortReading:
    """What the gauge shows (all values from ``analysis.iso2631``)."""

    running_a_v: float | None
    """Seat a_v of the 1 s running r.m.s. of each axis (ISO 2631-1 6.3.1, 6.5), m/s²."""
    a_v: float | None
    """Seat a_v since the lap started (ISO 2631-1 6.1, 6.5), m/s²; None outside a lap."""
    label: str
    """Annex C reaction of the labelled value (``a_v`` in a lap, else ``running_a_v``)."""
    overlap: tuple[str, ...] = ()
    """Every Annex C band that contains the value (the bands overlap by design)."""
    band: int = 0
    """0..5: index of ``label`` in Annex C order, for the colour."""
    bands: tuple[tuple[str, float | None, float | None], ...] = ()
    """The Annex C table (label, lower, upper) the scale is drawn from
    (``analysis.iso2631.COMFORT_BANDS``); empty before the first evaluation."""

    @property
    def labelled(self) -> float | None:
        """The value the label was read from."""
        return self.a_v if self.a_v is not None else self.running_a_v


def comfort_line(value: float | None, label: str, width: int) -> str:
    """``a_v 0.529 m/s² a little uncomfortable``, shortened to ``width``: first the unit, then
    "uncomfortable" to "uncomf.", then two decimals; the label itself is never dropped.

    Examples
    --------
    >>> comfort_line(0.529, "a little uncomfortable", 80)
    'a_v 0.529 m/s² a little uncomfortable'
    >>> comfort_line(0.529, "a little uncomfortable", 28)
    'a_v 0.529 a little uncomf.'
    """
    if value is None:
        return "a_v  –"
    tries = (f"a_v {value:.3f} m/s² {label}", f"a_v {value:.3f} {label}",
             f"a_v {value:.3f} {label.replace('uncomfortable', 'uncomf.')}",
             f"a_v {value:.2f} {label.replace('uncomfortable', 'uncomf.')}")
    return next((t for t in tries if len(t) <= width), tries[-1])


def scale_column(a_v: float, width: int) -> int:
    """The column (0 … width − 1) of ``a_v`` on the logarithmic scale (clamped at its ends)."""
    lo, hi = SCALE_M_S2
    if a_v <= lo:
        return 0
    position = math.log(a_v / lo) / math.log(hi / lo)
    return max(0, min(width - 1, int(position * width)))


def _column_value(column: float, width: int) -> float:
    lo, hi = SCALE_M_S2
    return lo * (hi / lo) ** (column / width)


def _in_band(value: float, lower: float | None, upper: float | None) -> bool:
    return (lower is None or value >= lower) and (upper is None or value <= upper)


def _scale(reading: ComfortReading, width: int, colours: dict) -> Text:
    """Three rows: bands 1, 3, 5 (Annex C order) above bands 2, 4, 6 (neighbours overlap, so a
    ladder of two rows shows each overlap as columns lit in both), then the edges' values.
    The labelled value is a needle through both rows."""
    text = Text()
    shown = reading.labelled
    needle = None if shown is None else scale_column(shown, width)
    for row in (0, 1):
        for column in range(width):
            value = _column_value(column + 0.5, width)
            lit = [i for i, (_, lower, upper) in enumerate(reading.bands)
                   if i % 2 == row and _in_band(value, lower, upper)]
            if column == needle:
                text.append("┃", style="bold")
            elif lit:
                text.append("━", style=colours.get(BAND_COLOURS[lit[0]], ""))
            else:
                text.append(" ")
        text.append("\n")
    ticks = [" "] * width
    for edge in _TICKS:
        label = f"{edge:g}".lstrip("0") if edge < 1 else f"{edge:g}"
        start = scale_column(edge, width)
        if start + len(label) <= width and all(c == " " for c in ticks[max(0, start - 1):
                                                                      start + len(label)]):
            ticks[start:start + len(label)] = label
    text.append("".join(ticks), style="dim")
    return text


class ComfortGauge(QuietStatic):
    """Five lines: the values, the label line, the two-row band ladder and its edges."""

    DEFAULT_CSS = """
    ComfortGauge { height: auto; min-height: 5; }
    """

    def on_mount(self) -> None:
        """Say on hover what a_v is made of (the gauge has no room for the whole sentence)."""
        self.tooltip = ("seat total value a_v = √(a_wx² + a_wy² + a_wz²): Wd x, Wd y, Wk z, "
                        "k = 1 (ISO 2631-1 6.5, 8.2.3); 1 s running and since the lap start; "
                        "bands: Annex C, which overlap")

    def show(self, reading: ComfortReading) -> None:
        """Redraw with a new reading; sets the ``band-N`` class so the border takes its colour."""
        for i in range(6):
            self.set_class(i == reading.band, f"band-{i}")
        colours = self.app.theme_variables
        width = max(10, self.content_size.width or 28)
        text = Text()
        text.append("a_v", style="bold")
        values = f" 1 s {_value(reading.running_a_v)} lap {_value(reading.a_v)}"
        text.append(values + (" m/s²" if len(values) + 8 <= width else "") + "\n")
        band_colour = colours.get(BAND_COLOURS[min(reading.band, 5)], "")
        line = comfort_line(reading.labelled, reading.label or "–", width)
        text.append(line, style=f"bold {band_colour}")
        text.append("\n")
        text.append_text(_scale(reading, width, colours))
        self.show_text(text)


def _value(value: float | None) -> str:
    return "  –  " if value is None else f"{value:5.3f}"
