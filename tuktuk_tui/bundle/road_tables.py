"""The report bundle's road events: the shock table of the recording, the time history of every
lap as a table, the shock counts of the comfort matrix, and their place in the document.

The numbers come from :func:`tuktuk_tui.recording.road_events.road_events` (the path of
``tuktuk shocks``): shocks as :func:`analysis.shock_events.find_shocks` defines them, the 1 s
running r.m.s. and VDV of :func:`analysis.time_history.lap_time_history`. Tables are
:class:`~tuktuk_tui.bundle.tables.Table` objects, written as CSV by the one helper
(:func:`tuktuk_tui.csv_cells.csv_document`, through :func:`~tuktuk_tui.bundle.tables.table_csv`).
"""

from __future__ import annotations

import math

from tuktuk_tui.bundle.tables import Table

__all__ = ["road_tables", "bundle_tables", "with_shock_counts", "road_blocks", "shock_count",
           "SHOCKS_COLUMN", "SHOWN_SHOCKS", "road_json"]

#: The comfort matrix's column of shock counts.
SHOCKS_COLUMN = "shocks"
#: Shocks listed in the document (the largest |peak|, in time order); the CSV has all.
SHOWN_SHOCKS = 40


def _shock_table(road) -> Table:
    lap_of = {x.title: x.lap for x in road.laps}
    rows = []
    for title, e in road.summary.events:
        lap = lap_of[title]
        road_first = "" if e.road_input is None else ("yes" if e.road_input else "no")
        rows.append((e.t_s, e.t_s + lap.record_t0, lap.lap, e.segment or "", e.peak,
                     100.0 * e.vdv_share, road_first,
                     math.nan if e.lead_s is None else e.lead_s))
    shown = None
    if len(rows) > SHOWN_SHOCKS:  # the document lists the largest; the CSV holds every one
        largest = set(sorted(range(len(rows)), key=lambda k: -abs(rows[k][4]))[:SHOWN_SHOCKS])
        shown = tuple(r for k, r in enumerate(rows) if k in largest)
    return Table(
        "shocks",
        f"Shocks of the seat (sprung) z, per recording: {road.summary.definition}. t from the "
        "recording's first sample, s; peak = dynamic seat z at the shock, m/s²; vdv4_share_pct "
        "= the shock's share of its lap's VDV⁴ (Wk), %; road_first = the differential "
        "(unsprung) passed its threshold before the seat (road input through the wheel), with "
        "lead_s its lead."
        + (f" Shown: the {SHOWN_SHOCKS} largest of {len(rows)} (all in the CSV)." if shown
           else ""),
        ("t_from_record_start_s", "t_device_s", "lap", "segment", "peak_m_s2",
         "vdv4_share_pct", "road_first", "lead_s"),
        tuple(rows), shown)


def _history_table(road) -> Table:
    rows = []
    header = None
    for x in road.laps:
        if x.history is None:
            continue
        head, lap_rows = x.history.rows()
        header = header or head
        t0 = x.lap.t0
        for r in lap_rows:
            segment = next((s[0] for s in x.segments if s[1] <= r[0] < s[2]), "")
            rows.append((x.lap.lap, r[0] - t0, r[0] + x.lap.record_t0, segment, *r[1:]))
    header = header or ("t_s", "rms_z_m_s2", "vdv_z_m_s1.75")
    clause = next((x.history.clause for x in road.laps if x.history is not None), "")
    return Table(
        "time_history",
        "Time history of every lap, logged each second: the 1 s running r.m.s. of each seat axis "
        f"(x, y: Wd; z: Wk), m/s², and the VDV accumulated since the lap's start, m/s^1.75 "
        f"({clause}). t_lap_s from the lap's start, t_device_s device time; segment: the mark "
        "the second ends in.",
        ("lap", "t_lap_s", "t_device_s", "segment", *header[1:]),
        tuple(rows),
        shown=())


def road_tables(road) -> tuple[Table, ...]:
    """The shock table and the time history table (empty ones when ``road`` is None)."""
    if road is None:
        return ()
    return (_shock_table(road), _history_table(road))


def shock_count(road, lap_id, t_start: float, t_end: float) -> int:
    """Shocks of lap ``lap_id`` (every lap when None) from ``t_start`` up to ``t_end``, s."""
    lap_of = {x.title: x.lap.lap for x in road.laps}
    return sum(1 for title, e in road.summary.events
               if (lap_id is None or lap_of[title] == lap_id) and t_start <= e.t_s < t_end)


