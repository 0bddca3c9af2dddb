"""The report as a document: Markdown (``report.md``) and one self-contained HTML file.

Both renderings walk the same list of blocks (heading, paragraph, list, table, figure), so the
two always say the same thing in the same order.
"""

from __future__ import annotations

import base64
import html
import math
import re
from typing import Any, Sequence

from tuktuk_tui.bundle.columns import column_label
from tuktuk_tui.bundle.road_tables import road_blocks
from tuktuk_tui.bundle.tables import Table, spectra_notes

__all__ = ["render_markdown", "render_html", "display_cell", "md_text", "md_inline"]


def display_cell(x: Any) -> str:
    """A cell rounded for reading (Markdown/HTML): 4 significant digits, NaN as a dash."""
    if x is None:
        return ""
    if isinstance(x, bool):
        return "yes" if x else "no"
    if isinstance(x, int):
        return str(x)
    if isinstance(x, float):
        if not math.isfinite(x):
            return "–"
        if x != 0 and (abs(x) >= 1e5 or abs(x) < 1e-3):
            return f"{x:.3e}"
        return f"{x:.4g}"
    return str(x)




def _blocks(report, tables: dict[str, Table], figures: Sequence[str], road=None) -> list[tuple]:
    """The document as a list of blocks shared by Markdown and HTML."""
    figs = set(figures)
    b: list[tuple] = []
    p = report.provenance
    b.append(("h", 1, report.title))
    b.append(
        (
            "p",
            f"Recording `{report.recording}`: {report.duration_s:.1f} s, {report.n_samples} "
            f"samples, {len(report.comfort.laps())} laps. Recording sha256 "
            f"`{p.recording_sha256[:16]}…`; {p.tool} {p.tool_version}.",
        )
    )
    if report.warnings:
        b.append(("h", 2, "Warnings"))
        b.append(("list", tuple(report.warnings)))

    for section in (_comfort_blocks, _spectra_blocks, _modal_tuning_blocks, _quality_blocks):
        b += section(report, tables, figs)
        if section is _comfort_blocks:
            b += road_blocks(tables, figs, road)
    return b


def _comfort_blocks(report, tables: dict[str, Table], figs: set[str]) -> list[tuple]:
    """Comfort: the lap table, segments, run agreement, exposure."""
    b: list[tuple] = []
    b.append(("h", 2, "Comfort (ISO 2631-1)"))
    if not report.comfort.available:
        b.append(("p", f"Not available: {report.comfort.reason}"))
    if report.comfort.method:
        b.append(("p", f"Method: {report.comfort.method}"))
    b.append(("table", tables["comfort"]))
    if "comfort" in figs:
        b.append(("figure", "comfort", "Total value a_v per lap against the Annex C comfort bands."))
    if tables["comfort_segments"].rows:
        b.append(("h", 3, "Per segment"))
        if "segments" in figs:
            b.append(("figure", "segments", "Comfort of every segment of every lap."))
        b.append(("table", tables["comfort_segments"]))
    b.append(("h", 3, "Agreement of repeated runs"))
    if tables["agreement"].rows:
        b.append(("table", tables["agreement"]))
        flagged = [a for a in report.comfort.agreement if a.flagged]
        b.append(
            (
                "p",
                f"{len(flagged)} of {len(report.comfort.agreement)} comparisons differ by more "
                f"than {100 * report.comfort.agreement[0].threshold:.0f} %."
                if report.comfort.agreement
                else "",
            )
        )
    else:
        b.append(("p", "No speed has two or more runs: nothing to compare."))
    b.append(("h", 3, "Driver exposure"))
    if tables["exposure"].rows:
        b.append(("table", tables["exposure"]))
    else:
        b.append(("p", "No laps: exposure needs driving time."))
    return b


