"""``tuktuk catalog``: the Parquet dataset of 50 virtual sessions, incremental builds, DuckDB
queries that give compare's numbers, and output that is safe to open elsewhere."""

from __future__ import annotations

import csv
import io
import json
import shutil


from tuktuk_tui.cli import main

from .conftest import PAIRED_SEEDS


def _query(capsys, catalog, sql, *flags):
    assert main(["catalog", "query", sql, "--catalog", str(catalog), *flags]) == 0
    return capsys.readouterr().out


def test_a_v_by_vehicle_and_speed_is_compares_number(study, catalog, capsys):
    rows = json.loads(_query(capsys, catalog, "SELECT vehicle, speed_kmh, avg(a_v) AS a_v, "
                             "count(*) AS n FROM laps GROUP BY vehicle, speed_kmh", "--json"))
    by = {(r["vehicle"], r["speed_kmh"]): r for r in rows}
    for seed in PAIRED_SEEDS:
        soft, hard = study["paired"][seed]
        assert main(["compare", str(soft), str(hard), "--json", "--boot", "200"]) == 0
        diffs = json.loads(capsys.readouterr().out)["comparisons"][0]["differences"]
        for d in diffs:
            if d["metric"] != "a_v" or d["speed_kmh"] is None:
                continue
            # The same laps through the same lap_metrics: the same floats, not just close.
            assert by[(f"tuk-tuk soft-{seed}", d["speed_kmh"])]["a_v"] == d["a"]
            assert by[(f"tuk-tuk hard-{seed}", d["speed_kmh"])]["a_v"] == d["b"]
            assert by[(f"tuk-tuk soft-{seed}", d["speed_kmh"])]["n"] == 2


def test_tables_partitions_and_counts(catalog, capsys):
    import pyarrow.dataset as ds

    out = json.loads(_query(capsys, catalog, "SELECT (SELECT count(*) FROM sessions) s, "
                            "(SELECT count(*) FROM laps) l, (SELECT count(*) FROM segments) g, "
                            "(SELECT count(DISTINCT vehicle) FROM laps) v", "--json"))[0]
    # 4 + 21 sessions of 4 laps, 25 of 2 laps; 16 segments a lap; 4 + 3 + 2 vehicles.
    assert out == {"s": 50, "l": 4 * 4 + 21 * 4 + 25 * 2, "g": 16 * 150, "v": 9}
    files = sorted(p.relative_to(catalog).as_posix() for p in catalog.glob("laps/*/*/*.parquet"))
    assert len(files) == 50
    assert any(f.startswith("laps/vehicle=tuk-tuk soft-1/date=2026-01-05/") for f in files)
    # The layout any Hive-partition reader (Spark, Trino, Arrow) takes as it is.
    table = ds.dataset(catalog / "segments", format="parquet", partitioning="hive").to_table()
    assert table.num_rows == 16 * 150
    assert {"vehicle", "date", "segment", "a_v", "session_id", "setup"} <= set(table.column_names)
    meta = json.loads(_query(capsys, catalog, "SELECT setup, rate_hz, range_g, k_s, frames "
                             "FROM sessions WHERE vehicle = 'tuk-tuk hard-1'", "--json"))
    assert meta[0]["setup"] == "field-hard" and meta[0]["rate_hz"] == 250
    assert meta[0]["range_g"] == 4 and meta[0]["k_s"] > 0 and meta[0]["frames"] > 0


def test_incremental_build_and_removal(study, tmp_path, capsys):
    from tuktuk_tui.recording.session import Session

    root = tmp_path / "recordings"
    root.mkdir()
    for p in study["extra"][:3]:
        shutil.copytree(p, root / p.name)
    out = tmp_path / "catalog"
    assert main(["catalog", "build", str(root), "--out", str(out), "--json", "--jobs", "1"]) == 0
    first = json.loads(capsys.readouterr().out)
    assert len(first["added"]) == 3
    assert main(["catalog", "build", str(root), "--out", str(out), "--json"]) == 0
    again = json.loads(capsys.readouterr().out)
    assert len(again["unchanged"]) == 3 and not again["added"] and not again["changed"]
    # A relabelled setup (a manifest edit) is a changed session; a new folder is added; a
    # removed folder leaves the catalog.
    changed = root / study["extra"][0].name
    with Session.open(changed) as s:
        s.update(setup="=HYPERLINK(\"x\")")
    shutil.copytree(study["extra"][3], root / study["extra"][3].name)
    shutil.rmtree(root / study["extra"][1].name)
    assert main(["catalog", "build", str(root), "--out", str(out), "--json"]) == 0
    third = json.loads(capsys.readouterr().out)
    assert third["changed"] == [changed.name]
    assert third["added"] == [study["extra"][3].name]
    assert third["removed"] == [study["extra"][1].name]
    assert len(third["unchanged"]) == 1
    text = _query(capsys, out, "SELECT session_id, setup FROM sessions ORDER BY session_id",
                  "--csv")
    rows = list(csv.reader(io.StringIO(text)))
    assert len(rows) == 1 + 3
    setups = {r[0]: r[1] for r in rows[1:]}
    # A spreadsheet must not run a label as a formula.
    assert setups[changed.name] == "'=HYPERLINK(\"x\")"
    assert not list(out.glob(f"*/*/*/{study['extra'][1].name}.parquet"))


def test_table_output_and_bad_input(catalog, tmp_path, capsys):
    text = _query(capsys, catalog, "SELECT vehicle, count(*) AS laps FROM laps GROUP BY vehicle "
                  "ORDER BY vehicle")
    assert text.splitlines()[0].split() == ["vehicle", "laps"]
    assert "(9 rows)" in text
    assert main(["catalog", "query", "SELEC 1", "--catalog", str(catalog)]) == 2
    err = capsys.readouterr().err
    assert "SQL:" in err and "syntax error" in err and len(err.strip().splitlines()) == 1
    assert main(["catalog", "query", "SELECT 1", "--catalog", str(tmp_path)]) == 2
    assert "not a catalog" in capsys.readouterr().err
    assert main(["catalog", "build", str(tmp_path / "nope"), "--out", str(tmp_path)]) == 2
    assert "no such folder" in capsys.readouterr().err


def test_filter_by_vehicle_date_and_setup(study, catalog):
    from tuktuk_tui.recording.catalog import catalog_filter

    assert len(catalog_filter(catalog)) == 50
    soft, hard = study["paired"][PAIRED_SEEDS[0]]
    assert catalog_filter(catalog, vehicle="SOFT-1") == {soft.name}
    assert catalog_filter(catalog, date="2026-01-05", setup="hard") == {
        study["paired"][s][1].name for s in PAIRED_SEEDS}
    # A typed value is data: SQL or LIKE wildcards in it match nothing.
    assert catalog_filter(catalog, setup="' OR 1=1 --") == set()
    assert catalog_filter(catalog, vehicle="tuk_tuk") == set()
