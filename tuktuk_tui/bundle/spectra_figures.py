"""Spectra figures: seat and differential PSD, transmissibility with its coherence.

The seat (sprung mass) and the differential (unsprung mass) are drawn on their own axes with
their own scales: the differential's wheel mode is one to two decades above the seat's body
mode, and on a shared scale the seat's 1 Hz peak would be a ripple at the bottom.
"""

from __future__ import annotations

from tuktuk_tui.bundle.figures import COLUMN_IN, SPEED_COLOURS, log_ticks, new_figure

__all__ = ["psd_figure", "transmissibility_figure", "coherent_transmissibility", "MIN_COHERENCE",
           "F_MAX_HZ"]

#: Below this coherence the transmissibility figure leaves |T| out (the CSV keeps every bin).
MIN_COHERENCE = 0.5
#: Upper end of the frequency axes, Hz: the weightings' band of interest for a vehicle.
F_MAX_HZ = 30.0


def coherent_transmissibility(speed_spectrum, min_coherence: float = MIN_COHERENCE):
    """|T| of a :class:`~analysis.report.SpeedSpectrum` with NaN where γ² < ``min_coherence``.

    Where the coherence says nothing (no road input at that frequency) |T| is noise, not a
    response; the figure leaves it out.
    """
    import numpy as np

    coh = np.asarray(speed_spectrum.coherence, dtype=float)
    return np.where(coh >= min_coherence, np.asarray(speed_spectrum.transmissibility, float), np.nan)


def _tag(s) -> str:
    return "all" if s.speed_kmh is None else f"{s.speed_kmh:g} km/h"


def _log_limits(ax, f_max: float) -> None:
    """y limits of a log axis from the lines' values below ``f_max`` only (own scale)."""
    import numpy as np

    values = []
    for line in ax.get_lines():
        x, y = (np.asarray(a, float) for a in line.get_data())
        keep = (x > 0) & (x <= f_max) & np.isfinite(y) & (y > 0)
        values.append(y[keep])
    values = np.concatenate(values) if values else np.empty(0)
    if values.size:
        ax.set_ylim(values.min() / 2.0, values.max() * 3.0)


def psd_figure(report):
    """PSD of seat z and of differential z per speed, each on its own axes, peaks marked."""
    speeds = report.spectra.speeds
    if not report.spectra.available or not speeds:
        return None
    fig = new_figure(COLUMN_IN, 4.6, left=0.2, bottom=0.1, top=0.94, right=0.97, hspace=0.42)
    ax1, ax2 = fig.subplots(2, 1)
    f_max = min(F_MAX_HZ, speeds[0].frequency_hz[-1])
    for k, s in enumerate(speeds):
        f = s.frequency_hz
        colour = SPEED_COLOURS[k % len(SPEED_COLOURS)]
        for ax, psd, peak in ((ax1, s.psd_seat_z, s.sprung_peak_hz),
                              (ax2, s.psd_diff_z, s.unsprung_peak_hz)):
            if not psd:
                continue
            label = f"{_tag(s)}: peak {peak.value:.2f} Hz" if peak.valid else f"{_tag(s)}: no peak"
            ax.semilogy(f[1:], psd[1:], label=label, color=colour)
            if peak.valid:
                i = min(range(len(f)), key=lambda j: abs(f[j] - peak.value))
                ax.plot(f[i], psd[i], "o", color=colour, ms=4, mec="k", mew=0.5)
    ax1.set_title("Seat z (sprung), body-mode peak", loc="left")
    ax2.set_title("Differential z (unsprung), wheel-mode peak", loc="left")
    for ax, sensor in ((ax1, "seat z"), (ax2, "differential z")):
        ax.set_ylabel("PSD ((m/s²)²/Hz)")
        ax.set_xlabel("frequency (Hz)")
        ax.set_xlim(0, f_max)
        ax.grid(True, which="major", lw=0.3)
        _log_limits(ax, f_max)
        log_ticks(ax)
        if ax.get_legend_handles_labels()[0]:
            ax.legend(loc="best")
        else:  # a sensor that was not recorded: say so instead of an empty legend
            ax.text(0.5, 0.5, f"{sensor} not recorded", transform=ax.transAxes, ha="center",
                    va="center", color="0.4")
    return fig


def transmissibility_figure(report):
    """|T| differential -> seat where coherent, and the coherence, per speed."""
    speeds = [s for s in report.spectra.speeds if s.transmissibility]
    if not report.spectra.available or not speeds:
        return None
    fig = new_figure(COLUMN_IN, 4.4, left=0.2, bottom=0.1, top=0.94, right=0.97, hspace=0.42)
    ax1, ax2 = fig.subplots(2, 1, sharex=True)
    for k, s in enumerate(speeds):
        colour = SPEED_COLOURS[k % len(SPEED_COLOURS)]
        f = s.transmissibility_frequency_hz
        ax1.semilogy(f[1:], coherent_transmissibility(s)[1:], label=_tag(s), color=colour)
        ax2.plot(f[1:], s.coherence[1:], label=_tag(s), color=colour)
    ax1.axhline(1.0, color="k", lw=0.6, ls="--", label="|T| = 1")
    ax1.set_ylabel("|T| seat/diff z (–)")
    ax1.set_title(f"Transmissibility (H1), drawn where γ² ≥ {MIN_COHERENCE:g}", loc="left")
    ax2.set_ylabel("coherence γ² (–)")
    ax2.set_title("Coherence differential z, seat z", loc="left")
    ax2.set_ylim(0, 1.05)
    ax2.set_xlabel("frequency (Hz)")
    ax2.set_xlim(0, min(F_MAX_HZ, speeds[0].transmissibility_frequency_hz[-1]))
    ax1.tick_params(labelbottom=True)
    ax1.set_xlabel("frequency (Hz)")
    log_ticks(ax1)
    for ax in (ax1, ax2):
        ax.grid(True, which="major", lw=0.3)
        ax.legend(loc="best")
    return fig

