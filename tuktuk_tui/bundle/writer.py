"""Write a :class:`analysis.report.Report` as a bundle a researcher can publish (issue 6).

One document model, several renderings:

- ``report.md`` with ``figures/*.png`` beside it, tables in Markdown;
- ``report.html``: one self-contained file, the PNG figures embedded as base64;
- ``report.json``: everything, including the spectra arrays and every number's trace;
- ``tables/*.csv``: each table in full precision;
- ``figures/*.png``: matplotlib (Agg) figures.

Reproducibility: two runs on the same recording give byte-identical files except for ONE
field, ``provenance.generated_at`` in ``report.json`` (fixed by ``SOURCE_DATE_EPOCH`` when
set). PNGs are written without the ``Software`` text chunk and with fixed sizes and fonts,
JSON with sorted keys, CSV with ``repr`` floats and ``\\n`` line ends.

Loading a recording goes through ``tuktuk_tui.recording.session.Session`` (the acquisition owner's
reader); :func:`recording_files` hashes the folder's files for the provenance.
"""

from __future__ import annotations

import base64
import csv
import dataclasses
import datetime as _dt
import hashlib
import html
import io
import json
import math
import os
import re
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Callable, Sequence

from tuktuk_tui.errors import InputError

__all__ = [
    "FORMATS",
    "Table",
    "coherent_transmissibility",
    "report_to_dict",
    "report_tables",
    "spectra_notes",
    "render_markdown",
    "render_html",
    "render_figures",
    "write_bundle",
    "recording_files",
    "make_report",
    "generated_at_now",
]

#: Output formats ``--format`` accepts. CSV tables are always written; PNG figures whenever
#: Markdown or HTML is (both show them).
FORMATS = ("md", "html", "json", "csv", "png")

_FIG_DPI = 100


# --------------------------------------------------------------------------- JSON


def report_to_dict(report) -> dict:
    """The whole report as JSON-ready nested dicts (NaN becomes null)."""
    from tuktuk_tui.jsonout import to_jsonable

    return {"schema": "tuktuk-report/1", "report": to_jsonable(report)}


# --------------------------------------------------------------------------- tables


@dataclass(frozen=True)
class Table:
    """A table shown in Markdown/HTML (rounded) and written as CSV (full precision)."""

    name: str
    caption: str
    headers: tuple[str, ...]
    rows: tuple[tuple[Any, ...], ...]
    #: Rows shown in Markdown/HTML when not all of them (the CSV always has every row).
    shown: tuple[tuple[Any, ...], ...] | None = None


def _v(value) -> float:
    """The float of a report Value (NaN when invalid)."""
    return value.value if value.valid else math.nan


def _comfort_table(report, segments: bool = False) -> Table:
    rows = []
    for r in report.comfort.rows:
        if segments and r.scope != "segment":
            continue
        z = r.axis("z")
        ax = {a.axis: a for a in r.axes}
        rows.append(
            (
                r.scope,
                r.lap_id,
                r.speed_kmh,
                r.run,
                r.segment or "",
                r.trace.t_start,
                r.trace.t_end,
                r.trace.n_samples,
                _v(ax["x"].a_w) if "x" in ax else math.nan,
                _v(ax["y"].a_w) if "y" in ax else math.nan,
                _v(z.a_w) if z else math.nan,
                _v(r.a_v),
                _v(z.mtvv) if z else math.nan,
                _v(z.vdv) if z else math.nan,
                _v(z.crest_factor) if z else math.nan,
                _v(z.peak) if z else math.nan,
                r.label,
                "; ".join(r.labels_overlap),
                ", ".join(a.axis for a in r.axes if a.additional_methods_needed) or "no",
            )
        )
    if segments:
        return Table(
            "comfort_segments",
            "Comfort per segment of each lap (a segment runs from its mark to the next mark or "
            "the lap's end); columns as in the comfort table.",
            _COMFORT_HEADERS,
            tuple(rows),
        )
    return Table(
        "comfort",
        "Comfort of the whole recording and per lap (seat; ISO 2631-1 clause 6, Annex C). "
        "Gravity removed once by projecting the whole recording on its measured vertical, as "
        "`tuktuk analyze` does (a lap here equals `tuktuk analyze --lap N`). a_w in m/s², VDV "
        "in m/s^1.75; MTVV, VDV, crest factor and peak of the vertical axis (Wk); "
        "additional_methods: the axes where ISO 2631-1 6.3.3 asks for more than the basic method "
        "(reasons in report.json). The CSV holds the segments too (scope = segment).",
        _COMFORT_HEADERS,
        tuple(rows),
        tuple(r for r in rows if r[0] != "segment"),
    )