def _spectra_blocks(report, tables: dict[str, Table], figs: set[str]) -> list[tuple]:
    """Spectra: peaks, Welch notes, PSD and transmissibility figures."""
    b: list[tuple] = []
    b.append(("h", 2, "Spectra"))
    if not report.spectra.available:
        b.append(("p", f"Not available: {report.spectra.reason}"))
    else:
        b.append(("table", tables["spectra"]))
        notes = spectra_notes(report)
        if notes:
            b.append(("notes", "Welch segments per speed (segments, segment length, resolution, "
                               "segments per gap-free stretch of each lap, stretches left out):",
                      notes))
        if "psd" in figs:
            b.append(("figure", "psd", "PSD of seat z and differential z per speed, peaks marked "
                                       "(Welch segments inside each gap-free stretch)."))
        if "transmissibility" in figs:
            b.append(
                ("figure", "transmissibility", "Transmissibility seat/differential with coherence "
                 "(spectra averaged over the Welch segments inside each gap-free stretch; |T| "
                 "drawn where γ² ≥ 0.5; every bin in tables/transmissibility.csv).")
            )
        b.append(("p", "Full spectra: `tables/psd.csv`, `tables/transmissibility.csv` and "
                       "`report.json`."))
    return b


def _modal_tuning_blocks(report, tables: dict[str, Table], figs: set[str]) -> list[tuple]:
    """The modal 10 % check and the tuning comparison."""
    b: list[tuple] = []
    b.append(("h", 2, "Modal check (paper: model within 10 % of the measurement)"))
    if not report.modal.available:
        b.append(("p", f"Not available: {report.modal.reason}"))
    else:
        if tables["identified"].rows:
            b.append(("table", tables["identified"]))
        b.append(("table", tables["modal"]))
        b.append(("p", f"**Verdict:** {report.modal.verdict}"))
        if report.modal.verdicts:
            b.append(("list", tuple(f"{name}: {line}" for name, line in report.modal.verdicts)))
        if "modal" in figs:
            b.append(("figure", "modal", "Model natural frequencies (diamonds) against the measured "
                                "range (dark band) and the 10 % tolerance (light band)."))

    b.append(("h", 2, "Tuning: original against recommended suspension"))
    if not report.tuning.available:
        b.append(("p", f"Not available: {report.tuning.reason}"))
    else:
        b.append(("p", report.tuning.method))
        b.append(("table", tables["tuning_parameters"]))
        b.append(("table", tables["tuning"]))
        if "tuning" in figs:
            b.append(("figure", "tuning", "Per lap, original against recommended: Wk r.m.s. body "
                                "acceleration (top) and suspension travel r.m.s. (bottom)."))
    return b


def _quality_blocks(report, tables: dict[str, Table], figs: set[str]) -> list[tuple]:
    """Data quality, traceability and provenance."""
    b: list[tuple] = []
    dq = report.data_quality
    b.append(("h", 2, "Data quality"))
    b.append(
        (
            "p",
            f"Nominal rate {dq.fs_nominal:.4g} Hz, measured {dq.fs_measured:.4g} Hz; sample "
            f"interval jitter r.m.s. {1e6 * dq.jitter_rms_s:.1f} µs, max {1e6 * dq.jitter_max_s:.1f} µs. "
            f"Seat axes recorded: {', '.join(dq.seat_axes) or 'none'}; differential axes: "
            f"{', '.join(dq.diff_axes) or 'none'}.",
        )
    )
    if dq.warnings:
        b.append(("list", tuple(dq.warnings)))
    b.append(("table", tables["data_quality"]))
    b.append(("table", tables["validity"]))

    b.append(("h", 2, "Provenance and traceability"))
    b.append(("table", tables["traceability"]))
    b.append(("table", tables["provenance"]))
    return b


_MD_PUNCTUATION = re.compile(r"([\\`*_\[\]<>|~&!{}])")
_MD_LINE_START = re.compile(r"^([#+=>-]|\d+[.)])")


def md_text(text: str, *, line_start: bool = False) -> str:
    r"""Text from people or devices as literal Markdown: no HTML, no links, no images.

    Every character CommonMark gives a meaning inside a line is backslash-escaped (``<`` so
    no tag or autolink opens, ``[`` ``]`` ``!`` so no link or image, ``|`` for tables, ``&``
    for entities); ``://`` and ``www.`` are broken with a backslash so GitHub's autolinks
    do not fire either; line breaks become spaces. ``line_start``: also escape a leading
    ``#``, ``-``, ``+``, ``=``, ``>`` or ``1.`` (a heading, list or quote there).

    Examples
    --------
    >>> md_text("<img src=x onerror=alert(1)>")
    '\\<img src=x onerror=alert(1)\\>'
    >>> md_text("![i](http://example.com/x.png)")
    '\\!\\[i\\](http\\://example.com/x.png)'
    """
    text = _MD_PUNCTUATION.sub(r"\\\1", re.sub(r"[\r\n]+", " ", str(text)))
    text = text.replace("://", "\\://")
    text = re.sub(r"(?i)\b(www)\.", r"\1\\.", text)
    return _MD_LINE_START.sub(r"\\\1", text) if line_start else text


