"""Every figure the tool draws, through ONE matplotlib renderer (Agg, no pyplot state).

The report bundle's figures (comfort, segments, spectra, transmissibility, modal check, tuning)
and ``tuktuk tune --plots`` are drawn here with the same fonts, sizes and metadata.

Made for print: a journal column is 8.5 cm (3.35 in) wide, so every figure is drawn at that
width (a wide segment grid at up to two columns, 17.8 cm) with type of 6.5 pt and more at its
printed size, and written as a 300 dpi PNG and as SVG (vector). Text from people (segment
names, labels) is never parsed as mathtext: ``$5 to $10`` stays dollars, and a ``$\\bad{$``
cannot crash the renderer.

Reproducible: PNGs carry no Software chunk and no time, SVGs no date and a fixed id salt, so
two runs give the same bytes.
"""

from __future__ import annotations

import io
import math
from contextlib import contextmanager
from dataclasses import dataclass
from typing import Callable, Iterator

__all__ = [
    "FIG_DPI", "COLUMN_IN", "DOUBLE_COLUMN_IN", "RenderedFigure",
    "data_figure", "png_bytes", "svg_bytes", "pdf_bytes", "new_figure", "figure_style",
    "SPEED_COLOURS", "log_ticks", "finite", "plain_label",
]

#: Resolution of the PNG figures, dots per inch (print quality).
FIG_DPI = 300
#: A journal's column width (8.5 cm) and a two-column figure's width (17.8 cm), inches.
COLUMN_IN = 8.5 / 2.54
DOUBLE_COLUMN_IN = 17.8 / 2.54

#: One style for every figure: a font every machine has, type sized for a printed column,
#: no mathtext and no TeX (labels are data), a fixed SVG id salt and glyphs as paths.
_STYLE = {
    "font.family": "DejaVu Sans", "font.size": 8.0, "axes.titlesize": 8.0,
    "axes.labelsize": 8.0, "xtick.labelsize": 7.0, "ytick.labelsize": 7.0,
    "legend.fontsize": 6.5, "figure.titlesize": 8.0, "lines.linewidth": 1.0,
    "axes.linewidth": 0.6, "text.usetex": False, "text.parse_math": False,
    "svg.hashsalt": "tuktuk", "svg.fonttype": "path", "path.simplify": True,
}

#: Colours that stay apart for colour-blind readers and in greyscale print (Okabe-Ito).
SPEED_COLOURS = ("#0072B2", "#E69F00", "#009E73", "#CC79A7", "#56B4E9", "#D55E00", "#000000")


@dataclass(frozen=True)
class RenderedFigure:
    """One figure as a 300 dpi PNG, as SVG, and (for the paper pack) as PDF."""

    name: str
    png: bytes
    svg: bytes
    pdf: bytes | None = None


@contextmanager
def figure_style() -> Iterator[None]:
    """The one style, for drawing and saving alike (fonts are chosen when text is made)."""
    import matplotlib

    with matplotlib.rc_context(_STYLE):
        yield


def new_figure(width: float, height: float, **margins: float):
    """A figure of ``width`` x ``height`` inches with fixed margins (fractions of the figure).

    Fixed margins rather than constrained layout: it costs more than drawing the figure, and
    the margins here are computed from the type size, so nothing is cut.
    """
    from matplotlib.figure import Figure

    fig = Figure(figsize=(width, height), dpi=FIG_DPI)
    adjust = {"left": 0.17, "right": 0.97, "top": 0.92, "bottom": 0.14, "hspace": 0.3, "wspace": 0.3}
    adjust.update(margins)
    fig.subplots_adjust(**adjust)
    return fig


def png_bytes(fig) -> bytes:
    """The figure as PNG bytes at :data:`FIG_DPI`, with no Software chunk and no timestamp."""
    from matplotlib.backends.backend_agg import FigureCanvasAgg

    FigureCanvasAgg(fig)
    buf = io.BytesIO()
    with figure_style():
        fig.savefig(buf, format="png", dpi=FIG_DPI, metadata={"Software": None})
    return buf.getvalue()


def svg_bytes(fig) -> bytes:
    """The figure as SVG bytes: no date, no creator version, ids from the fixed salt."""
    from matplotlib.backends.backend_agg import FigureCanvasAgg

    FigureCanvasAgg(fig)
    buf = io.BytesIO()
    with figure_style():
        fig.savefig(buf, format="svg", metadata={"Date": None, "Creator": None})
    return buf.getvalue()


def pdf_bytes(fig) -> bytes:
    """The figure as vector PDF bytes with no dates and no producer version."""
    from matplotlib.backends.backend_agg import FigureCanvasAgg

    FigureCanvasAgg(fig)
    buf = io.BytesIO()
    with figure_style():
        fig.savefig(buf, format="pdf", metadata={"CreationDate": None, "ModDate": None,
                                                 "Producer": None, "Creator": None})
    return buf.getvalue()


def data_figure(data):
    """An :class:`analysis.tuning.Figure` (named line series, or a surface) as a figure.

    ``tuktuk tune --plots`` draws its response surfaces and Bode plots through this, so they
    share the report's fonts, sizes and metadata.
    """
    with figure_style():
        fig = new_figure(DOUBLE_COLUMN_IN, 4.2, left=0.1, bottom=0.12, top=0.92, right=0.97)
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
            log_ticks(ax, "x")
        if data.log_y:
            ax.set_yscale("log")
            log_ticks(ax, "y")
        ax.set_xlabel(data.x_label)
        ax.set_ylabel(data.y_label)
        ax.set_title(data.title)
    return fig


_SUPERSCRIPT = str.maketrans("-0123456789", "⁻⁰¹²³⁴⁵⁶⁷⁸⁹")


def _decade(value: float, _pos=None) -> str:
    """'10⁻³' for a power of ten, '' between: log ticks without mathtext (it is off)."""
    if not (value > 0 and math.isfinite(value)):
        return ""
    exponent = math.log10(value)
    if abs(exponent - round(exponent)) > 1e-9:
        return ""
    return "10" + str(int(round(exponent))).translate(_SUPERSCRIPT)


def log_ticks(ax, axis: str = "y") -> None:
    """Label a log axis in powers of ten written in Unicode (mathtext is off for all text)."""
    from matplotlib.ticker import FuncFormatter, LogLocator, NullFormatter

    which = ax.yaxis if axis == "y" else ax.xaxis
    if which.get_scale() != "log":
        return  # an empty panel (a sensor not recorded) stays linear
    which.set_major_locator(LogLocator(base=10.0))
    which.set_major_formatter(FuncFormatter(_decade))
    which.set_minor_formatter(NullFormatter())


def plain_label(text) -> str:
    """A label from people or devices for a figure: control characters become spaces.

    (Mathtext is off for every text, so ``$`` needs no escaping.)
    """
    return "".join(" " if ord(c) < 32 or 127 <= ord(c) < 160 else c for c in str(text))


def finite(values) -> list[float]:
    """The finite floats of ``values``."""
    return [float(v) for v in values if v is not None and math.isfinite(v)]
