"""The report's figures for print: column width, type size, no text on text, legends, units,
Annex C bands as the standard gives them, the segment grid in route order with "no data".
"""

from __future__ import annotations

import math
import sys
from pathlib import Path

import numpy as np
import pytest

from tests.support.hostile_session import ROUTE, write_hostile_session

from analysis.iso2631 import COMFORT_BANDS  # noqa: E402
from tuktuk_tui.bundle.comfort_figures import route_order  # noqa: E402
from tuktuk_tui.bundle.figures import COLUMN_IN, DOUBLE_COLUMN_IN, figure_style  # noqa: E402
from tuktuk_tui.bundle.report_figures import report_figures  # noqa: E402
from tuktuk_tui.bundle.writer import make_report  # noqa: E402


@pytest.fixture(scope="module")
def report(tmp_path_factory):
    rec = write_hostile_session(tmp_path_factory.mktemp("rec") / "2026-01-05_tuk-tuk_hostile")
    return make_report(rec, generated_at="2026-01-05T12:00:00Z")


@pytest.fixture(scope="module")
def figures(report):
    figs = report_figures(report)
    with figure_style():  # lay out the text (tick labels are made now), as saving does
        for fig in figs.values():
            fig.canvas.draw()
    return figs


def _texts(fig):
    """Every text drawn: tick labels only of ticks inside the view (the others are not drawn)."""
    from matplotlib.text import Text

    ticks, drawn = set(), []
    for ax in fig.axes:
        for axis in (ax.xaxis, ax.yaxis):
            lo, hi = sorted(axis.get_view_interval())
            for tick in axis.get_major_ticks() + axis.get_minor_ticks():
                for label in (tick.label1, tick.label2):
                    ticks.add(id(label))
                    if (label.get_visible() and label.get_text().strip()
                            and lo - 1e-9 <= tick.get_loc() <= hi + 1e-9):
                        drawn.append(label)
    return drawn + [t for t in fig.findobj(Text) if id(t) not in ticks and t.get_visible()
                    and t.get_text().strip()]


def test_every_figure_is_drawn_at_a_journal_column(figures):
    assert set(figures) == {"comfort", "segments", "psd", "transmissibility", "modal", "tuning"}
    for name, fig in figures.items():
        width = fig.get_figwidth()
        limit = DOUBLE_COLUMN_IN if name == "segments" else COLUMN_IN
        assert COLUMN_IN - 1e-6 <= width <= limit + 1e-6, name
        assert fig.dpi == 300


def test_type_is_readable_at_print_size(figures):
    for name, fig in figures.items():
        small = [(t.get_text(), t.get_fontsize()) for t in _texts(fig) if t.get_fontsize() < 6]
        assert small == [], name


def test_no_text_is_cut_or_drawn_over_another(figures):
    for name, fig in figures.items():
        renderer = fig.canvas.get_renderer()
        page = fig.bbox
        texts = _texts(fig)
        boxes = [(t.get_text(), t.get_window_extent(renderer)) for t in texts]
        slanted = [t.get_rotation() % 90 != 0 for t in texts]
        for text, box in boxes:
            assert (box.x0 >= page.x0 - 1 and box.x1 <= page.x1 + 1 and box.y0 >= page.y0 - 1
                    and box.y1 <= page.y1 + 1), f"{name}: {text!r} leaves the figure"
        for i, (a, box_a) in enumerate(boxes):
            for j, (b, box_b) in enumerate(boxes[i + 1:], i + 1):
                if slanted[i] and slanted[j]:
                    continue  # parallel slanted labels: their boxes overlap, their lines not
                    # (their spacing is checked in the segment grid's own test)
                overlap = (min(box_a.x1, box_b.x1) - max(box_a.x0, box_b.x0),
                           min(box_a.y1, box_b.y1) - max(box_a.y0, box_b.y0))
                assert not (overlap[0] > 1 and overlap[1] > 1), f"{name}: {a!r} over {b!r}"


def test_every_axis_says_what_and_in_which_unit(figures):
    def numeric(labels) -> bool:
        texts = [t.get_text() for t in labels if t.get_visible() and t.get_text()]
        return bool(texts) and all(any(c.isdigit() for c in t) for t in texts)

    for name, fig in figures.items():
        for ax in fig.axes:
            if not ax.has_data():
                continue
            if numeric(ax.get_yticklabels()) and not ax.get_ylabel().startswith("lap"):
                assert "(" in ax.get_ylabel() and ")" in ax.get_ylabel(), f"{name}: y unit"
            if numeric(ax.get_xticklabels()) and not ax.get_xlabel().startswith("lap"):
                assert "(" in ax.get_xlabel(), f"{name}: x {ax.get_xlabel()!r} has no unit"