def _md_code(content: str) -> str:
    """A code span that holds ``content`` literally, however many backticks it has."""
    longest = max((len(run) for run in re.findall(r"`+", content)), default=0)
    fence = "`" * (longest + 1)
    pad = " " if content.startswith("`") or content.endswith("`") else ""
    return f"{fence}{pad}{content}{pad}{fence}"


def md_inline(text: str) -> str:
    """A paragraph's text: its `code` and **bold** spans kept, everything else literal.

    The same spans :func:`_inline_md` turns into HTML tags, so both documents agree.
    """
    out = []
    for i, part in enumerate(str(text).split("`")):
        if i % 2:
            out.append(_md_code(part))
        else:
            out.append("**".join(md_text(bit) for bit in part.split("**")))
    return "".join(out)


def render_markdown(report, tables: dict[str, Table], figures: Sequence[str], road=None) -> str:
    """The report as Markdown; figures referenced as ``figures/<name>.png``.

    Large tables (the PSD arrays) are left to their CSV files. Every text that comes from a
    recording (segment names, labels, warnings) is literal (:func:`md_text`).
    """
    out: list[str] = []
    for block in _blocks(report, tables, figures, road):
        kind = block[0]
        if kind == "h":
            out.append("#" * block[1] + " " + md_text(block[2]))
        elif kind == "p":
            if block[1]:
                out.append(md_inline(block[1]))
        elif kind == "list":
            out.append("\n".join(f"- {md_text(x, line_start=True)}" for x in block[1]))
        elif kind == "notes":
            out.append(md_inline(block[1]) + "\n\n"
                       + "\n".join(f"- {md_text(x, line_start=True)}" for x in block[2]))
        elif kind == "table":
            out.append(_md_table(block[1]))
        elif kind == "figure":
            out.append(f"![{md_text(block[2])}](figures/{block[1]}.png)\n\n*{md_text(block[2])}*")
        out.append("")
    return "\n".join(out).rstrip("\n") + "\n"


def _md_table(t: Table) -> str:
    """A pipe table: words-and-units headers, numbers right-aligned, text left-aligned."""
    rows = t.rows if t.shown is None else t.shown
    numeric = _numeric_columns(t.headers, rows)
    lines = [f"*{md_inline(t.caption)}* ({_md_code(f'tables/{t.name}.csv')})", ""]
    lines.append("| " + " | ".join(md_text(column_label(h)) for h in t.headers) + " |")
    lines.append("|" + "|".join("---:" if n else ":---" for n in numeric) + "|")
    for row in rows:
        lines.append("| " + " | ".join(md_text(display_cell(x)) for x in row) + " |")
    return "\n".join(lines)


def _numeric_columns(headers, rows) -> list[bool]:
    """Per column: do its cells hold numbers (right-aligned) rather than text (left)?"""
    def is_number(x) -> bool:
        return isinstance(x, (int, float)) and not isinstance(x, bool)

    return [bool(rows) and all(is_number(r[i]) or r[i] is None for r in rows)
            and any(is_number(r[i]) for r in rows) for i in range(len(headers))]