def with_shock_counts(comfort: Table, road) -> Table:
    """The comfort matrix (``comfort`` or ``comfort_segments``) with a shock count per row.

    A row counts the shocks inside its own samples (its t_start_s to t_end_s): the recording's
    row all of them, a lap's row its lap's, a segment's row those in that stretch of its lap.
    """
    if road is None:
        return comfort
    h = comfort.headers
    i_scope, i_lap = h.index("scope"), h.index("lap")
    i0, i1 = h.index("t_start_s"), h.index("t_end_s")

    def count(row) -> int:
        lap = None if row[i_scope] == "recording" else row[i_lap]
        # The end of a lap's last sample is its t_end: a shock there is the lap's.
        return shock_count(road, lap, row[i0], row[i1] + 1e-9)

    def add(rows):
        return None if rows is None else tuple((*r, count(r)) for r in rows)

    caption = (comfort.caption + f" {SHOCKS_COLUMN}: shocks of the seat z in the row's samples "
               "(as in the shock table).")
    return Table(comfort.name, caption, (*h, SHOCKS_COLUMN), add(comfort.rows),
                 add(comfort.shown))


def road_blocks(tables: dict, figs: set[str], road) -> list[tuple]:
    """The document's section on shocks and the time history per lap."""
    if road is None or "shocks" not in tables:
        return []
    b: list[tuple] = [("h", 2, "Shocks and time history (ISO 2631-5, ISO 2631-1 6.3)")]
    whole = road.summary.recording
    b.append(("p", "ISO 2631-5:2018 on the seat z over all laps: D_z "
                   f"{whole.acceleration_dose:.2f} m/s², daily D_zd {whole.daily_dose:.2f} m/s² "
                   f"for {whole.exposure_h:g} h a day, R {whole.risk:.2f} ({whole.risk_band}). "
                   f"{len(road.summary.events)} shocks: {road.summary.definition}."))
    if tables["shocks"].rows:
        b.append(("table", tables["shocks"]))
    for x in road.laps:
        name = f"time_history_lap{x.lap.lap}"
        if name in figs:
            h = x.history
            b.append(("figure", name,
                      f"{x.title}: 1 s running r.m.s. of the seat axes and the accumulating z "
                      f"VDV; MTVV z {h.mtvv['z']:.2f} m/s² at {h.t_mtvv['z'] - x.lap.t0:.1f} s, "
                      f"{len(x.shocks.events)} shocks marked, segments shaded."))
        elif x.history is None:
            b.append(("p", f"{x.title}: no time history ({x.history_reason})."))
    b.append(("p", "Every second of every lap's time history is in tables/time_history.csv."))
    return b


def bundle_tables(tables: dict, road) -> dict:
    """The report's tables with the road events added: shock counts in the comfort matrix, the
    shock and time history tables (``tables`` as it is when ``road`` is None)."""
    if road is None:
        return tables
    out = dict(tables)
    for name in ("comfort", "comfort_segments"):
        if name in out:
            out[name] = with_shock_counts(out[name], road)
    out.update({t.name: t for t in road_tables(road)})
    return out


def road_json(road) -> dict:
    """The road events for ``report.json``: the ISO 2631-5 doses per lap, segment and
    recording, every shock, and each lap's MTVV and VDV (the per-second values are in
    ``tables/time_history.csv``)."""
    from tuktuk_tui.jsonout import to_jsonable

    s = road.summary
    lap_of = {x.title: x.lap.lap for x in road.laps}
    return to_jsonable({
        "source": road.source, "shock_definition": s.definition, "all_laps": s.recording,
        "segments": [{"segment": name, "dose": dose, "shocks": count}
                     for name, dose, count in s.segments],
        "laps": [{"lap": x.lap.lap, "title": x.title, "dose": lap.dose,
                  "shocks": len(lap.table.events), "notes": list(x.lap.notes),
                  "time_history": None if x.history is None else {
                      "clause": x.history.clause, "weightings": x.history.weightings,
                      "mtvv": x.history.mtvv,
                      "t_mtvv_s": {k: v - x.lap.t0 for k, v in x.history.t_mtvv.items()},
                      "vdv": x.history.vdv_total},
                  "time_history_reason": x.history_reason}
                 for x, lap in zip(road.laps, s.laps)],
        "shocks": [{"lap": lap_of[title], **to_jsonable(e)} for title, e in s.events],
    })
