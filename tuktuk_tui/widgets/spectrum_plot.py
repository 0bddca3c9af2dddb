"""Live spectrum with the sprung and unsprung peaks marked and the 4–8 Hz band shaded."""

from __future__ import annotations

import numpy as np
from textual_plotext import PlotextPlot

__all__ = ["SpectrumPlot", "COMFORT_BAND_HZ"]

#: ISO 2631-1 Wk is most sensitive between 4 and 8 Hz (Annex A); the paper's band-stop (eq. 48)
#: targets the same band, so it is shaded on every spectrum.
COMFORT_BAND_HZ = (4.0, 8.0)


class SpectrumPlot(PlotextPlot):
    """Spectra of seat z and differential z; the peaks come from ``analysis.spectra``."""

    caption: str = ""
    """The title line with both peak frequencies written out."""

    def show(self, frequency_hz: np.ndarray, seat: np.ndarray, diff: np.ndarray,
             sprung_hz: float | None, unsprung_hz: float | None, f_max: float = 20.0) -> None:
        """Redraw: spectra (same length as ``frequency_hz``) and the two peak frequencies."""
        plt = self.plt
        plt.clear_data()
        sprung = "–" if sprung_hz is None else f"{sprung_hz:.2f}"
        unsprung = "–" if unsprung_hz is None else f"{unsprung_hz:.1f}"
        self.caption = f"spectrum z  sprung {sprung} Hz  unsprung {unsprung} Hz"
        plt.title(self.caption)
        keep = (frequency_hz > 0) & (frequency_hz <= f_max)
        if keep.sum() >= 2:
            f = frequency_hz[keep]
            s, d = seat[keep], diff[keep]
            top = float(max(s.max(initial=0.0), d.max(initial=0.0)) or 1.0) * 1.1
            lo, hi = COMFORT_BAND_HZ
            # the band as a filled rectangle behind the spectra
            plt.plot([lo, lo, hi, hi], [0, top, top, 0], color="gray", fillx=True,
                     marker="░")
            # Welch bins up to f_max are few (≈45 at 0.45 Hz resolution): no decimation needed
            plt.plot(f.tolist(), d.tolist(), color="orange", marker="hd")
            plt.plot(f.tolist(), s.tolist(), color="cyan", marker="hd")
            for peak, color in ((sprung_hz, "cyan"), (unsprung_hz, "orange")):
                if peak is not None and 0 < peak <= f_max:
                    plt.vline(peak, color)
            plt.xlim(0.0, f_max)
            plt.ylim(0.0, top)
        plt.xlabel("Hz")
        self.refresh()
