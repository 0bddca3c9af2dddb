"""``tuktuk compare`` and analysis.compare on virtual setup studies: direction, intervals,
verdicts, the same setup on other roads, checks of the test itself."""

from __future__ import annotations

import json

import numpy as np
import pytest

from analysis.compare import SetupTable, compare_setups, runs_needed, segment_differences
from analysis.compare_checks import FieldConditions, check_conditions
from tuktuk_tui.cli import main

from .conftest import PAIRED_SEEDS, SAME_PRESET_SEEDS


def _compare_json(capsys, *argv):
    assert main(["compare", *map(str, argv), "--json"]) == 0
    return json.loads(capsys.readouterr().out)


@pytest.mark.parametrize("seed", PAIRED_SEEDS)
def test_hard_rides_worse_than_soft_at_30_and_40(study, capsys, seed):
    soft, hard = study["paired"][seed]
    res = _compare_json(capsys, soft, hard)
    c = res["comparisons"][0]
    assert c["checks"] == []  # same plan, route, sensors and road: nothing to name
    by = {(d["metric"], d["speed_kmh"]): d for d in c["differences"]}
    for speed in (30.0, 40.0):
        for metric in ("a_v", "a_w_z", "vdv_z"):
            d = by[(metric, speed)]
            # The stiffer field preset (1.181/10.517 Hz against 1.058/9.428 Hz) rides harder.
            assert d["difference"] > 0 and d["low"] > 0, d["text"]
            assert d["verdict"] == "worse"
            assert d["n_runs_a"] == d["n_runs_b"] == 2 and d["paired"]
            assert d["low"] <= d["difference"] <= d["high"]
    # Reversed, the same numbers change sign and B is better.
    back = _compare_json(capsys, hard, soft)["comparisons"][0]
    rev = {(d["metric"], d["speed_kmh"]): d for d in back["differences"]}
    for speed in (30.0, 40.0):
        assert rev[("a_v", speed)]["verdict"] == "better"
        assert rev[("a_v", speed)]["difference"] == pytest.approx(-by[("a_v", speed)]
                                                                  ["difference"], rel=1e-12)
    # The identification sees the stiffer spring, with the fits' uncertainty.
    params = {p["name"]: p for p in c["parameters"]}
    assert params["k_s"]["verdict"] == "higher" and params["k_s"]["low"] > 0


def test_same_preset_on_other_roads_is_not_distinguishable(study, metrics_of):
    from tuktuk_tui.recording.lap_metrics import setup_table

    seeds = SAME_PRESET_SEEDS
    verdicts = []
    for s0, s1 in zip(seeds[:-1], seeds[1:]):
        a = setup_table(metrics_of(study["same"][s0]))
        b = setup_table(metrics_of(study["same"][s1]))
        c = compare_setups(a, b)
        verdicts.append(c.difference("a_v", None).verdict)
        for speed in (30.0, 40.0):
            verdicts.append(c.difference("a_v", speed).verdict)
    share = verdicts.count("not distinguishable") / len(verdicts)
    assert len(verdicts) == 3 * 20
    assert share >= 0.9, verdicts


def test_text_table_names_method_and_verdicts(study, capsys):
    soft, hard = study["paired"][PAIRED_SEEDS[0]]
    assert main(["compare", str(soft), str(hard), "--segments", "--boot", "500"]) == 0
    out = capsys.readouterr().out
    assert "hierarchical bootstrap" in out and "500 bootstrap resamples" in out
    assert "field-hard − field-soft" in out
    assert "a_v" in out and "worse" in out
    assert "a_v at 30 km/h, left curve 1" in out  # per speed × segment rows
    assert "k_s:" in out


