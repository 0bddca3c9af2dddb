"""The report as tables: one :class:`Table` per section of :class:`analysis.report.Report`.

Each table is shown rounded in Markdown and HTML (see :mod:`tuktuk_tui.bundle.document`) and
written in full precision as ``tables/<name>.csv`` (:func:`table_csv`). Column names here are
the CSV's machine names; the document shows them in words with their units.
"""

from __future__ import annotations

import math
import re
from dataclasses import dataclass
from typing import Any

from tuktuk_tui.csv_cells import csv_document

__all__ = ["Table", "report_tables", "spectra_notes", "table_csv", "value_of"]


@dataclass(frozen=True)
class Table:
    """A table shown in Markdown/HTML (rounded) and written as CSV (full precision)."""

    name: str
    caption: str
    headers: tuple[str, ...]
    rows: tuple[tuple[Any, ...], ...]
    #: Rows shown in Markdown/HTML when not all of them (the CSV always has every row).
    shown: tuple[tuple[Any, ...], ...] | None = None


def value_of(value) -> float:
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
                value_of(ax["x"].a_w) if "x" in ax else math.nan,
                value_of(ax["y"].a_w) if "y" in ax else math.nan,
                value_of(z.a_w) if z else math.nan,
                value_of(r.a_v),
                r.label,
                "; ".join(r.labels_overlap),
                value_of(z.mtvv) if z else math.nan,
                value_of(z.vdv) if z else math.nan,
                value_of(z.crest_factor) if z else math.nan,
                value_of(z.peak) if z else math.nan,
                ", ".join(a.axis for a in r.axes if a.additional_methods_needed) or "no",
                _clipping_cell(r),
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
        "in m/s^1.75; the Annex C label is read off the total value a_v beside it (Wd x, Wd y, "
        "Wk z; k = 1, ISO 2631-1 6.5, 8.2.3); MTVV, VDV, crest factor and peak of the vertical "
        "axis (Wk); "
        "additional_methods: the axes where ISO 2631-1 6.3.3 asks for more than the basic method "
        "(reasons in report.json); clipped: the sensors with clipped samples in the row, "
        "their count and share of its time - that row's figures are lower bounds (the "
        "signal went past what the sensor records). The CSV holds the segments too "
        "(scope = segment).",
        _COMFORT_HEADERS,
        tuple(rows),
        tuple(r for r in rows if r[0] != "segment"),
    )


_COMFORT_HEADERS = (
    "scope", "lap", "speed_kmh", "run", "segment", "t_start_s", "t_end_s", "n",
    "a_wx", "a_wy", "a_wz", "a_v", "label", "annex_c_bands", "mtvv_z", "vdv_z", "crest_z",
    "peak_z", "additional_methods", "clipped_lower_bound",
)


def _clipping_cell(row) -> str:
    """"seat 40 samples (0.8 % of the time)" per clipped sensor of a comfort row, or "no"."""
    from analysis.stretch_clipping import clipping_text

    return clipping_text(row.clipping) or "no"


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
            *(value_of(a) for a in e.a_w_axes),
            e.dominant_axis,
            value_of(e.a8_per_hour),
            value_of(e.hours_to_action),
            value_of(e.hours_to_limit),
            value_of(e.vdv_hours_to_action),
            value_of(e.vdv_hours_to_limit),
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
            value_of(s.sprung_peak_hz),
            value_of(s.unsprung_peak_hz),
            value_of(s.transmissibility_at_sprung),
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
            value_of(c.model_hz),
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
        (v.name, value_of(v), v.unit, v.trace.clause, v.note) for v in report.modal.identified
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
            value_of(orig[n]) if n in orig else math.nan,
            value_of(rec[n]) if n in rec else math.nan,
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
            value_of(r.original_a_v),
            r.original_label,
            value_of(r.recommended_a_v),
            r.recommended_label,
            value_of(r.original_a_w),
            value_of(r.recommended_a_w),
            value_of(r.original_peak),
            value_of(r.recommended_peak),
            value_of(r.original_travel_rms),
            value_of(r.recommended_travel_rms),
            value_of(r.original_tyre_load_rms),
            value_of(r.recommended_tyre_load_rms),
        )
        for r in report.tuning.rows
    )
    return Table(
        "tuning",
        "Original against recommended suspension on this recording's laps (the sprung mass driven "
        "by each lap's measured differential acceleration): the comfort total value a_v with its "
        "Annex C label (x, y: the seat's measured Wd a_w; z: the model's body, Wk; k = 1), Wk "
        "r.m.s. and peak body acceleration (m/s²), suspension travel r.m.s. (m) and dynamic "
        "tyre load r.m.s. (N).",
        (
            "lap", "speed_kmh", "run", "a_v_original", "label_original", "a_v_recommended",
            "label_recommended", "a_w_original", "a_w_recommended", "peak_original",
            "peak_recommended", "travel_original", "travel_recommended", "tyre_load_original",
            "tyre_load_recommended",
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


def table_csv(table: Table) -> str:
    """The table as CSV text: every row, full precision, text cells neutralised."""
    return csv_document(table.headers, table.rows)
