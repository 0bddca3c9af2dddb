"""Every figure the tool draws, through ONE matplotlib renderer (Agg, no pyplot state).

The report bundle's figures (comfort, segments, spectra, transmissibility, modal check, tuning)
and ``tuktuk tune --plots`` are drawn here with the same fonts, sizes and metadata, so two runs
give the same bytes.
"""

from __future__ import annotations

import io
import math
from typing import Callable

from tuktuk_tui.bundle.tables import value_of

__all__ = ["render_figures", "coherent_transmissibility", "data_figure", "png_bytes", "FIG_DPI"]

#: Resolution of the PNG figures, dots per inch.
FIG_DPI = 100

#: One style for every figure: a font every machine has, a fixed SVG id salt.
_STYLE = {"font.family": "DejaVu Sans", "svg.hashsalt": "tuktuk", "path.simplify": True}


_BANDS = (
    (0.0, 0.315, "not uncomfortable", "#d8f0d8"),
    (0.315, 0.63, "a little uncomfortable", "#eef5c8"),
    (0.63, 1.0, "fairly uncomfortable", "#fbeec0"),
    (1.0, 1.6, "uncomfortable", "#fbd9b8"),
    (1.6, 2.5, "very uncomfortable", "#f7c2b0"),
    (2.5, 10.0, "extremely uncomfortable", "#f0a8a8"),
)


def _new_figure(width: float, height: float, **margins: float):
    """A figure with fixed margins (constrained layout costs more than the rest of the figure)."""
    from matplotlib.figure import Figure

    fig = Figure(figsize=(width, height), dpi=FIG_DPI)
    adjust = {"left": 0.1, "right": 0.97, "top": 0.92, "bottom": 0.14, "hspace": 0.3, "wspace": 0.3}
    adjust.update(margins)
    fig.subplots_adjust(**adjust)
    return fig


def _lap_tag(row) -> str:
    return f"L{row.lap_id}\n{row.speed_kmh:g} km/h r{row.run}"


def _fig_comfort(report):
    laps = report.comfort.laps()
    if not laps:
        return None
    fig = _new_figure(8, 4.2, bottom=0.15)
    ax = fig.add_subplot()
    values = [value_of(r.a_v) if r.a_v.valid else value_of(r.axis("z").a_w) if r.axis("z") else math.nan for r in laps]
    top = max([v for v in values if math.isfinite(v)] + [0.4]) * 1.25
    for lo, hi, name, colour in _BANDS:
        if lo < top:
            ax.axhspan(lo, min(hi, top), color=colour, zorder=0)
            ax.text(len(laps) - 0.45, min((lo + min(hi, top)) / 2, top * 0.97), name,
                    ha="right", va="center", fontsize=7, color="#555")
    x = list(range(len(laps)))
    speeds = sorted({r.speed_kmh for r in laps})
    cmap = ("#1f77b4", "#ff7f0e", "#2ca02c", "#9467bd", "#8c564b", "#e377c2")
    colours = [cmap[speeds.index(r.speed_kmh) % len(cmap)] for r in laps]
    ax.bar(x, [v if math.isfinite(v) else 0 for v in values], color=colours, zorder=2)
    for xi, v in zip(x, values):
        if math.isfinite(v):
            ax.text(xi, v, f"{v:.3f}", ha="center", va="bottom", fontsize=8, zorder=3)
    ax.set_xticks(x, [_lap_tag(r) for r in laps], fontsize=8)
    ax.set_xlim(-0.6, len(laps) - 0.4)
    ax.set_ylim(0, top)
    label = "a_v (m/s²)" if all(r.a_v.valid for r in laps) else "a_wz (m/s², a_v not valid)"
    ax.set_ylabel(label)
    ax.set_title("Seat comfort per lap (ISO 2631-1 total value, Annex C bands)")
    return fig


