"""Model figures: the modal 10 % check and the tuning comparison on the recording's laps."""

from __future__ import annotations

import math

from tuktuk_tui.bundle.figures import COLUMN_IN, finite, new_figure, plain_label
from tuktuk_tui.bundle.tables import value_of

__all__ = ["modal_figure", "tuning_figure", "PASS_COLOUR", "FAIL_COLOUR"]

PASS_COLOUR = "#009E73"
FAIL_COLOUR = "#D55E00"


def modal_figure(report):
    """Each model's natural frequency (diamond) against the measured range and its tolerance."""
    checks = report.modal.checks
    if not report.modal.available or not checks:
        return None
    from matplotlib.lines import Line2D
    from matplotlib.patches import Patch

    modes = list(dict.fromkeys(c.mode for c in checks))
    fig = new_figure(COLUMN_IN, 3.4, left=0.16, right=0.98, top=0.88, bottom=0.36, wspace=0.45)
    axes = fig.subplots(1, len(modes), squeeze=False)[0]
    tol = checks[0].tolerance
    for ax, mode in zip(axes, modes):
        mine = [c for c in checks if c.mode == mode]
        lo, hi = mine[0].measured_range_hz
        ax.axhspan(lo * (1 - tol), hi * (1 + tol), color="#cfe3f5")
        ax.axhspan(lo, hi if hi > lo else lo * 1.002, color="#0072B2", alpha=0.6)
        for i, c in enumerate(mine):
            ax.plot(i, value_of(c.model_hz), "D", color=PASS_COLOUR if c.passed else FAIL_COLOUR,
                    ms=5, mec="k", mew=0.5)
        ax.set_xticks(range(len(mine)), [plain_label(c.model) for c in mine], rotation=45, ha="right",
                      rotation_mode="anchor", fontsize=6.5)
        ax.set_xlim(-0.6, len(mine) - 0.4)
        top = max([hi * (1 + tol)] + finite(value_of(c.model_hz) for c in mine))
        ax.set_ylim(0, top * 1.2)
        ax.set_title(mode, fontsize=7)
        ax.set_ylabel("natural frequency (Hz)")
    handles = [Patch(color="#0072B2", alpha=0.6, label="measured range"),
               Patch(color="#cfe3f5", label=f"measured ±{tol:.0%}"),
               Line2D([], [], ls="", marker="D", color=PASS_COLOUR, mec="k", label="model: pass"),
               Line2D([], [], ls="", marker="D", color=FAIL_COLOUR, mec="k", label="model: FAIL")]
    fig.legend(handles=handles, loc="lower center", ncol=2, frameon=False,
               bbox_to_anchor=(0.5, 0.0))
    fig.suptitle(f"Modal check: model against measured ({tol:.0%} rule)")
    return fig


def tuning_figure(report):
    """Per lap, original against recommended: Wk r.m.s. body acceleration and travel r.m.s."""
    rows = report.tuning.rows
    if not report.tuning.available or not rows:
        return None
    fig = new_figure(COLUMN_IN, 4.6, left=0.17, bottom=0.12, top=0.88, right=0.97, hspace=0.35)
    ax1, ax2 = fig.subplots(2, 1, sharex=True)
    x = list(range(len(rows)))
    for ax, key, ylabel in ((ax1, "a_w", "a_w body, Wk (m/s²)"),
                            (ax2, "travel_rms", "travel r.m.s. (mm)")):
        scale = 1000.0 if key == "travel_rms" else 1.0
        orig = [scale * value_of(getattr(r, f"original_{key}")) for r in rows]
        rec = [scale * value_of(getattr(r, f"recommended_{key}")) for r in rows]
        ax.bar([i - 0.2 for i in x], orig, 0.4, label="original", color="#7f7f7f")
        ax.bar([i + 0.2 for i in x], rec, 0.4, label="recommended", color="#009E73")
        top = 1.35 * max(finite(orig + rec) or [1.0])
        for i, (o, r) in enumerate(zip(orig, rec)):
            if math.isfinite(o) and o > 0 and math.isfinite(r):
                ax.text(i + 0.2, r + 0.02 * top, f"{100 * (r / o - 1):+.0f} %", ha="center",
                        va="bottom", rotation=90, fontsize=6)
        ax.set_ylim(0, top)
        ax.set_ylabel(ylabel)
        ax.grid(True, axis="y", lw=0.3)
    ax1.set_title("Comfort (top) and rattle space (bottom)", loc="left")
    ax2.set_xticks(x, [f"L{r.lap_id}\nr{r.run}" for r in rows], fontsize=6.5)
    ax2.set_xlabel("lap, run")
    handles, labels = ax1.get_legend_handles_labels()
    fig.legend(handles, labels, loc="upper center", ncol=2, frameon=False,
               bbox_to_anchor=(0.5, 1.0))
    return fig
