"""Live spectrum with the sprung and unsprung peaks marked and the 4–8 Hz band shaded.

The power spectral densities are drawn on a logarithmic axis in (m/s²)²/Hz, ticks at powers
of ten: the differential's wheel peak is often a hundred times the seat's body peak, which on
one linear scale was a flat line at the bottom; on its own scale each curve would lose the
unit and the comparison (their distance is the transmissibility). The ticks are placed on
the plot's rows for the size it is drawn at, so a resized or frozen plot keeps true ticks.
The bottom line is the legend, the unit and what is averaged.

The plotext build (≈ 6 ms, 20–70 ms on a loaded 2-core machine, bench/bench_app.py) need not
run on the event loop: :meth:`SpectrumPlot.prepare` builds the picture on a private plotext
figure in the caller's thread (the live screen's spectrum worker), and :meth:`render` hands
the finished text over when the size and theme still match; otherwise it builds as before.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from rich.text import Text
from textual_plotext import PlotextPlot
from textual_plotext.plot import Plot

__all__ = ["SpectrumPlot", "SpectrumPicture", "COMFORT_BAND_HZ", "PSD_UNIT", "log_axis",
           "peak_label"]

#: ISO 2631-1 Wk is most sensitive between 4 and 8 Hz (Annex A); the paper's band-stop (eq. 48)
#: targets the same band, so it is shaded on every spectrum.
COMFORT_BAND_HZ = (4.0, 8.0)
#: The unit of the y axis (a Welch PSD of acceleration).
PSD_UNIT = "(m/s²)²/Hz"
#: Decades shown at least below the highest peak (the body peak of a seat on soft springs
#: lies 1-3 decades below the wheel peak of the differential).
MIN_DECADES = 4
#: plotext's rows outside the canvas: title, the two box edges, x ticks, x label.
_FRAME_ROWS = 5
_SEAT_STYLE, _DIFF_STYLE = "color(6)", "color(3)"  # plotext's "cyan" and "orange"


def log_axis(peak: float, rows: int) -> tuple[int, int, list[int]]:
    """The log10 range (low, high) and the tick exponents for a canvas ``rows`` high: the top
    is the first power of ten above ``peak``, every row is the same whole number of decades
    (so each tick sits on its row), and at least :data:`MIN_DECADES` are shown.

    Examples
    --------
    >>> log_axis(4.3, 4)
    (-5, 1, [-5, -3, -1, 1])
    >>> log_axis(0.02, 5)
    (-5, -1, [-5, -4, -3, -2, -1])
    """
    top = math.ceil(math.log10(peak)) if peak > 0 and math.isfinite(peak) else 0
    rows = max(2, rows)
    step = max(1, math.ceil(MIN_DECADES / (rows - 1)))
    low = top - step * (rows - 1)
    return low, top, list(range(low, top + 1, step))


def _tick_label(exponent: int) -> str:
    return {-2: "0.01", -1: "0.1", 0: "1", 1: "10", 2: "100"}.get(exponent, f"1e{exponent}")


def peak_label(peak_hz: float | None, range_hz: tuple[float, float] | None,
               decimals: int) -> str:
    """A peak frequency as the caption writes it: ``–`` when none, ``7.4–11.3`` (where the
    peak may lie) when it is broader than its bin, else the value alone.

    A broad peak's value is the power centroid of the bins as high as the maximum (see
    :func:`analysis.spectral_peaks.find_peak`), which need not sit in the middle of that range: a
    "centroid ± half the range" readout reached outside the band searched ("11.0±6.6" for a
    5–20 Hz band), so the range itself is written; the plot's line marks the centroid.
    """
    if peak_hz is None:
        return "–"
    if range_hz is None:
        return f"{peak_hz:.{decimals}f}"
    return f"{range_hz[0]:.{decimals}f}–{range_hz[1]:.{decimals}f}"


@dataclass(frozen=True)
class SpectrumPicture:
    """A spectrum drawn in advance: the text for one size and theme, and its caption."""

    size: tuple[int, int]
    theme: str
    caption: str
    text: Text


class SpectrumPlot(PlotextPlot):
    """Spectra of seat z and differential z; the peaks come from ``analysis.spectra``."""

    caption: str = ""
    """The title line with both peak frequencies written out."""

    _picture: SpectrumPicture | None = None
    _worker_plot: Plot | None = None
    _captions: tuple[str, ...] = ()
    _footer: Text | None = None
    _args: tuple | None = None
    _note: str = ""
    _drawn_size: tuple[int, int] = (0, 0)

    def show(self, frequency_hz: np.ndarray, seat: np.ndarray, diff: np.ndarray,
             sprung_hz: float | None, unsprung_hz: float | None, f_max: float = 20.0, *,
             sprung_range_hz: tuple[float, float] | None = None,
             unsprung_range_hz: tuple[float, float] | None = None,
             picture: SpectrumPicture | None = None, note: str = "") -> None:
        """Redraw: spectra (same length as ``frequency_hz``) and the two peak frequencies.

        ``sprung_range_hz``/``unsprung_range_hz``: where a broad peak may lie (``None``:
        resolved to its bin, the value alone is written). ``picture``: the same drawing made by :meth:`prepare` (used by
        :meth:`render` if the size and theme are still the ones it was made for). ``note``:
        what is averaged, written beside the axis unit.
        """
        self._args = (frequency_hz, seat, diff, sprung_hz, unsprung_hz, f_max, sprung_range_hz,
                      unsprung_range_hz)
        self._note = note
        self._drawn_size = (self.size.width, self.size.height)
        self._captions, self._footer = _draw(self.plt, *self._args, *self._drawn_size, note)
        self.caption = picture.caption if picture is not None else self._captions[0]
        self._picture = picture
        self.refresh()

    def prepare(self, frequency_hz: np.ndarray, seat: np.ndarray, diff: np.ndarray,
                sprung_hz: float | None, unsprung_hz: float | None, f_max: float = 20.0, *,
                sprung_range_hz: tuple[float, float] | None = None,
                unsprung_range_hz: tuple[float, float] | None = None,
                size: tuple[int, int], theme: str, note: str = "") -> SpectrumPicture:
        """Build the picture :meth:`show` would draw, at ``size`` in plotext theme ``theme``.

        Safe in one worker thread at a time: it touches only a private figure, never the
        widget's own (which :meth:`render` may be building on the event loop meanwhile).
        """
        if self._worker_plot is None:
            self._worker_plot = Plot()
        plt = self._worker_plot
        captions, footer = _draw(plt, frequency_hz, seat, diff, sprung_hz, unsprung_hz, f_max,
                                 sprung_range_hz, unsprung_range_hz, size[0], size[1], note)
        # The same steps as PlotextPlot.render, on the private figure.
        plt.plotsize(*size)
        plt._set_size(*size)
        plt.theme(theme)
        caption, text = _build(plt, captions, footer)
        return SpectrumPicture(size, theme, caption, text)

    def waiting(self, note: str) -> None:
        """No spectrum yet: the caption says why (``waiting for 4 s without gaps ...``)."""
        self.plt.clear_data()
        words = note.split(": ")
        self._captions = tuple(dict.fromkeys(
            c for c in (note, words[0], "waiting") if not self.size.width
            or len(c) <= self.size.width)) or ("waiting",)
        self.plt.title(self._captions[0])
        self.plt.xlabel("Hz")
        self.caption = self._captions[0]
        self._picture = None
        self._args = self._footer = None
        self.refresh()

    def plotext_theme(self) -> str:
        """The plotext theme name :meth:`render` uses now (read on the event loop)."""
        return self._get_plotext_theme_name(self.app.theme)

    def render(self):
        """The prepared picture when it fits, else the plotext build on the spot."""
        picture = self._picture
        if (picture is not None and picture.size == (self.size.width, self.size.height)
                and picture.theme == self.plotext_theme()):
            return picture.text
        if not self._captions:
            return super().render()
        size = (self.size.width, self.size.height)
        if self._args is not None and size != self._drawn_size:
            # another size (a frozen plot's border, a resize): the ticks go on its rows
            self._drawn_size = size
            self._captions, self._footer = _draw(self.plt, *self._args, *size, self._note)
        # PlotextPlot.render's steps, with the caption shortened until plotext shows it
        self.plt.plotsize(*size)
        self.plt._set_size(*size)
        self.plt.theme(self.plotext_theme())
        self.caption, text = _build(self.plt, self._captions, self._footer)
        return text


def _draw(plt: Plot, frequency_hz: np.ndarray, seat: np.ndarray, diff: np.ndarray,
          sprung_hz: float | None, unsprung_hz: float | None, f_max: float,
          sprung_range_hz: tuple[float, float] | None,
          unsprung_range_hz: tuple[float, float] | None,
          width: int, height: int = 0, note: str = "") -> tuple[tuple[str, ...], Text]:
    """Put the spectra on ``plt`` (no build); returns the captions, longest first, that
    :func:`_build` tries in turn, and the legend line it puts under the plot."""
    plt.clear_data()
    sprung = peak_label(sprung_hz, sprung_range_hz, 2)
    unsprung = peak_label(unsprung_hz, unsprung_range_hz, 1)
    captions = (f"spectrum z  sprung {sprung} Hz  unsprung {unsprung} Hz",
                f"z  sprung {sprung} Hz  unsprung {unsprung} Hz",  # 80 columns: 50 wide
                f"sprung {sprung}  unsprung {unsprung} Hz")
    captions = tuple(c for c in captions if not width or len(c) <= width) or captions[-1:]
    plt.title(captions[0])
    keep = (frequency_hz > 0) & (frequency_hz <= f_max)
    if keep.sum() >= 2:
        f = frequency_hz[keep]
        s, d = seat[keep], diff[keep]
        peak = float(max(s.max(initial=0.0), d.max(initial=0.0)))
        low, top, ticks = log_axis(peak, (height or 9) - _FRAME_ROWS)
        floor = 10.0 ** low
        lo, hi = COMFORT_BAND_HZ
        # the band as a filled rectangle behind the spectra
        plt.plot([lo, lo, hi, hi], [low, top, top, low], color="gray", fillx=True,
                 marker="░")
        # Welch bins up to f_max are few (80 at 0.25 Hz resolution): no decimation needed;
        # braille: 4 dots a row, the most vertical detail a terminal cell gives
        for values, color in ((d, "orange"), (s, "cyan")):
            plt.plot(f.tolist(), np.log10(np.maximum(values, floor)).tolist(), color=color,
                     marker="braille")
        for peak_hz, color in ((sprung_hz, "cyan"), (unsprung_hz, "orange")):
            if peak_hz is not None and 0 < peak_hz <= f_max:
                plt.vline(peak_hz, color)
        plt.xlim(0.0, f_max)
        plt.ylim(low, top)
        plt.yticks(ticks, [_tick_label(k) for k in ticks])
    plt.xlabel("Hz")  # the row _build replaces with the legend
    return captions, _footer(note, width)


def _footer(note: str, width: int) -> Text:
    """``Hz ■ seat ■ diff (m/s²)²/Hz  12 s averaged, 3 segments``, the note shortened (then
    left out) when the line would not fit ``width``."""
    legend = Text.assemble("Hz ", ("■ seat", _SEAT_STYLE), " ", ("■ diff", _DIFF_STYLE),
                           f" {PSD_UNIT}")
    for text in (note, note.replace(" averaged", " avg")):
        if text and (not width or legend.cell_len + 2 + len(text) <= width):
            legend.append(f"  {text}", style="dim")
            break
    return legend


def _build(plt: Plot, captions: tuple[str, ...], footer: Text | None = None) -> tuple[str, Text]:
    """Build ``plt`` with the first of ``captions`` that plotext shows; (caption, text), the
    last row (the x label) replaced by ``footer``.

    plotext centres the title on the canvas, right of the y tick labels, and silently drops a
    title that would cross the right edge: at 80 columns (50 wide) a 47-character caption,
    or a 43-character one beside the 8-character ticks of a seat at rest, left the peak
    readout blank. The tick width is known only after the build, so a caption that did not
    make it is replaced by the next shorter one and the figure built again.
    """
    for caption in captions:
        plt.title(caption)
        text = Text.from_ansi(plt.build())
        if caption in text.plain.partition("\n")[0]:
            return caption, _with_footer(text, footer)
    return "", _with_footer(text, footer)


def _with_footer(text: Text, footer: Text | None) -> Text:
    """``text`` with its last line replaced by ``footer``, centred in the same width."""
    if footer is None:
        return text
    lines = text.split("\n")
    if len(lines) < 2:
        return text
    width = lines[-1].cell_len
    line = Text(" " * max(0, (width - footer.cell_len) // 2))
    line.append_text(footer)
    line.truncate(width, pad=True)
    return Text("\n").join([*lines[:-1], line])