#: Reads well from a phone (375 px) to a desktop (1280 px): wide tables scroll inside their
#: own box, captions and long words wrap, figures shrink to the column.
_CSS = (
    "html{-webkit-text-size-adjust:100%}"
    "body{font-family:system-ui,sans-serif;line-height:1.45;max-width:60em;margin:0 auto;"
    "padding:0.5em 1em 3em;color:#222;overflow-wrap:break-word}"
    "h1{font-size:1.6em}h2{margin-top:1.8em;border-bottom:1px solid #ccc}"
    "p,li,figcaption,.caption{overflow-wrap:anywhere}"
    ".table{margin:0.6em 0 1.6em}"
    ".caption{font-style:italic;margin:0 0 0.3em;max-width:100%}"
    ".caption code{font-style:normal}"
    ".scroll{overflow-x:auto;max-width:100%;-webkit-overflow-scrolling:touch;"
    "border-left:1px solid #ddd;border-right:1px solid #ddd}"
    "table{border-collapse:collapse;font-size:0.85em;font-variant-numeric:tabular-nums;"
    "width:max-content}"
    "th,td{border:1px solid #bbb;padding:0.25em 0.5em;text-align:left;vertical-align:top;"
    "max-width:22em}"
    "th{background:#eee;font-weight:600;min-width:4em}"
    "td.n,th.n{text-align:right;white-space:nowrap}"
    "figure{margin:1.2em 0}figure img{display:block;width:100%;height:auto;max-width:36em}"
    "figure.wide img{max-width:none;min-width:40em}"
    "code{background:#f3f3f3;padding:0 0.2em}"
    ".warn{color:#a40}"
)


def _inline_md(text: str) -> str:
    """Escape text for HTML and turn `code` and **bold** spans into tags."""
    parts = html.escape(text).split("`")
    res = "".join(f"<code>{p}</code>" if i % 2 else p for i, p in enumerate(parts))
    bold = res.split("**")
    return "".join(f"<strong>{p}</strong>" if i % 2 else p for i, p in enumerate(bold))


def _html_table(t: Table) -> str:
    """The caption whole above a scroll box holding the table."""
    rows = t.rows if t.shown is None else t.shown
    numeric = _numeric_columns(t.headers, rows)
    cls = [' class="n"' if n else "" for n in numeric]
    body = "".join(
        "<tr>" + "".join(f"<td{c}>{html.escape(display_cell(x))}</td>" for c, x in zip(cls, row))
        + "</tr>" for row in rows)
    head = "".join(f'<th{c} scope="col">{html.escape(column_label(h))}</th>'
                   for c, h in zip(cls, t.headers))
    caption = _inline_md(t.caption)
    return (f'<div class="table"><p class="caption" id="cap-{t.name}">{caption} '
            f"(<code>tables/{t.name}.csv</code>)</p>"
            f'<div class="scroll" role="region" tabindex="0" aria-labelledby="cap-{t.name}">'
            f'<table id="{t.name}"><thead><tr>{head}</tr></thead><tbody>{body}</tbody>'
            "</table></div></div>")


def render_html(report, tables: dict[str, Table], figures: dict, road=None) -> str:
    """The report as ONE self-contained HTML file (figures embedded as base64 PNG).

    ``figures``: name -> :class:`~tuktuk_tui.bundle.figures.RenderedFigure`.
    """
    out = [
        "<!DOCTYPE html>",
        '<html lang="en"><head><meta charset="utf-8">',
        '<meta name="viewport" content="width=device-width, initial-scale=1">',
        f"<title>{html.escape(report.title)}</title>",
        f"<style>{_CSS}</style></head><body>",
    ]
    for block in _blocks(report, tables, tuple(figures), road):
        kind = block[0]
        if kind == "h":
            out.append(f"<h{block[1]}>{html.escape(block[2])}</h{block[1]}>")
        elif kind == "p":
            if block[1]:
                out.append(f"<p>{_inline_md(block[1])}</p>")
        elif kind == "list":
            out.append(
                '<ul class="warn">' + "".join(f"<li>{_inline_md(x)}</li>" for x in block[1]) + "</ul>"
            )
        elif kind == "notes":
            items = "".join(f"<li>{_inline_md(x)}</li>" for x in block[2])
            out.append(f'<p>{_inline_md(block[1])}</p><ul class="notes">{items}</ul>')
        elif kind == "table":
            out.append(_html_table(block[1]))
        elif kind == "figure":
            data = base64.b64encode(figures[block[1]].png).decode("ascii")
            img = f'<img alt="{html.escape(block[2])}" src="data:image/png;base64,{data}">'
            if block[1] == "segments":  # two columns wide: on a phone it scrolls, not shrinks
                img = f'<div class="scroll" role="region" tabindex="0">{img}</div>'
            wide = ' class="wide"' if block[1] == "segments" else ""
            out.append(f'<figure id="fig-{block[1]}"{wide}>{img}<figcaption>'
                       f"{html.escape(block[2])}</figcaption></figure>")
    out.append("</body></html>")
    return "\n".join(out) + "\n"