_COMFORT_HEADERS = (
    "scope", "lap", "speed_kmh", "run", "segment", "t_start_s", "t_end_s", "n",
    "a_wx", "a_wy", "a_wz", "a_v", "mtvv_z", "vdv_z", "crest_z", "peak_z",
    "label", "annex_c_bands", "additional_methods",
)


def _agreement_table(report) -> Table:
    rows = tuple(
        (
            a.speed_kmh,
            a.segment or "(lap)",
            a.metric,
            " ".join(str(x) for x in a.runs),
            " ".join(str(x) for x in a.lap_ids),
            " ".join(f"{x:.4g}" for x in a.values),
            100.0 * a.spread,
            "FLAG" if a.flagged else "ok",
        )
        for a in report.comfort.agreement
    )
    threshold = report.comfort.agreement[0].threshold if report.comfort.agreement else 0.10
    shown = tuple(r for r in rows if r[1] == "(lap)" or r[-1] == "FLAG")
    return Table(
        "agreement",
        f"Agreement of repeated runs: spread = (max − min) / mean; flagged over "
        f"{100 * threshold:.0f} %. Shown: whole laps and flagged segments "
        f"({len(shown)} of {len(rows)} comparisons; all in the CSV).",
        ("speed_kmh", "segment", "metric", "runs", "laps", "values", "spread_pct", "verdict"),
        rows,
        shown if len(shown) < len(rows) else None,
    )


def _exposure_table(report) -> Table:
    rows = tuple(
        (
            "all laps" if e.speed_kmh is None else e.speed_kmh,
            " ".join(str(i) for i in e.lap_ids),
            e.driving_s,
            *(_v(a) for a in e.a_w_axes),
            e.dominant_axis,
            _v(e.a8_per_hour),
            _v(e.hours_to_action),
            _v(e.hours_to_limit),
            _v(e.vdv_hours_to_action),
            _v(e.vdv_hours_to_limit),
        )
        for e in report.comfort.exposure
    )
    return Table(
        "exposure",
        "Driver exposure (Directive 2002/44/EC; ISO 2631-1 Annex B): A(8) for one hour of such "
        "driving a day, and the daily driving time (h) at which A(8) reaches the action value "
        "0.5 m/s² and the limit value 1.15 m/s² (and the VDV values 9.1 / 21 m/s^1.75).",
        (
            "speed_kmh", "laps", "driving_s", "a_wx", "a_wy", "a_wz", "dominant", "A8_per_hour",
            "h_to_action", "h_to_limit", "vdv_h_to_action", "vdv_h_to_limit",
        ),
        rows,
    )


def _spectra_table(report) -> Table:
    rows = tuple(
        (
            "all" if s.speed_kmh is None else s.speed_kmh,
            " ".join(str(i) for i in s.lap_ids),
            s.trace.n_samples,
            _v(s.sprung_peak_hz),
            _v(s.unsprung_peak_hz),
            _v(s.transmissibility_at_sprung),
        )
        for s in report.spectra.speeds
    )
    # The method is each speed's trace clause (analysis.report.SPECTRA_METHOD): per gap-free
    # stretch, never across a lap junction; shown whole so the caption says how, not just what.
    methods = list(dict.fromkeys(s.trace.clause for s in report.spectra.speeds if s.trace.clause))
    return Table(
        "spectra",
        "Spectral peaks per speed (Welch PSD of the vertical axes, gravity removed): sprung "
        "(seat, body mode) and unsprung (differential, wheel mode); transmissibility seat/diff "
        "at the sprung peak; n = samples of the gap-free stretches the seat PSD used."
        + "".join(f" Method: {m}." for m in methods)
        + (" Segments per speed and stretch: the notes below the table." if methods else ""),
        ("speed_kmh", "laps", "n", "sprung_peak_hz", "unsprung_peak_hz", "T_at_sprung"),
        rows,
    )