def _fig_segments(report):
    """a_v (or a_wz) of every segment of every lap as a grid: which stretch of road is worst."""
    segs = [r for r in report.comfort.rows if r.scope == "segment"]
    laps = report.comfort.laps()
    if not segs or not laps:
        return None
    import numpy as np

    names = list(dict.fromkeys(r.segment for r in segs))
    use_av = all(r.a_v.valid for r in segs)
    grid = np.full((len(laps), len(names)), np.nan)
    for r in segs:
        i = next(k for k, lap in enumerate(laps) if lap.lap_id == r.lap_id)
        z = r.axis("z")
        v = value_of(r.a_v) if use_av else (value_of(z.a_w) if z else math.nan)
        grid[i, names.index(r.segment)] = v
    height = 1.5 + 0.35 * len(laps)
    fig = _new_figure(8, height, left=0.14, right=0.99, bottom=1.05 / height, top=1 - 0.3 / height)
    ax = fig.add_subplot()
    im = ax.imshow(grid, aspect="auto", cmap="YlOrRd", interpolation="nearest")
    lo, hi = np.nanmin(grid), np.nanmax(grid)
    for (i, j), v in np.ndenumerate(grid):
        if math.isfinite(v):
            dark = hi > lo and (v - lo) / (hi - lo) > 0.6
            ax.text(j, i, f"{v:.2f}", ha="center", va="center", fontsize=6,
                    color="white" if dark else "black")
    ax.set_xticks(range(len(names)), names, rotation=60, ha="right", fontsize=7)
    ax.set_yticks(range(len(laps)), [f"L{r.lap_id} {r.speed_kmh:g} km/h r{r.run}" for r in laps],
                  fontsize=7)
    fig.colorbar(im, ax=ax, pad=0.01, label="a_v (m/s²)" if use_av else "a_wz (m/s²)")
    ax.set_title("Comfort per segment and lap (ISO 2631-1 " + ("a_v" if use_av else "a_wz") + ")",
                 fontsize=10)
    return fig


def _fig_psd(report):
    speeds = report.spectra.speeds
    if not report.spectra.available or not speeds:
        return None
    fig = _new_figure(8, 5.5, left=0.11, bottom=0.09, top=0.94, hspace=0.25)
    ax1, ax2 = fig.subplots(2, 1, sharex=True)
    for s in speeds:
        tag = "all" if s.speed_kmh is None else f"{s.speed_kmh:g} km/h"
        f = s.frequency_hz
        for ax, psd, peak in ((ax1, s.psd_seat_z, s.sprung_peak_hz),
                              (ax2, s.psd_diff_z, s.unsprung_peak_hz)):
            if not psd:
                continue
            label = f"{tag}: peak {peak.value:.2f} Hz" if peak.valid else f"{tag}: no peak"
            line = ax.semilogy(f[1:], psd[1:], label=label, lw=1)[0]
            if peak.valid:
                i = min(range(len(f)), key=lambda k: abs(f[k] - peak.value))
                ax.plot(f[i], psd[i], "o", color=line.get_color(), ms=6, mec="k", mew=0.6)
    ax1.set_title("Seat z (sprung mass): PSD, body-mode peak marked")
    ax2.set_title("Differential z (unsprung mass): PSD, wheel-mode peak marked")
    for ax, sensor in ((ax1, "seat z"), (ax2, "differential z")):
        ax.set_ylabel("PSD ((m/s²)²/Hz)")
        ax.grid(True, which="major", lw=0.3)
        if ax.get_legend_handles_labels()[0]:
            ax.legend(fontsize=8)
        else:  # a sensor that was not recorded: say so instead of an empty legend
            ax.text(0.5, 0.5, f"{sensor} not recorded", transform=ax.transAxes, ha="center",
                    va="center", color="0.4")
    ax2.set_xlabel("frequency (Hz)")
    ax2.set_xlim(0, min(30.0, speeds[0].frequency_hz[-1]))
    return fig


#: Below this coherence the transmissibility figure leaves |T| out (the CSV keeps every bin).
_MIN_COHERENCE = 0.5