def test_colour_always_has_a_legend(figures):
    for name in ("comfort", "psd", "transmissibility", "modal", "tuning"):
        fig = figures[name]
        legends = list(fig.legends) + [ax.get_legend() for ax in fig.axes if ax.get_legend()]
        assert legends, name
    comfort = [t.get_text() for lg in figures["comfort"].legends for t in lg.get_texts()]
    assert "20 km/h" in comfort and "30 km/h" in comfort


def test_annex_c_bands_are_drawn_as_the_standard_gives_them(figures):
    from matplotlib.patches import Rectangle

    fig = figures["comfort"]
    ladder = fig.axes[1]
    top = ladder.get_ylim()[1]
    drawn = sorted((round(r.get_x()), r.get_y(), r.get_y() + r.get_height())
                   for r in ladder.patches if isinstance(r, Rectangle))
    expected = [(i, lo or 0.0, top if hi is None else min(hi, top))
                for i, (_, lo, hi) in enumerate(COMFORT_BANDS) if (lo or 0.0) < top]
    assert [(i, pytest.approx(a), pytest.approx(b)) for i, a, b in expected] == drawn
    # "fairly uncomfortable" starts at 0.5 (inside "a little", 0.315-0.63): the overlap shows.
    fairly = next(d for d in drawn if d[0] == 2)
    assert fairly[1] == pytest.approx(0.5)
    labels = [t.get_text() for lg in fig.legends for t in lg.get_texts()]
    assert "fairly uncomfortable 0.5–1" in labels and "extremely uncomfortable > 2" in labels
    # No band name is written on the bars' axes (where the values are).
    bar_axes_text = [t.get_text() for t in fig.axes[0].texts]
    assert not any("uncomfortable" in t for t in bar_axes_text)


def test_segment_grid_is_in_route_order_with_no_data_cells(figures, report):
    ax = figures["segments"].axes[0]
    columns = [t.get_text() for t in ax.get_xticklabels()]
    assert columns[:len(ROUTE)] == list(ROUTE)
    grid = np.asarray(ax.images[0].get_array().filled(np.nan))
    empty = int(np.isnan(grid).sum())
    assert empty > 0
    marked = [t for t in ax.texts if t.get_text().replace("\n", " ") == "no data"]
    assert len(marked) == empty
    # Lap 1 has no "left curve 2": its cell is marked, not white and blank.
    assert math.isnan(grid[0, columns.index("left curve 2")])
    assert "no data" in [t.get_text() for t in ax.get_legend().get_texts()]
    # The 45° column names are further apart, across their slant, than a line of their type.
    fig = figures["segments"]
    spacing_pt = ax.get_position().width * fig.get_figwidth() * 72 / len(columns)
    size_pt = max(t.get_fontsize() for t in ax.get_xticklabels())
    assert spacing_pt * math.sin(math.radians(45)) > 1.2 * size_pt


def test_route_order_places_a_late_segment_after_its_predecessor():
    assert route_order([["a", "c"], ["a", "b", "c", "d"], ["x", "a"]]) == ["x", "a", "b", "c", "d"]


def test_seat_and_differential_spectra_have_their_own_scales(figures, report):
    seat, diff = figures["psd"].axes[:2]
    assert not seat.get_shared_y_axes().joined(seat, diff)
    s = report.spectra.speeds[0]
    # The seat's body-mode peak sits in the upper part of its own (log) axis.
    lo, hi = (math.log10(v) for v in seat.get_ylim())
    peak = math.log10(max(s.psd_seat_z[1:]))
    assert (peak - lo) / (hi - lo) > 0.7
    assert seat.get_ylim() != diff.get_ylim()


def test_labels_are_never_mathtext(figures):
    for name, fig in figures.items():
        assert all(t.get_parse_math() is False for t in _texts(fig)), name
    columns = [t.get_text() for t in figures["segments"].axes[0].get_xticklabels()]
    assert "toll road $5 to $10" in columns and "$\\invalidcmd{$" in columns