def spectra_notes(report) -> tuple[str, ...]:
    """One line per speed: the Welch segments behind its peaks and transmissibility.

    Each value's note from report.json (segments, samples per segment and seconds, resolution,
    segments per gap-free stretch of each lap, the stretches left out as shorter than one
    segment); the seat and differential PSD share one text when their segments are the same.
    """
    out = []
    for s in report.spectra.speeds:
        tag = "the recording" if s.speed_kmh is None else f"{s.speed_kmh:g} km/h"
        laps = f" (laps {', '.join(str(i) for i in s.lap_ids)})" if s.lap_ids else ""
        # The note's leading "resolution 0.1 Hz; " is repeated inside the segment sentence.
        seat, diff = (re.sub(r"^resolution [0-9.e+-]+ Hz; ", "", v.note)
                      for v in (s.sprung_peak_hz, s.unsprung_peak_hz))
        parts = ([f"seat and differential PSD (sprung and unsprung peaks): {seat}"]
                 if seat == diff else
                 [f"seat PSD (sprung peak): {seat}", f"differential PSD (unsprung peak): {diff}"])
        parts.append(f"transmissibility at the sprung peak: {s.transmissibility_at_sprung.note}")
        out.append(f"{tag}{laps}: " + "; ".join(p for p in parts if not p.endswith(": ")) + ".")
    return tuple(out)


def _psd_table(report) -> Table:
    speeds = report.spectra.speeds
    if not speeds:
        return Table("psd", "PSD", ("frequency_hz",), ())
    headers = ["frequency_hz"]
    for s in speeds:
        tag = "all" if s.speed_kmh is None else f"{s.speed_kmh:g}kmh"
        headers += [f"seat_z_{tag}", f"diff_z_{tag}"]
    return Table(
        "psd",
        "PSD ((m/s²)²/Hz) of seat z and differential z per speed.",
        tuple(headers),
        _columns(speeds[0].frequency_hz, [a for s in speeds for a in (s.psd_seat_z, s.psd_diff_z)]),
    )


def _columns(first, arrays) -> tuple[tuple[Any, ...], ...]:
    """Rows of a column table; short or empty columns padded with NaN."""
    rows = []
    for i, f in enumerate(first):
        rows.append((f, *(arr[i] if i < len(arr) else math.nan for arr in arrays)))
    return tuple(rows)


def _transmissibility_table(report) -> Table:
    speeds = [s for s in report.spectra.speeds if s.transmissibility]
    if not speeds:
        return Table("transmissibility", "Transmissibility", ("frequency_hz",), ())
    headers = ["frequency_hz"]
    for s in speeds:
        tag = "all" if s.speed_kmh is None else f"{s.speed_kmh:g}kmh"
        headers += [f"T_{tag}", f"coherence_{tag}"]
    return Table(
        "transmissibility",
        "Transmissibility |H1| differential z → seat z and coherence per speed.",
        tuple(headers),
        _columns(speeds[0].transmissibility_frequency_hz,
                 [a for s in speeds for a in (s.transmissibility, s.coherence)]),
    )


def _modal_table(report) -> Table:
    rows = tuple(
        (
            c.mode,
            c.model,
            c.measured_range_hz[0],
            c.measured_range_hz[1],
            _v(c.model_hz),
            100.0 * c.relative_difference,
            100.0 * c.tolerance,
            "pass" if c.passed else "FAIL",
            c.predicted_peak_hz,
            100.0 * c.predicted_deviation,
            "pass" if c.predicted_passed else "FAIL",
        )
        for c in report.modal.checks
    )
    return Table(
        "modal",
        "Natural frequencies: measured (spectral peaks of this recording, range over the speeds) "
        "against each model's undamped frequencies; difference to the nearest end of the range; "
        "the paper's rule: within 10 %. Like for like: where the model's own acceleration "
        "spectrum peaks on an ISO 8608 road (predicted_peak_hz) against the same range.",
        ("mode", "model", "measured_low_hz", "measured_high_hz", "model_hz", "difference_pct",
         "tolerance_pct", "verdict", "predicted_peak_hz", "predicted_difference_pct",
         "predicted_verdict"),
        rows,
    )