def test_one_run_per_speed_is_too_few_runs(study, capsys):
    soft = study["paired"][PAIRED_SEEDS[0]][0]
    other = study["extra"][0]  # one run each at 30 and 40 km/h
    c = _compare_json(capsys, soft, other)["comparisons"][0]
    d = {(x["metric"], x["speed_kmh"]): x for x in c["differences"]}
    # One run of B per speed: the between-run spread is unknown.
    assert d[("a_v", 30.0)]["verdict"] == "too few runs"
    assert d[("a_v", 30.0)]["runs_needed"] >= 2
    assert "too few runs" in d[("a_v", 30.0)]["text"]


def test_other_speeds_and_rougher_road_are_named(study, tmp_path, capsys):
    from tuktuk_tui.sim.study import make_study_session

    soft = study["paired"][PAIRED_SEEDS[0]][0]
    rough = make_study_session(tmp_path, preset="field-soft", seed=1, road_class="E",
                               plan=((20.0, 1), (30.0, 1), (30.0, 2)), route_length_m=400.0,
                               idle_s=1.0)
    c = _compare_json(capsys, soft, rough)["comparisons"][0]
    kinds = {k["kind"]: k["text"] for k in c["checks"]}
    assert set(kinds) == {"speeds", "road"}
    assert "only in A (field-soft): 40 km/h; only in B (field-soft): 20 km/h" in kinds["speeds"]
    # Class E is two ISO 8608 classes rougher: 16 times the PSD, far beyond the factor 2.
    assert "road input at 30 km/h differs" in kinds["road"]
    assert c["speeds_kmh"] == [30.0]


def test_bad_input_is_one_line_exit_2(study, tmp_path, capsys):
    soft = study["paired"][PAIRED_SEEDS[0]][0]
    assert main(["compare", str(soft)]) == 2
    assert "at least two recordings" in capsys.readouterr().err
    assert main(["compare", str(soft), str(tmp_path / "nope")]) == 2
    err = capsys.readouterr().err
    assert "no such file or folder" in err and "Traceback" not in err
    assert main(["compare", str(soft), str(soft)]) == 2
    bad = tmp_path / "tune.json"
    bad.write_text("{not json")
    hard = study["paired"][PAIRED_SEEDS[0]][1]
    assert main(["compare", str(soft), str(hard), "--predicted", str(bad)]) == 2
    assert "not JSON" in capsys.readouterr().err


def _table(label, level, speeds=(30, 30, 40, 40), runs=(1, 2, 1, 2), seed=0, names=None):
    rng = np.random.default_rng(seed)
    n, k = len(speeds), 8
    ms = level ** 2 * (1 + 0.2 * rng.random((n, k, 3)))
    return SetupTable.from_segments(
        label, speed_kmh=speeds, run=runs, segment_names=names or [f"s{i}" for i in range(k)],
        duration_s=np.full((n, k), 4.0), mean_square=ms, vdv4=ms[:, :, 2] ** 2 * 4.0,
        mtvv=1.3 * np.sqrt(ms[:, :, 2]), peak=3.0 * np.sqrt(ms[:, :, 2]))


def test_rebuilt_lap_values_are_iso_2631_combinations():
    t = _table("a", 0.5)
    # a_w² of a lap = duration-weighted mean of its segments' a_w² (ISO 2631-1 6.1).
    expect = np.sqrt((t.mean_square[0, :, 2] * 4.0).sum() / 32.0)
    assert t.lap_values["a_w_z"][0] == pytest.approx(expect, rel=1e-12)
    # VDV⁴ adds over segments (6.3.2).
    assert t.lap_values["vdv_z"][0] == pytest.approx(t.vdv4[0].sum() ** 0.25, rel=1e-12)
    av = np.sqrt(sum((t.mean_square[0, :, i] * 4.0).sum() / 32.0 for i in range(3)))
    assert t.lap_values["a_v"][0] == pytest.approx(av, rel=1e-12)