def coherent_transmissibility(speed_spectrum, min_coherence: float = _MIN_COHERENCE):
    """|T| of a :class:`~analysis.report.SpeedSpectrum` with NaN where γ² < ``min_coherence``.

    Where the coherence says nothing (no road input at that frequency) |T| is noise, not a
    response; the figure leaves it out.
    """
    import numpy as np

    coh = np.asarray(speed_spectrum.coherence, dtype=float)
    return np.where(coh >= min_coherence, np.asarray(speed_spectrum.transmissibility, float), np.nan)


def _fig_transmissibility(report):
    speeds = [s for s in report.spectra.speeds if s.transmissibility]
    if not report.spectra.available or not speeds:
        return None
    fig = _new_figure(8, 5.5, left=0.11, bottom=0.09, top=0.94, hspace=0.25)
    ax1, ax2 = fig.subplots(2, 1, sharex=True)
    for s in speeds:
        tag = "all" if s.speed_kmh is None else f"{s.speed_kmh:g} km/h"
        f = s.transmissibility_frequency_hz
        mag = coherent_transmissibility(s)
        ax1.semilogy(f[1:], mag[1:], label=tag, lw=1)
        ax2.plot(f[1:], s.coherence[1:], label=tag, lw=1)
    ax1.axhline(1.0, color="k", lw=0.6, ls="--")
    ax1.set_ylabel(f"|T| seat z / diff z (γ² ≥ {_MIN_COHERENCE:g})")
    ax1.set_title("Transmissibility differential → seat (H1 estimate)")
    ax2.set_ylabel("coherence γ²")
    ax2.set_ylim(0, 1.05)
    ax2.set_xlabel("frequency (Hz)")
    ax2.set_xlim(0, min(30.0, speeds[0].transmissibility_frequency_hz[-1]))
    for ax in (ax1, ax2):
        ax.grid(True, which="major", lw=0.3)
        ax.legend(fontsize=8)
    return fig


def _fig_modal(report):
    checks = report.modal.checks
    if not report.modal.available or not checks:
        return None
    fig = _new_figure(8, 4.2, top=0.84, bottom=0.1, left=0.08, wspace=0.25)
    modes = list(dict.fromkeys(c.mode for c in checks))
    axes = fig.subplots(1, len(modes), squeeze=False)[0]
    for ax, mode in zip(axes, modes):
        mine = [c for c in checks if c.mode == mode]
        lo, hi = mine[0].measured_range_hz
        tol = mine[0].tolerance
        ax.axhspan(lo * (1 - tol), hi * (1 + tol), color="#cfe3f5", label=f"measured ±{tol:.0%}")
        ax.axhspan(lo, hi if hi > lo else lo * 1.002, color="#1f77b4", alpha=0.6,
                   label=f"measured {lo:.2f}–{hi:.2f} Hz")
        for i, c in enumerate(mine):
            colour = "#2a2" if c.passed else "#c00"
            ax.plot(i, value_of(c.model_hz), "D", color=colour, ms=8, mec="k")
            ax.annotate(f"{value_of(c.model_hz):.3g} Hz\n{'pass' if c.passed else 'FAIL'} "
                        f"({100 * c.relative_difference:+.0f} %)", (i, value_of(c.model_hz)),
                        textcoords="offset points", xytext=(8, -4), fontsize=7, color=colour)
        ax.set_xticks(range(len(mine)), [c.model for c in mine], fontsize=8)
        ax.set_xlim(-0.5, len(mine) - 0.1)
        top = max([hi * (1 + tol)] + [value_of(c.model_hz) for c in mine if math.isfinite(value_of(c.model_hz))])
        ax.set_ylim(0, top * 1.2)
        ax.set_title(f"{mode}", fontsize=10)
        ax.set_ylabel("natural frequency (Hz)")
        ax.legend(fontsize=7, loc="lower right")
    fig.suptitle("Modal check: model (diamond) against the measured peaks, 10 % rule")
    return fig


