"""One loading path: analyze, report, modal and tune evaluate the same prepared rows.

The recording has everything that once made the paths disagree: the seat sensor pitched 8°
(gravity leaks into x), short runs of lost frames (interpolated on the uniform grid), a 1 s
link loss recorded as a gap (cut, never weighted across) inside lap 2, and a steady curve in
lap 3 (a lateral offset that would tilt a vertical measured per lap). The numbers must be
IDENTICAL, not close: they come from one preparation and one weighting per gap-free stretch.
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

from tuktuk_tui.cli import main

G0 = 9.80665
FS = 250.0


def _damaged_tilted_session(root: Path) -> Path:
    from scipy import signal as sg

    from tuktuk_tui.device.decoder import SampleBlock
    from tuktuk_tui.recording.session import Session

    n = int(100 * FS)
    t = np.arange(n) / FS
    rng = np.random.default_rng(11)
    diff_z = sg.lfilter(*sg.iirpeak(9.5, 3, fs=FS), rng.normal(size=n)) * 3.0
    # Body bounce near 1.1 Hz, wheel hop near 9.5 Hz.
    seat_z = (0.6 * sg.lfilter(*sg.iirpeak(1.1, 2, fs=FS), rng.normal(size=n))
              + 0.05 * sg.lfilter(*sg.butter(2, 12.0, fs=FS), diff_z) + 0.05 * rng.normal(size=n))
    lateral = np.where((t >= 65.0) & (t < 95.0), 1.5, 0.0)  # a long curve in lap 3
    body = np.column_stack([0.08 * rng.normal(size=n), 0.08 * rng.normal(size=n) + lateral,
                            seat_z + G0])
    tilt = np.radians(8.0)
    rot = np.array([[np.cos(tilt), 0, -np.sin(tilt)], [0, 1, 0], [np.sin(tilt), 0, np.cos(tilt)]])
    seat = body @ rot.T
    diff = np.column_stack([0.1 * rng.normal(size=n), 0.1 * rng.normal(size=n), diff_z + G0])
    keep = np.ones(n, bool)
    for start in (12.3, 27.9, 41.0, 71.5, 88.2):  # short losses: 3-12 frames
        i = int(start * FS)
        keep[i:i + int(rng.integers(3, 13))] = False
    gap = (int(50.0 * FS), int(51.0 * FS))  # a 1 s link loss inside lap 2
    keep[gap[0]:gap[1]] = False
    seq = np.arange(n, dtype=np.int64)
    s = Session.create(root, "tilted-gaps", created="2026-01-05T10:00:00Z",
                       device={"rate_hz": 250, "range_g": 4})
    s.write_samples(SampleBlock(seq[keep], t[keep] + 2.0, seat[keep], diff[keep],
                                np.full(int(keep.sum()), 0x03, np.uint8)))
    s.add_gap(t[gap[0]] + 2.0, t[gap[1]] + 2.0, gap[1] - gap[0], "link lost")
    for lap_id, (t0, t1) in enumerate(((7.0, 37.0), (37.0, 67.0), (67.0, 97.0)), start=1):
        s.start_lap(20, lap_id, t=t0)
        s.mark_segment("first half", t0)
        s.mark_segment("second half", t0 + 15.0)
        s.end_lap(t1)
    s.close()
    return s.path


@pytest.fixture(scope="module")
def session(tmp_path_factory):
    return _damaged_tilted_session(tmp_path_factory.mktemp("one-path"))


def _json(capsys, *argv):
    code = main([*argv, "--json"])
    cap = capsys.readouterr()
    assert code == 0, cap.err
    return json.loads(cap.out)


def test_analyze_lap_and_report_give_identical_numbers_on_every_lap(session, capsys):
    from tuktuk_tui.bundle.writer import make_report

    report = make_report(session, generated_at="2026-01-01T00:00:00Z")
    rows = {r.lap_id: r for r in report.comfort.rows if r.scope == "lap"}
    table = {r["id"]: r for r in _json(capsys, "analyze", str(session))["laps"]}
    assert sorted(rows) == sorted(table) == [1, 2, 3]
    assert any("lost" in w for w in report.warnings)  # the damage is there and reported
    for lap_id, row in rows.items():
        alone = _json(capsys, "analyze", str(session), "--lap", str(lap_id))
        iso = alone["sensors"]["seat"]["iso"]
        for axis in iso["axes"]:
            got = row.axis(axis["axis"])
            pairs = ((got.a_w, "weighted_rms"), (got.mtvv, "mtvv"), (got.vdv, "vdv"),
                     (got.peak, "peak"), (got.crest_factor, "crest_factor"))
            for value, key in pairs:
                assert value.value == axis[key], (lap_id, axis["axis"], key)
            assert got.a_w.trace.n_samples == axis["n_samples"]
        assert row.a_v.value == iso["comfort"]["value"]
        z = next(a for a in iso["axes"] if a["axis"] == "z")
        assert (table[lap_id]["a_w_z"], table[lap_id]["mtvv_z"], table[lap_id]["vdv_z"],
                table[lap_id]["peak_z"]) == (z["weighted_rms"], z["mtvv"], z["vdv"], z["peak"])
        assert table[lap_id]["n_samples"] == row.trace.n_samples
    # Lap 2 holds the cut gap: two continuous stretches, weighted separately.
    lap2 = _json(capsys, "analyze", str(session), "--lap", "2")
    assert len(lap2["spectra"]["stretches"]) == 2


def test_modal_and_tune_read_the_recordings_one_preparation(session, capsys):
    from analysis.spectral_peaks import natural_frequency_peaks
    from analysis.preparation import prepare
    from tuktuk_tui.recording.loader import open_recording, report_data

    recording = open_recording(session)
    lap = recording.lap(3)
    field = recording.field_record(3)
    rows = report_data(session).evaluated
    sl = rows.index_range(lap.t_start, lap.t_end)
    # The same rows as the report's (and analyze's) evaluation: one projection per recording.
    np.testing.assert_array_equal(field.seat_z, rows.seat[sl, 2])
    np.testing.assert_array_equal(field.diff_z, rows.diff[sl, 2])
    np.testing.assert_array_equal(field.t, rows.t[sl])
    # A vertical measured on lap 3 alone would lean into the curve: not what is used.
    raw = recording.source
    inside = (raw.t >= lap.t_start) & (raw.t < lap.t_end)
    per_lap = prepare({k: v[inside] for k, v in raw.channels.items()}, t=raw.t[inside])
    assert per_lap.gravity["seat"].tilt_deg - recording.prepared.gravity["seat"].tilt_deg > 3.0
    assert not np.allclose(per_lap.channels["seat"][:, 2].std(), field.seat_z.std(), rtol=1e-4)

    modal = _json(capsys, "modal", "--measured", str(session), "--lap", "3")
    body = natural_frequency_peaks(field.seat_z, field.fs,
                                   pieces=field.pieces).sprung.frequency_hz
    wheel = natural_frequency_peaks(field.diff_z, field.fs,
                                    pieces=field.pieces).unsprung.frequency_hz
    assert modal["validation"]["measured_hz"] == [[body, body], [wheel, wheel]]
    assert f"{recording.name} lap 3" in modal["measured_source"]
    tune = _json(capsys, "tune", "--recording", str(session), "--lap", "3")
    assert tune["fs"] == field.fs
    assert f"{recording.name} lap 3" in tune["input_description"]