def test_intervals_are_reproducible_and_named():
    a, b = _table("a", 0.50, seed=1), _table("b", 0.52, seed=2)
    c1, c2 = compare_setups(a, b, seed=3), compare_setups(a, b, seed=3)
    ends = [(d.low, d.high) for d in c1.differences]
    assert np.array_equal(ends, [(d.low, d.high) for d in c2.differences], equal_nan=True)
    # No peaks in these tables: those rows say so instead of inventing a number.
    assert c1.difference("body_hz", 30.0).verdict == "not evaluated"
    d = c1.difference("a_v", 30.0)
    assert d.low < d.difference < d.high
    assert "bootstrap" in c1.method and c1.n_boot == 2000


def test_runs_needed_follows_the_square_law():
    assert runs_needed(2, 0.03, 0.01) == 18
    assert runs_needed(4, 0.01, 0.02) == 1
    assert runs_needed(2, 0.03, 0.0) is None


def test_no_common_speed_is_refused():
    from analysis.errors import AnalysisInputError

    with pytest.raises(AnalysisInputError, match="share no lap speed"):
        compare_setups(_table("a", 0.5, speeds=(20, 20, 20, 20)), _table("b", 0.5))


def test_segment_differences_use_runs():
    a, b = _table("a", 0.5, seed=1), _table("b", 0.8, seed=2)
    rows = segment_differences(a, b)
    assert len(rows) == 2 * 8
    assert all(r.verdict == "worse" for r in rows)
    one = segment_differences(_table("a", 0.5, speeds=(30, 40), runs=(1, 1)), b)
    assert {r.verdict for r in one} == {"too few runs"}


def test_condition_checks_name_each_difference():
    a = FieldConditions("A", (20.0, 30.0), ("straight", "curve"), 250.0, 4.0,
                       {20.0: 0.4, 30.0: 0.6})
    same = FieldConditions("B", (20.0, 30.0), ("straight", "curve"), 250.0, 4.0,
                          {20.0: 0.5, 30.0: 0.7})
    assert check_conditions(a, same) == ()
    other = FieldConditions("B", (30.0, 40.0), ("straight", "hill"), 250.0, 8.0,
                           {30.0: 2.0})
    checks = {c.kind: c.text for c in check_conditions(a, other)}
    assert set(checks) == {"speeds", "segments", "range", "road"}
    assert "only in A (A): 20 km/h" in checks["speeds"]
    assert "only in B (B): 40 km/h" in checks["speeds"]
    assert "'hill'" in checks["segments"]
    assert "3.33" in checks["road"]


def test_tuning_prediction_is_set_beside_the_measurement(study, tmp_path, capsys):
    soft, hard = study["paired"][PAIRED_SEEDS[0]]
    assert main(["tune", "field-soft", "--recording", str(soft), "--json"]) == 0
    tune = tmp_path / "tune.json"
    tune.write_text(capsys.readouterr().out)
    report = json.loads(tune.read_text())
    cands = {c["name"]: c for c in report["tables"][0]["candidates"]}
    c = _compare_json(capsys, soft, hard, "--predicted", tune, "--design", "ζ = 0.3")
    rows = {p["quantity"]: p for p in c["comparisons"][0]["predicted"]}
    assert set(rows) == {"a_w z", "k_s", "C_s", "k_t"}
    expect = cands["ζ = 0.3"]["weighted_rms"] / cands["original"]["weighted_rms"] - 1
    assert rows["a_w z"]["predicted"] == pytest.approx(expect, rel=1e-12)
    # B is the hard preset, not the ζ = 0.3 design: less damping and a softer ride were
    # predicted, a stiffer and better damped suspension and a harder ride were measured.
    assert rows["a_w z"]["predicted"] < 0 < rows["a_w z"]["measured"]
    assert rows["a_w z"]["within"] is False
    assert rows["k_s"]["predicted"] == pytest.approx(0.0, abs=1e-12)
    assert rows["k_s"]["within"] is False and rows["k_s"]["low"] > 0
    assert rows["C_s"]["predicted"] < 0 and rows["C_s"]["within"] is False
    assert main(["compare", str(soft), str(hard), "--predicted", str(tune), "--design",
                 "no such design"]) == 2
    assert "not in" in capsys.readouterr().err