def _identified_table(report) -> Table:
    rows = tuple(
        (v.name, _v(v), v.unit, v.trace.clause, v.note) for v in report.modal.identified
    )
    return Table(
        "identified",
        "Parameters identified from this recording.",
        ("parameter", "value", "unit", "method", "note"),
        rows,
    )


def _tuning_params_table(report) -> Table:
    t = report.tuning
    orig = {v.name: v for v in t.original}
    rec = {v.name: v for v in t.recommended}
    names = list(orig) + [n for n in rec if n not in orig]
    rows = tuple(
        (
            n,
            _v(orig[n]) if n in orig else math.nan,
            _v(rec[n]) if n in rec else math.nan,
            (orig.get(n) or rec.get(n)).unit,
        )
        for n in names
    )
    return Table(
        "tuning_parameters",
        "Suspension parameters: original and recommended.",
        ("parameter", "original", "recommended", "unit"),
        rows,
    )


def _tuning_table(report) -> Table:
    rows = tuple(
        (
            r.lap_id,
            r.speed_kmh,
            r.run,
            _v(r.original_a_w),
            _v(r.recommended_a_w),
            _v(r.original_peak),
            _v(r.recommended_peak),
            r.original_label,
            r.recommended_label,
            _v(r.original_travel_rms),
            _v(r.recommended_travel_rms),
            _v(r.original_tyre_load_rms),
            _v(r.recommended_tyre_load_rms),
        )
        for r in report.tuning.rows
    )
    return Table(
        "tuning",
        "Original against recommended suspension on this recording's laps (the sprung mass driven "
        "by each lap's measured differential acceleration): Wk r.m.s. and peak body acceleration "
        "(m/s²), suspension travel r.m.s. (m) and dynamic tyre load r.m.s. (N).",
        (
            "lap", "speed_kmh", "run", "a_w_original", "a_w_recommended", "peak_original",
            "peak_recommended", "label_original", "label_recommended", "travel_original",
            "travel_recommended", "tyre_load_original", "tyre_load_recommended",
        ),
        rows,
    )


def _quality_table(report) -> Table:
    rows = tuple(
        (
            "recording" if q.lap_id is None else q.lap_id,
            q.n_samples,
            q.rate_hz,
            q.lost_frames,
            q.gaps,
            q.gap_s,
            q.clipped_samples,
            q.held_samples,
        )
        for q in report.data_quality.laps
    )
    return Table(
        "data_quality",
        "Data quality per lap: samples, effective rate, lost frames and gaps (from sequence "
        "numbers), clipped and held samples.",
        ("lap", "n", "rate_hz", "lost_frames", "gaps", "gap_s", "clipped", "held"),
        rows,
    )


def _validity_table(report) -> Table:
    rows = tuple(
        (m.metric, "valid" if m.valid else "NOT valid", m.reason)
        for m in report.data_quality.validity
    )
    return Table(
        "validity",
        "Which metrics are valid for the axes and rate recorded.",
        ("metric", "status", "reason"),
        rows,
    )


def _trace_table(report) -> Table:
    """One row per kind of number: the clause, weighting and sensor behind it."""
    seen: dict[tuple[str, str], tuple] = {}

    def add(v) -> None:
        key = (v.name, v.trace.clause)
        if key not in seen:
            seen[key] = (v.name, v.unit, v.trace.sensor, v.trace.weighting, v.trace.clause)

    for r in report.comfort.rows:
        for a in r.axes:
            for v in (a.a_w, a.mtvv, a.vdv, a.crest_factor, a.peak):
                add(v)
        add(r.a_v)
    for e in report.comfort.exposure:
        for v in (e.a8_per_hour, e.hours_to_action, e.hours_to_limit,
                  e.vdv_hours_to_action, e.vdv_hours_to_limit):
            add(v)
    for s in report.spectra.speeds:
        for v in (s.sprung_peak_hz, s.unsprung_peak_hz, s.transmissibility_at_sprung):
            add(v)
    for c in report.modal.checks:
        add(c.measured_hz)
        add(c.model_hz)
    for v in report.modal.identified:
        add(v)
    for r in report.tuning.rows:
        for v in (r.original_a_w, r.original_peak, r.original_travel_rms, r.original_tyre_load_rms):
            add(v)
    return Table(
        "traceability",
        "Where each kind of number comes from (every number's own sample range is in report.json "
        "and in the CSV tables).",
        ("quantity", "unit", "sensor", "weighting", "clause / equation"),
        tuple(seen[k] for k in sorted(seen)),
    )


