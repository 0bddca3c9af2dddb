"""The report bundle's shocks and time histories, read from the files ``tuktuk report`` writes
for the demo recording: the shock table, the time history CSV, the shock counts of the comfort
matrix and the time history figures, checked against ``tuktuk shocks --json`` and
:func:`analysis.time_history.lap_time_history` on the same laps."""

from __future__ import annotations

import contextlib
import csv
import io
import json
import math
from pathlib import Path

import pytest

from tuktuk_tui.cli import main

DEMO = Path(__file__).resolve().parents[2] / "recordings" / "demo-paper-plan"


@pytest.fixture(scope="module")
def bundle(tmp_path_factory):
    assert (DEMO / "manifest.json").is_file(), "recordings/demo-paper-plan is missing"
    out = tmp_path_factory.mktemp("road-bundle")
    assert main(["report", str(DEMO), "--out", str(out)]) == 0
    text = io.StringIO()
    with contextlib.redirect_stdout(text):
        assert main(["shocks", str(DEMO), "--json"]) == 0
    return out, json.loads(text.getvalue())


def _rows(path: Path) -> list[dict]:
    with path.open(encoding="utf-8", newline="") as fh:
        return list(csv.DictReader(fh))


def test_the_shock_table_holds_the_shocks_of_tuktuk_shocks(bundle):
    out, shocks = bundle
    rows = _rows(out / "tables" / "shocks.csv")
    assert shocks["shocks"], "the demo has shocks (potholes at 30 and 40 km/h)"
    assert len(rows) == len(shocks["shocks"])
    first_t = 1.873  # the demo's first sample (samples.csv), device seconds
    for row, ref in zip(rows, shocks["shocks"]):
        # tuktuk shocks counts from the first sample, as the table's first column
        assert float(row["t_from_record_start_s"]) == pytest.approx(ref["t"], abs=1e-3)
        assert float(row["t_device_s"]) == pytest.approx(ref["t"] + first_t, abs=1e-3)
        assert int(row["lap"]) == ref["lap"]
        assert row["segment"] == ref["segment"]
        assert float(row["peak_m_s2"]) == pytest.approx(ref["peak_m_s2"], abs=1e-3)
        assert float(row["vdv4_share_pct"]) == pytest.approx(100 * ref["vdv4_share"], abs=0.01)
        assert row["road_first"] == {True: "yes", False: "no", None: ""}[ref["road_input"]]


def test_the_comfort_matrix_counts_the_shocks_per_lap_and_segment(bundle):
    out, shocks = bundle
    comfort = _rows(out / "tables" / "comfort.csv")
    segments = _rows(out / "tables" / "comfort_segments.csv")
    events = shocks["shocks"]
    whole = next(r for r in comfort if r["scope"] == "recording")
    assert int(whole["shocks"]) == len(events)
    for r in (r for r in comfort if r["scope"] == "lap"):
        assert int(r["shocks"]) == sum(1 for e in events if e["lap"] == int(r["lap"])), r["lap"]
    for r in segments:
        expected = sum(1 for e in events if e["lap"] == int(r["lap"])
                       and float(r["t_start_s"]) <= e["t"] <= float(r["t_end_s"]))
        assert int(r["shocks"]) == expected, (r["lap"], r["segment"])
    # every shock falls in one segment row: none counted twice, none lost
    assert sum(int(r["shocks"]) for r in segments) == len(events)


