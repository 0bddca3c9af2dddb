"""The report as a document: Markdown (``report.md``) and one self-contained HTML file.

Both renderings walk the same list of blocks (heading, paragraph, list, table, figure), so the
two always say the same thing in the same order.
"""

from __future__ import annotations

import base64
import html
import math
from typing import Any, Sequence

from tuktuk_tui.bundle.tables import Table, spectra_notes

__all__ = ["render_markdown", "render_html", "display_cell"]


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




def _blocks(report, tables: dict[str, Table], figures: Sequence[str]) -> list[tuple]:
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


def _md_escape(text: str) -> str:
    return text.replace("|", "\\|").replace("\n", " ")


def render_markdown(report, tables: dict[str, Table], figures: Sequence[str]) -> str:
    """The report as Markdown; figures referenced as ``figures/<name>.png``.

    Large tables (the PSD arrays) are left to their CSV files.
    """
    out: list[str] = []
    for block in _blocks(report, tables, figures):
        kind = block[0]
        if kind == "h":
            out.append("#" * block[1] + " " + block[2])
        elif kind == "p":
            if block[1]:
                out.append(block[1])
        elif kind == "list":
            out.append("\n".join(f"- {_md_escape(x)}" for x in block[1]))
        elif kind == "notes":
            out.append(block[1] + "\n\n" + "\n".join(f"- {_md_escape(x)}" for x in block[2]))
        elif kind == "table":
            t: Table = block[1]
            lines = [f"*{_md_escape(t.caption)}* (`tables/{t.name}.csv`)", ""]
            lines.append("| " + " | ".join(t.headers) + " |")
            lines.append("|" + "|".join("---" for _ in t.headers) + "|")
            for row in t.rows if t.shown is None else t.shown:
                lines.append("| " + " | ".join(_md_escape(display_cell(x)) for x in row) + " |")
            out.append("\n".join(lines))
        elif kind == "figure":
            out.append(f"![{block[2]}](figures/{block[1]}.png)\n\n*{block[2]}*")
        out.append("")
    return "\n".join(out).rstrip("\n") + "\n"


_CSS = (
    "body{font-family:sans-serif;max-width:72em;margin:2em auto;padding:0 1em;color:#222}"
    "table{border-collapse:collapse;margin:0.5em 0 1.5em;font-size:0.85em}"
    "th,td{border:1px solid #bbb;padding:0.2em 0.5em;text-align:right}"
    "th{background:#eee}td:first-child,th:first-child{text-align:left}"
    "caption{text-align:left;font-style:italic;padding-bottom:0.3em}"
    "figure{margin:1em 0}img{max-width:100%}code{background:#f3f3f3}"
    ".warn{color:#a40}"
)


def _inline_md(text: str) -> str:
    """Escape text for HTML and turn `code` and **bold** spans into tags."""
    parts = html.escape(text).split("`")
    res = "".join(f"<code>{p}</code>" if i % 2 else p for i, p in enumerate(parts))
    bold = res.split("**")
    return "".join(f"<strong>{p}</strong>" if i % 2 else p for i, p in enumerate(bold))


def render_html(report, tables: dict[str, Table], figures: dict[str, bytes]) -> str:
    """The report as ONE self-contained HTML file (figures embedded as base64 PNG)."""
    out = [
        "<!DOCTYPE html>",
        '<html lang="en"><head><meta charset="utf-8">',
        f"<title>{html.escape(report.title)}</title>",
        f"<style>{_CSS}</style></head><body>",
    ]
    for block in _blocks(report, tables, tuple(figures)):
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
            t: Table = block[1]
            rows = "".join(
                "<tr>" + "".join(f"<td>{html.escape(display_cell(x))}</td>" for x in row) + "</tr>"
                for row in (t.rows if t.shown is None else t.shown)
            )
            head = "".join(f"<th>{html.escape(h)}</th>" for h in t.headers)
            out.append(
                f'<table id="{t.name}"><caption>{html.escape(t.caption)}</caption>'
                f"<thead><tr>{head}</tr></thead><tbody>{rows}</tbody></table>"
            )
        elif kind == "figure":
            data = base64.b64encode(figures[block[1]]).decode("ascii")
            out.append(
                f'<figure id="fig-{block[1]}"><img alt="{html.escape(block[2])}" '
                f'src="data:image/png;base64,{data}"><figcaption>{html.escape(block[2])}'
                "</figcaption></figure>"
            )
    out.append("</body></html>")
    return "\n".join(out) + "\n"
