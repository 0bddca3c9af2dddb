"""The time history figure of a lap, drawn through the one renderer
(:mod:`tuktuk_tui.bundle.figures`): the 1 s running r.m.s. of each seat axis (ISO 2631-1 6.3.1,
x and y Wd, z Wk) above the z VDV accumulating since the lap's start (6.3.2), the helper's
segments as shaded bands, MTVV and the shocks marked (their table is ``tables/shocks.csv``).
"""

from __future__ import annotations

from tuktuk_tui.bundle.figures import (COLUMN_IN, RenderedFigure, SPEED_COLOURS, figure_style,
                                       new_figure, pdf_bytes, plain_label, png_bytes, svg_bytes)

__all__ = ["time_history_figure", "time_history_figures", "figure_name"]

_AXIS_COLOURS = {"x": SPEED_COLOURS[2], "y": SPEED_COLOURS[3], "z": SPEED_COLOURS[0]}


def figure_name(lap_events) -> str:
    """``time_history_lap<N>``: the figure's file name without extension."""
    return f"time_history_lap{lap_events.lap.lap}"


def time_history_figure(x):
    """The figure of one :class:`~tuktuk_tui.recording.road_events.LapEvents` (None without a
    time history)."""
    h = x.history
    if h is None:
        return None
    t0 = x.lap.t0
    t = [v - t0 for v in h.t_s]
    fig = new_figure(COLUMN_IN, 3.2, left=0.16, right=0.97, top=0.91, bottom=0.13, hspace=0.12)
    top_ax, vdv_ax = fig.add_subplot(2, 1, 1), fig.add_subplot(2, 1, 2)
    for k, (_name, a, b) in enumerate(x.segments):
        if k % 2 == 0:
            for ax in (top_ax, vdv_ax):
                ax.axvspan(a - t0, b - t0, color="0.9", lw=0, zorder=0)
    for axis, values in h.running_rms.items():
        top_ax.plot(t, values, color=_AXIS_COLOURS.get(axis, "k"), lw=0.8,
                    label=f"{axis} ({h.weightings[axis]})")
    z = "z" if "z" in h.mtvv else next(iter(h.mtvv))
    top_ax.plot([h.t_mtvv[z] - t0], [h.mtvv[z]], "D", color="k", ms=3,
                label=f"MTVV {z} {h.mtvv[z]:.2f}")
    shocks = [e.t_s - t0 for e in x.shocks.events]
    if shocks:
        top_ax.plot(shocks, [0] * len(shocks), "v", color=SPEED_COLOURS[5], ms=3,
                    clip_on=False, label=f"{len(shocks)} shocks")
    top_ax.set_ylabel("1 s r.m.s. (m/s²)")
    peak = max([float(max(v)) for v in h.running_rms.values()] + [h.mtvv[z]])
    top_ax.set_ylim(0, 1.5 * peak if peak > 0 else 1.0)  # the legend's rows above the data
    top_ax.tick_params(labelbottom=False)
    top_ax.legend(ncol=3, loc="upper left", frameon=False, handlelength=1.2)
    top_ax.set_title(plain_label(f"{x.title}: time history (segments shaded)"))
    vdv_ax.plot(t, h.vdv[z], color=_AXIS_COLOURS.get(z, "k"), lw=0.9)
    vdv_ax.set_ylabel(f"VDV {z} (m/s^1.75)")
    vdv_ax.set_xlabel("time from the lap's start (s)")
    vdv_ax.set_ylim(bottom=0)
    for ax in (top_ax, vdv_ax):
        ax.set_xlim(0, max(t[-1], 1.0))
        ax.grid(True, lw=0.3, alpha=0.5)
    return fig


def time_history_figures(road, *, pdf: bool = False) -> dict[str, RenderedFigure]:
    """Every lap's figure as PNG and SVG (and PDF) bytes, by name (empty when ``road`` is
    None)."""
    if road is None:
        return {}
    out = {}
    with figure_style():
        for x in road.laps:
            fig = time_history_figure(x)
            if fig is not None:
                name = figure_name(x)
                out[name] = RenderedFigure(name, png_bytes(fig), svg_bytes(fig),
                                           pdf_bytes(fig) if pdf else None)
    return out