def _provenance_table(report) -> Table:
    p = report.provenance
    rows = [
        ("tool", f"{p.tool} {p.tool_version}"),
        ("analysis", p.analysis_version),
        ("recording", p.recording),
        ("recording sha256", p.recording_sha256),
    ]
    rows += [(f"file {f.name}", f"{f.size_bytes} B, sha256 {f.sha256}") for f in p.files]
    rows += [(f"library {k}", v) for k, v in p.library_versions]
    rows += [(f"setting {k}", v) for k, v in p.settings]
    return Table("provenance", "Provenance.", ("item", "value"), tuple(rows))


def report_tables(report) -> tuple[Table, ...]:
    """Every table of the report, in document order."""
    return (
        _comfort_table(report),
        _comfort_table(report, segments=True),
        _agreement_table(report),
        _exposure_table(report),
        _spectra_table(report),
        _psd_table(report),
        _transmissibility_table(report),
        _identified_table(report),
        _modal_table(report),
        _tuning_params_table(report),
        _tuning_table(report),
        _quality_table(report),
        _validity_table(report),
        _trace_table(report),
        _provenance_table(report),
    )


def _cell(x: Any) -> str:
    """A rounded cell for Markdown/HTML."""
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


def _csv_cell(x: Any) -> str:
    if x is None:
        return ""
    if isinstance(x, float):
        return repr(x) if math.isfinite(x) else ""
    return str(x)


def _table_csv(table: Table) -> str:
    buf = io.StringIO()
    writer = csv.writer(buf, lineterminator="\n")
    writer.writerow(table.headers)
    for row in table.rows:
        writer.writerow([_csv_cell(x) for x in row])
    return buf.getvalue()


# --------------------------------------------------------------------------- document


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
                lines.append("| " + " | ".join(_md_escape(_cell(x)) for x in row) + " |")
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
                "<tr>" + "".join(f"<td>{html.escape(_cell(x))}</td>" for x in row) + "</tr>"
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


# --------------------------------------------------------------------------- figures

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

    fig = Figure(figsize=(width, height), dpi=_FIG_DPI)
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
    values = [_v(r.a_v) if r.a_v.valid else _v(r.axis("z").a_w) if r.axis("z") else math.nan for r in laps]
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
        v = _v(r.a_v) if use_av else (_v(z.a_w) if z else math.nan)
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
            ax.plot(i, _v(c.model_hz), "D", color=colour, ms=8, mec="k")
            ax.annotate(f"{_v(c.model_hz):.3g} Hz\n{'pass' if c.passed else 'FAIL'} "
                        f"({100 * c.relative_difference:+.0f} %)", (i, _v(c.model_hz)),
                        textcoords="offset points", xytext=(8, -4), fontsize=7, color=colour)
        ax.set_xticks(range(len(mine)), [c.model for c in mine], fontsize=8)
        ax.set_xlim(-0.5, len(mine) - 0.1)
        top = max([hi * (1 + tol)] + [_v(c.model_hz) for c in mine if math.isfinite(_v(c.model_hz))])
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
        orig = [scale * _v(getattr(r, f"original_{key}")) for r in rows]
        rec = [scale * _v(getattr(r, f"recommended_{key}")) for r in rows]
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


def _png_bytes(fig) -> bytes:
    from matplotlib.backends.backend_agg import FigureCanvasAgg

    FigureCanvasAgg(fig)
    buf = io.BytesIO()
    # No Software chunk and no timestamp: the PNG is a function of the figure only.
    fig.savefig(buf, format="png", dpi=_FIG_DPI, metadata={"Software": None})
    return buf.getvalue()


def render_figures(report) -> dict[str, bytes]:
    """All figures that the report has data for, as PNG bytes (name → bytes)."""
    import matplotlib

    out: dict[str, bytes] = {}
    with matplotlib.rc_context(
        {"font.family": "DejaVu Sans", "svg.hashsalt": "tuktuk", "path.simplify": True}
    ):
        for name, make in _FIGURES.items():
            fig = make(report)
            if fig is not None:
                out[name] = _png_bytes(fig)
    return out


# --------------------------------------------------------------------------- bundle


