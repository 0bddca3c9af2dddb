"""A lap's time history as a human-vibration meter shows it: the 1 s running r.m.s. of each seat
axis (left scale, m/s²) and the z VDV accumulating since the lap's start (right scale,
m/s^1.75), the marked segments as shaded bands, MTVV and the shocks marked.

The numbers come ready from :mod:`analysis.time_history` and :mod:`analysis.shock_events`
(computed in the screen's worker); this widget only draws them with plotext. At 80×24 the
chart gets about 56×12 cells: the caption and the legend are cut to fit rather than dropped.
"""

from __future__ import annotations

from dataclasses import dataclass

from textual_plotext import PlotextPlot

__all__ = ["TimeHistoryPlot", "HistoryPicture", "AXIS_COLOURS", "KEY", "picture_of"]

#: One colour per seat axis; the VDV line is drawn in the z colour's partner.
AXIS_COLOURS = {"x": "green", "y": "magenta", "z": "cyan"}
_VDV_COLOUR = "orange"
_SHOCK_MARKER = "▼"
_MTVV_MARKER = "◆"
#: The chart's key, under the time axis (the lines' colours: x green, y magenta, z cyan).
KEY = (f"s · rms x y z m/s² (left) · VDV z m/s^1.75 (right) · {_SHOCK_MARKER} shock "
       f"{_MTVV_MARKER} MTVV")


@dataclass(frozen=True)
class HistoryPicture:
    """What one chart shows: x from the lap's start, s; the data as given to plotext."""

    title: str
    t: tuple[float, ...]
    rms: dict
    vdv_z: tuple[float, ...]
    bands: tuple[tuple[str, float, float], ...]
    shocks: tuple[float, ...]
    mtvv: tuple[float, float] | None


def picture_of(events, width: int = 80) -> HistoryPicture | None:
    """The chart's data from a :class:`tuktuk_tui.recording.road_events.LapEvents` (None when
    the lap has no time history)."""
    h = events.history
    if h is None:
        return None
    t0 = events.lap.t0
    t = tuple(x - t0 for x in h.t_s)
    z = "z" if "z" in h.mtvv else next(iter(h.mtvv))
    shocks = tuple(e.t_s - t0 for e in events.shocks.events)
    title = (f"{events.title}  MTVV {z} {h.mtvv[z]:.2f} at {h.t_mtvv[z] - t0:.0f} s  "
             f"VDV {z} {h.vdv_total[z]:.2f}  {len(shocks)} shocks")
    if len(title) > width:
        title = (f"MTVV {h.mtvv[z]:.2f} at {h.t_mtvv[z] - t0:.0f} s  VDV {h.vdv_total[z]:.2f}  "
                 f"{len(shocks)} shocks")
    return HistoryPicture(
        title=title, t=t, rms={a: tuple(float(v) for v in h.running_rms[a]) for a in h.running_rms},
        vdv_z=tuple(float(v) for v in h.vdv[z]),
        bands=tuple((name, a - t0, b - t0) for name, a, b in events.segments),
        shocks=shocks, mtvv=(h.t_mtvv[z] - t0, h.mtvv[z]))


class TimeHistoryPlot(PlotextPlot):
    """Running r.m.s. per seat axis, the accumulating VDV, segment bands, MTVV and shocks."""

    picture: HistoryPicture | None = None

    def show(self, picture: HistoryPicture | None, reason: str = "") -> None:
        """Draw ``picture``; None shows ``reason`` (why the lap has no time history)."""
        self.picture = picture
        plt = self.plt
        plt.clear_data()
        plt.clear_figure()
        if picture is None or not picture.t:
            plt.title(reason or "no time history")
            self.refresh()
            return
        _draw(plt, picture)
        self.refresh()


def _draw(plt, p: HistoryPicture) -> None:
    """Put the picture on a plotext figure (no build)."""
    top = max([max(v, default=0.0) for v in p.rms.values()] + [p.mtvv[1] if p.mtvv else 0.0])
    top = 1.15 * top if top > 0 else 1.0
    end = p.t[-1]
    # Segments as bands: every other one shaded, so two neighbours stay apart in any colour.
    for k, (_name, a, b) in enumerate(p.bands):
        if k % 2 == 0 and b > a:
            plt.plot([a, a, b, b], [0, top, top, 0], color="gray", fillx=True, marker="░")
    for axis, values in p.rms.items():
        plt.plot(list(p.t), list(values), color=AXIS_COLOURS.get(axis, "white"), marker="hd")
    plt.plot(list(p.t), list(p.vdv_z), color=_VDV_COLOUR, marker="hd", yside="right")
    if p.shocks:
        plt.scatter(list(p.shocks), [0.95 * top] * len(p.shocks), marker=_SHOCK_MARKER,
                    color="red")
    if p.mtvv is not None:
        plt.scatter([p.mtvv[0]], [p.mtvv[1]], marker=_MTVV_MARKER, color="white")
    plt.xlim(0.0, end)
    plt.ylim(0.0, top)
    plt.ylim(0.0, 1.1 * max(max(p.vdv_z, default=0.0), 1e-9), yside="right")
    plt.title(p.title)
    # The key in one line instead of plotext's legend, which hid a fifth of the chart at 80×24.
    plt.xlabel(KEY)