def _fig_tuning(report):
    rows = report.tuning.rows
    if not report.tuning.available or not rows:
        return None
    fig = _new_figure(8, 5.5, bottom=0.11, top=0.94, hspace=0.15)
    ax1, ax2 = fig.subplots(2, 1, sharex=True)
    x = list(range(len(rows)))
    for ax, key, ylabel in ((ax1, "a_w", "a_w body, Wk (m/s²)"),
                            (ax2, "travel_rms", "suspension travel r.m.s. (mm)")):
        scale = 1000.0 if key == "travel_rms" else 1.0
        orig = [scale * value_of(getattr(r, f"original_{key}")) for r in rows]
        rec = [scale * value_of(getattr(r, f"recommended_{key}")) for r in rows]
        ax.bar([i - 0.2 for i in x], orig, 0.4, label="original", color="#7f7f7f")
        ax.bar([i + 0.2 for i in x], rec, 0.4, label="recommended", color="#2ca02c")
        for i, (o, r) in enumerate(zip(orig, rec)):
            if math.isfinite(o) and o > 0 and math.isfinite(r):
                ax.text(i + 0.2, r, f"{100 * (r / o - 1):+.0f} %", ha="center", va="bottom", fontsize=7)
        finite = [v for v in orig + rec if math.isfinite(v)]
        if finite:
            ax.set_ylim(0, 1.15 * max(finite))
        ax.set_ylabel(ylabel)
        ax.legend(fontsize=8, loc="lower right")
    ax1.set_title("Tuning on this recording's laps: comfort (top) and rattle space (bottom)")
    ax2.set_xticks(x, [f"L{r.lap_id}\n{r.speed_kmh:g} km/h r{r.run}" for r in rows], fontsize=8)
    return fig


_FIGURES: dict[str, Callable] = {
    "comfort": _fig_comfort,
    "segments": _fig_segments,
    "psd": _fig_psd,
    "transmissibility": _fig_transmissibility,
    "modal": _fig_modal,
    "tuning": _fig_tuning,
}


def png_bytes(fig) -> bytes:
    """The figure as PNG bytes at :data:`FIG_DPI`, with no Software chunk and no timestamp."""
    from matplotlib.backends.backend_agg import FigureCanvasAgg

    FigureCanvasAgg(fig)
    buf = io.BytesIO()
    # No Software chunk and no timestamp: the PNG is a function of the figure only.
    fig.savefig(buf, format="png", dpi=FIG_DPI, metadata={"Software": None})
    return buf.getvalue()


def data_figure(data):
    """An :class:`analysis.tuning.Figure` (named line series, or a surface) as a figure.

    ``tuktuk tune --plots`` draws its response surfaces and Bode plots through this, so they
    share the report's fonts, sizes and metadata.
    """
    import matplotlib

    with matplotlib.rc_context(_STYLE):
        return _draw_data_figure(data)


def _draw_data_figure(data):
    fig = _new_figure(8, 5, left=0.1, bottom=0.12, top=0.92)
    ax = fig.add_subplot()
    if data.kind == "surface":
        mesh = ax.pcolormesh(data.x, data.y, data.z.T, shading="nearest")
        fig.colorbar(mesh, ax=ax, label="m/s²")
    else:
        for label, values in data.series.items():
            ax.plot(data.x, values, label=label)
        ax.legend()
        ax.grid(True, which="both", alpha=0.3)
    if data.log_x:
        ax.set_xscale("log")
    if data.log_y:
        ax.set_yscale("log")
    ax.set_xlabel(data.x_label)
    ax.set_ylabel(data.y_label)
    ax.set_title(data.title)
    return fig


def render_figures(report) -> dict[str, bytes]:
    """All figures that the report has data for, as PNG bytes (name → bytes)."""
    import matplotlib

    out: dict[str, bytes] = {}
    with matplotlib.rc_context(_STYLE):
        for name, make in _FIGURES.items():
            fig = make(report)
            if fig is not None:
                out[name] = png_bytes(fig)
    return out
