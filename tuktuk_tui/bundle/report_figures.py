"""The report's figures, in document order: the makers of each section, rendered to bytes.

Kept apart from :mod:`tuktuk_tui.bundle.figures` (the one renderer) because the makers
(comfort, spectra, model figures) draw through that renderer: the renderer must not import
them back.
"""

from __future__ import annotations

from typing import Callable

from tuktuk_tui.bundle import comfort_figures, model_figures, spectra_figures
from tuktuk_tui.bundle.figures import RenderedFigure, figure_style, pdf_bytes, png_bytes, svg_bytes

__all__ = ["report_figure_makers", "report_figures", "render_figures"]


def report_figure_makers() -> dict[str, Callable]:
    """The report's figures in document order: name -> function(report) -> Figure or None."""
    return {
        "comfort": comfort_figures.comfort_figure,
        "segments": comfort_figures.segments_figure,
        "psd": spectra_figures.psd_figure,
        "transmissibility": spectra_figures.transmissibility_figure,
        "modal": model_figures.modal_figure,
        "tuning": model_figures.tuning_figure,
    }


def report_figures(report) -> dict:
    """The report's matplotlib figures that it has data for (name -> Figure)."""
    from matplotlib.backends.backend_agg import FigureCanvasAgg

    out = {}
    with figure_style():
        for name, make in report_figure_makers().items():
            fig = make(report)
            if fig is not None:
                FigureCanvasAgg(fig)
                out[name] = fig
    return out


def render_figures(report, *, pdf: bool = False) -> dict[str, RenderedFigure]:
    """Every figure the report has data for, as PNG and SVG (and PDF) bytes, by name."""
    return {name: RenderedFigure(name, png_bytes(fig), svg_bytes(fig),
                                 pdf_bytes(fig) if pdf else None)
            for name, fig in report_figures(report).items()}
