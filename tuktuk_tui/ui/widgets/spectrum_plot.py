"""Live spectrum with the sprung and unsprung peaks marked and the 4–8 Hz band shaded.

The plotext build (≈ 6 ms, 20–70 ms on a loaded 2-core machine, bench/bench_app.py) need not
run on the event loop: :meth:`SpectrumPlot.prepare` builds the picture on a private plotext
figure in the caller's thread (the live screen's spectrum worker), and :meth:`render` hands
the finished text over when the size and theme still match; otherwise it builds as before.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from rich.text import Text
from textual_plotext import PlotextPlot
from textual_plotext.plot import Plot

__all__ = ["SpectrumPlot", "SpectrumPicture", "COMFORT_BAND_HZ", "peak_label"]

#: ISO 2631-1 Wk is most sensitive between 4 and 8 Hz (Annex A); the paper's band-stop (eq. 48)
#: targets the same band, so it is shaded on every spectrum.
COMFORT_BAND_HZ = (4.0, 8.0)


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
        self._captions = _draw(self.plt, frequency_hz, seat, diff, sprung_hz, unsprung_hz,
                               f_max, sprung_range_hz, unsprung_range_hz, self.size.width,
                               note)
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
        captions = _draw(plt, frequency_hz, seat, diff, sprung_hz, unsprung_hz, f_max,
                         sprung_range_hz, unsprung_range_hz, size[0], note)
        # The same steps as PlotextPlot.render, on the private figure.
        plt.plotsize(*size)
        plt._set_size(*size)
        plt.theme(theme)
        caption, text = _build(plt, captions)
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
        # PlotextPlot.render's steps, with the caption shortened until plotext shows it
        self.plt.plotsize(self.size.width, self.size.height)
        self.plt._set_size(self.size.width, self.size.height)
        self.plt.theme(self.plotext_theme())
        self.caption, text = _build(self.plt, self._captions)
        return text


def _draw(plt: Plot, frequency_hz: np.ndarray, seat: np.ndarray, diff: np.ndarray,
          sprung_hz: float | None, unsprung_hz: float | None, f_max: float,
          sprung_range_hz: tuple[float, float] | None,
          unsprung_range_hz: tuple[float, float] | None,
          width: int, note: str = "") -> tuple[str, ...]:
    """Put the spectra on ``plt`` (no build); returns the captions, longest first, that
    :func:`_build` tries in turn."""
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
        top = float(max(s.max(initial=0.0), d.max(initial=0.0)) or 1.0) * 1.1
        lo, hi = COMFORT_BAND_HZ
        # the band as a filled rectangle behind the spectra
        plt.plot([lo, lo, hi, hi], [0, top, top, 0], color="gray", fillx=True,
                 marker="░")
        # Welch bins up to f_max are few (80 at 0.25 Hz resolution): no decimation needed
        plt.plot(f.tolist(), d.tolist(), color="orange", marker="hd")
        plt.plot(f.tolist(), s.tolist(), color="cyan", marker="hd")
        for peak, color in ((sprung_hz, "cyan"), (unsprung_hz, "orange")):
            if peak is not None and 0 < peak <= f_max:
                plt.vline(peak, color)
        plt.xlim(0.0, f_max)
        plt.ylim(0.0, top)
    plt.xlabel(f"Hz   {note}" if note and len(note) + 5 <= width else "Hz")
    return captions


def _build(plt: Plot, captions: tuple[str, ...]) -> tuple[str, Text]:
    """Build ``plt`` with the first of ``captions`` that plotext shows; (caption, text).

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
            return caption, text
    return "", text