def test_the_time_history_csv_is_the_running_rms_and_vdv_of_each_lap(bundle):
    from analysis.time_history import lap_time_history
    from tuktuk_tui.recording.lap_signals import read_laps

    out, _ = bundle
    rows = _rows(out / "tables" / "time_history.csv")
    lap = read_laps(DEMO, 3)[0]
    h = lap_time_history(lap.seat, lap.fs, t0=lap.t0)
    mine = [r for r in rows if r["lap"] == "3"]
    assert len(mine) == len(h.t_s) == int(lap.seat.shape[0] / lap.fs)
    assert {r["lap"] for r in rows} == {"1", "2", "3", "4", "5", "6"}
    for k in (0, len(mine) // 2, len(mine) - 1):
        assert float(mine[k]["t_lap_s"]) == pytest.approx(k + 1.0)
        # the device clock: the lap's start from the first sample, plus the clock there
        assert float(mine[k]["t_device_s"]) == pytest.approx(lap.t0 + k + 1.0 + lap.record_t0)
        assert float(mine[k]["rms_z_m_s2"]) == pytest.approx(float(h.running_rms["z"][k]), rel=1e-9)
        assert float(mine[k]["vdv_z_m_s1.75"]) == pytest.approx(float(h.vdv["z"][k]), rel=1e-9)
    # the last second's VDV is the lap's (it accumulates over the lap)
    assert float(mine[-1]["vdv_z_m_s1.75"]) == pytest.approx(h.vdv_total["z"], rel=0.02)
    assert max(float(r["rms_z_m_s2"]) for r in mine) <= h.mtvv["z"] + 1e-12
    assert mine[0]["segment"] == "straight 1"
    assert all(not math.isnan(float(r["rms_x_m_s2"])) for r in mine)


def test_each_lap_has_its_time_history_figure_in_the_document(bundle):
    out, shocks = bundle
    for n in range(1, 7):
        png = out / "figures" / f"time_history_lap{n}.png"
        assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
        assert (out / "figures" / f"time_history_lap{n}.svg").read_text("utf-8").startswith("<?xml")
    md = (out / "report.md").read_text("utf-8")
    assert "## Shocks and time history" in md
    assert "](figures/time_history_lap5.png)" in md
    assert f"{len(shocks['shocks'])} shocks:" in md
    assert f"D\\_z {shocks['all_laps']['acceleration_dose_m_s2']:.2f} m/s²" in md
    html = (out / "report.html").read_text("utf-8")
    assert 'id="fig-time_history_lap1"' in html


def test_the_road_files_are_the_same_bytes_twice_and_a_long_shock_list_is_cut_in_the_document():
    import dataclasses

    from tuktuk_tui.bundle import road_tables
    from tuktuk_tui.bundle.tables import table_csv
    from tuktuk_tui.bundle.time_history_figures import time_history_figures
    from tuktuk_tui.recording.road_events import road_events

    road = road_events(DEMO, 5)
    a, b = time_history_figures(road), time_history_figures(road)
    assert list(a) == ["time_history_lap5"]
    assert a["time_history_lap5"].png == b["time_history_lap5"].png
    assert a["time_history_lap5"].svg == b["time_history_lap5"].svg
    assert [table_csv(t) for t in road_tables.road_tables(road)] == [
        table_csv(t) for t in road_tables.road_tables(road)]
    # many shocks: the document shows the largest, the CSV every one
    events = road.summary.events
    many = dataclasses.replace(road.summary, events=events * 30)
    table = road_tables.road_tables(dataclasses.replace(road, summary=many))[0]
    assert len(table.rows) == 30 * len(events) > road_tables.SHOWN_SHOCKS
    assert len(table.shown) == road_tables.SHOWN_SHOCKS
    assert sorted(abs(r[4]) for r in table.shown) == sorted(abs(r[4]) for r in table.rows)[
        -road_tables.SHOWN_SHOCKS:]


def test_report_json_holds_the_doses_and_every_shock(bundle):
    out, shocks = bundle
    road = json.loads((out / "report.json").read_text("utf-8"))["road_events"]
    assert [e["t_s"] for e in road["shocks"]] == pytest.approx([e["t"] for e in shocks["shocks"]],
                                                               abs=1e-3)
    assert road["all_laps"]["acceleration_dose"] == pytest.approx(
        shocks["all_laps"]["acceleration_dose_m_s2"])
    assert [x["shocks"] for x in road["laps"]] == [x["shocks"] for x in shocks["laps"]]
    lap = road["laps"][4]
    assert lap["time_history"]["weightings"] == {"x": "Wd", "y": "Wd", "z": "Wk"}
    assert lap["time_history"]["mtvv"]["z"] > 0 and "6.3.1" in lap["time_history"]["clause"]