def _write(path: Path, data: bytes) -> None:
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_name(path.name + ".tmp")
    tmp.write_bytes(data)
    os.replace(tmp, path)


def write_bundle(report, out_dir: Path | str, formats: Sequence[str] = ("md", "html", "json")) -> list[Path]:
    """Write the report bundle into ``out_dir``; return the paths written, sorted.

    Parameters
    ----------
    report : analysis.report.Report
    out_dir : path
        Created if missing.
    formats : sequence of str
        Any of :data:`FORMATS`. CSV tables are always written; PNG figures whenever
        ``md``, ``html`` or ``png`` is asked for.
    """
    unknown = [f for f in formats if f not in FORMATS]
    if unknown or not formats:
        raise InputError(
            f"unknown report format {', '.join(unknown) or '(none)'}; choose from {', '.join(FORMATS)}"
        )
    out = Path(out_dir)
    try:
        out.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise InputError(f"cannot create output folder {out}: {exc.strerror}; choose another --out") from exc
    if not out.is_dir():
        raise InputError(f"{out} is not a folder; choose another --out")
    written: list[Path] = []
    tables = {t.name: t for t in report_tables(report)}
    for t in tables.values():
        p = out / "tables" / f"{t.name}.csv"
        _write(p, _table_csv(t).encode("utf-8"))
        written.append(p)
    figures: dict[str, bytes] = {}
    if {"md", "html", "png"} & set(formats):
        figures = render_figures(report)
        for name, data in figures.items():
            p = out / "figures" / f"{name}.png"
            _write(p, data)
            written.append(p)
    if "md" in formats:
        p = out / "report.md"
        _write(p, render_markdown(report, tables, tuple(figures)).encode("utf-8"))
        written.append(p)
    if "html" in formats:
        p = out / "report.html"
        _write(p, render_html(report, tables, figures).encode("utf-8"))
        written.append(p)
    if "json" in formats:
        p = out / "report.json"
        text = json.dumps(report_to_dict(report), sort_keys=True, indent=1, ensure_ascii=False)
        _write(p, (text + "\n").encode("utf-8"))
        written.append(p)
    return sorted(written)


# --------------------------------------------------------------------------- recording


def recording_files(folder: Path | str, *, exclude: Sequence[Path] = ()):
    """sha256 of every regular file directly in a recording folder (sorted by name).

    Sub-folders (a report written inside the recording, for instance) are not part of the
    recording and are skipped, as are paths in ``exclude``.
    """
    from analysis.report import FileHash

    root = Path(folder)
    excluded = {Path(p).resolve() for p in exclude}
    out = []
    for path in sorted(root.iterdir(), key=lambda p: p.name):
        if not path.is_file() or path.resolve() in excluded or path.name.endswith(".tmp"):
            continue
        digest = hashlib.sha256()
        with path.open("rb") as fh:
            for chunk in iter(lambda: fh.read(1 << 20), b""):
                digest.update(chunk)
        out.append(FileHash(name=path.name, size_bytes=path.stat().st_size, sha256=digest.hexdigest()))
    return tuple(out)


def generated_at_now() -> str:
    """The report's one timestamp: now in UTC, or ``SOURCE_DATE_EPOCH`` when set."""
    epoch = os.environ.get("SOURCE_DATE_EPOCH")
    if epoch is not None:
        try:
            moment = _dt.datetime.fromtimestamp(int(epoch), tz=_dt.timezone.utc)
        except (ValueError, OverflowError, OSError) as exc:
            raise InputError(f"SOURCE_DATE_EPOCH={epoch!r} is not a Unix time; unset it") from exc
    else:
        moment = _dt.datetime.now(tz=_dt.timezone.utc)
    return moment.replace(microsecond=0).isoformat().replace("+00:00", "Z")


def make_report(path: Path | str, settings=None, *, generated_at: str | None = None):
    """Load a recording folder and build its :class:`analysis.report.Report`."""
    from analysis.report import build_report
    from tuktuk_tui import __version__

    from tuktuk_tui.recording.loader import report_data

    data = report_data(path)
    files = recording_files(path)
    return build_report(
        data,
        settings,
        files=files,
        tool_version=__version__,
        generated_at=generated_at if generated_at is not None else generated_at_now(),
    )
