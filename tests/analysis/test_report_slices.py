"""Laps and segments are slices of the recording weighted once per continuous stretch.

A 2-16 s segment weighted on its own differs from the same samples weighted inside the
continuous recording (start-up of the 0.4 Hz high-pass, FFT padding at the edges) by 10-50 %,
and a vertical measured per segment tilts in curves. The report projects gravity once per
recording, weights each axis once per continuous stretch (split at gaps, never across one) and
evaluates every lap and segment over its slice of the weighted signal.
"""

from __future__ import annotations


import numpy as np
import pytest

from tests.support.synth_report import synth_recording

from analysis import iso2631  # noqa: E402
from analysis.parameters import quarter_car_preset  # noqa: E402
from analysis.preprocess import project_gravity  # noqa: E402
from analysis.quarter_car import frequency_response  # noqa: E402
from analysis.report import G0, Lap, RecordingData, Segment, build_report  # noqa: E402
from analysis.road import temporal_psd  # noqa: E402
from analysis.weighting import weight  # noqa: E402

FS = 250.0
PERIOD_S = 3.0


def _multisine(n: int, rng, amplitude: float) -> np.ndarray:
    """Band-limited noise that repeats every 3 s: random-phase harmonics of 1/3 Hz, 1/3-20 Hz.

    Periodic on purpose: every 3 s window of the steady signal has exactly the same r.m.s.,
    weighted or not, so a segment that differs from the lap shows the method, not chance.
    Amplitudes fall as 1/f like a road seen by a suspension.
    """
    t = np.arange(n) / FS
    f = np.arange(1, 61) / PERIOD_S
    phase = rng.uniform(0, 2 * np.pi, f.size)
    x = (np.sin(2 * np.pi * f[:, None] * t[None, :] + phase[:, None]) / f[:, None]).sum(axis=0)
    return amplitude * x / np.sqrt(np.mean(x * x))


def _quarter_car_steady(n: int, rng, output: str, road_class: str = "C",
                        speed_kmh: float = 30.0) -> np.ndarray:
    """The quarter car's steady response to an ISO 8608 road that repeats every 3 s.

    The road holds the harmonics of 1/3 Hz up to 20 Hz with the class's PSD and random phases;
    ``output`` is the quarter car's steady-state response to it (its frequency response at each
    harmonic), so every 3 s window holds exactly one period of a stationary ride.
    """
    p = quarter_car_preset("field")
    t = np.arange(n) / FS
    f = np.arange(1, 61) / PERIOD_S
    h = frequency_response(p, f, output)
    amp = np.sqrt(2.0 * temporal_psd(f, road_class, speed_kmh) / PERIOD_S) * np.abs(h)
    phase = rng.uniform(0, 2 * np.pi, f.size) + np.angle(h)
    return (amp[:, None] * np.sin(2 * np.pi * f[:, None] * t[None, :] + phase[:, None])).sum(axis=0)


def _periodic_recording(total_s=66.0, lap=(6.0, 60.0)) -> RecordingData:
    rng = np.random.default_rng(11)
    n = int(total_s * FS)
    t = np.arange(n) / FS
    body = "body_acceleration"
    seat = np.column_stack([0.3 * _quarter_car_steady(n, rng, body),
                            0.25 * _quarter_car_steady(n, rng, body),
                            _quarter_car_steady(n, rng, body) + G0])
    diff = np.column_stack([_multisine(n, rng, 0.3), _multisine(n, rng, 0.3),
                            _quarter_car_steady(n, rng, "wheel_acceleration") + G0])
    t0, t1 = lap
    marks = np.arange(t0, t1 - 1e-9, PERIOD_S)
    segs = tuple(Segment(f"s{i}", float(a), float(min(a + PERIOD_S, t1))) for i, a in enumerate(marks))
    return RecordingData.from_arrays(t, seat, diff, fs=FS, seq=np.arange(n),
                                     laps=(Lap(1, 30.0, 1, 700.0, t0, t1, segs),),
                                     name="periodic", range_g=4.0)


def test_every_3s_segment_of_a_stationary_ride_matches_the_lap():
    data = _periodic_recording()
    rep = build_report(data, generated_at="2026-01-01T00:00:00Z")
    lap = next(r for r in rep.comfort.rows if r.scope == "lap")
    segs = [r for r in rep.comfort.rows if r.scope == "segment"]
    assert len(segs) == 18
    for axis in "xyz":
        ref = lap.axis(axis).a_w.value
        rel = np.array([s.axis(axis).a_w.value / ref - 1 for s in segs])
        # Weighted on its own, a 3 s segment read 22 % high on y here (the old report).
        assert np.max(np.abs(rel)) < 0.01, (axis, np.round(100 * rel, 2))
    # The repeated-run flags compare such numbers: nothing differs.
    assert all(s.axis("z").mtvv.value == pytest.approx(lap.axis("z").mtvv.value, rel=0.05)
               for s in segs)


@pytest.fixture(scope="module")
def synth():
    data = synth_recording(lap_s=30.0)
    return data, build_report(data, generated_at="2026-01-01T00:00:00Z")


def test_segment_numbers_are_the_slice_of_the_whole_weighted_recording(synth):
    data, rep = synth
    seat = project_gravity(data.seat).acceleration  # once, for the whole recording
    checked = 0
    for row in rep.comfort.rows:
        if row.scope not in ("lap", "segment"):
            continue
        sl = data.index_range(row.trace.t_start, row.trace.t_end + 0.5 / FS)
        assert sl.stop - sl.start == row.trace.n_samples
        for i, axis in enumerate("xyz"):
            aw = weight(seat[:, i], FS, "Wk" if axis == "z" else "Wd")
            run = iso2631.running_rms(aw, FS)  # tau = 1 s over the whole stretch
            got = row.axis(axis)
            s = aw[sl]
            a_w = np.sqrt(np.mean(s * s))
            np.testing.assert_allclose(got.a_w.value, a_w, rtol=1e-9)
            np.testing.assert_allclose(got.vdv.value, (np.sum(s ** 4) / FS) ** 0.25, rtol=1e-9)
            np.testing.assert_allclose(got.peak.value, np.max(np.abs(s)), rtol=1e-9)
            np.testing.assert_allclose(got.crest_factor.value, np.max(np.abs(s)) / a_w, rtol=1e-9)
            # MTVV: the maximum of the whole stretch's running r.m.s. over the slice's times,
            # including the slice's first second (it integrates the second before it).
            np.testing.assert_allclose(got.mtvv.value, np.max(run[sl]), rtol=1e-9)
            assert "sliced to" in got.a_w.note and "continuous stretch" in got.a_w.note
        checked += 1
    assert checked == 6 + 12
    assert "once per continuous stretch" in rep.comfort.method


def test_mtvv_of_a_segment_sees_a_shock_at_its_start():
    """A shock in a segment's first 0.1 s: MTVV from the running r.m.s. of the whole stretch."""
    data = _periodic_recording()
    seat = np.array(data.seat)
    i_shock = int(21.05 * FS)  # just inside the segment that starts at 21 s
    seat[i_shock:i_shock + 25, 2] += 12.0 * np.hanning(25)
    shocked = RecordingData.from_arrays(data.t, seat, data.diff, fs=FS, seq=data.seq,
                                        laps=data.laps, name="shock", range_g=4.0)
    rep = build_report(shocked, generated_at="2026-01-01T00:00:00Z")
    seg = next(r for r in rep.comfort.rows if r.scope == "segment" and r.trace.t_start == 21.0)
    aw = weight(project_gravity(seat).acceleration[:, 2], FS, "Wk")
    run = iso2631.running_rms(aw, FS)
    sl = shocked.index_range(21.0, 24.0)
    assert np.max(run[sl]) > 1.5 * np.median(run[sl])  # the shock dominates the segment
    np.testing.assert_allclose(seg.axis("z").mtvv.value, np.max(run[sl]), rtol=1e-9)


def test_weighting_does_not_cross_a_gap():
    """Loud before a 2 s gap, quiet after: the quiet stretch is weighted on its own."""
    rng = np.random.default_rng(3)
    n1, n_lost, n2 = int(30 * FS), int(2 * FS), int(30 * FS)
    seq = np.r_[np.arange(n1), np.arange(n1 + n_lost, n1 + n_lost + n2)]
    t = seq / FS
    n = n1 + n2
    z = np.r_[_multisine(n1, rng, 2.0), _multisine(n2, rng, 0.2)]
    seat = np.column_stack([0.05 * rng.normal(size=n), 0.05 * rng.normal(size=n), z + G0])
    t_after = float(t[n1])
    lap = Lap(1, 20.0, 1, None, float(t[0]), float(t[-1]) + 1 / FS,
              (Segment("before", float(t[0]), t_after),
               Segment("after", t_after, t_after + 4.0),
               Segment("rest", t_after + 4.0, float(t[-1]) + 1 / FS)))
    data = RecordingData.from_arrays(t, seat, None, fs=FS, seq=seq, laps=(lap,), name="gap")
    rep = build_report(data, generated_at="2026-01-01T00:00:00Z")
    after = next(r for r in rep.comfort.rows if r.segment == "after")
    dyn = project_gravity(seat).acceleration[:, 2]
    alone = weight(dyn[n1:], FS, "Wk")  # the stretch after the gap, weighted by itself
    k = int(4 * FS)
    np.testing.assert_allclose(after.axis("z").a_w.value, np.sqrt(np.mean(alone[:k] ** 2)),
                               rtol=1e-9)
    np.testing.assert_allclose(after.axis("z").mtvv.value,
                               np.max(iso2631.running_rms(alone, FS)[FS.__int__() - 1:k]),
                               rtol=1e-9)
    joined = weight(dyn, FS, "Wk")  # what filtering across the gap would give
    assert np.sqrt(np.mean(joined[n1:n1 + k] ** 2)) != pytest.approx(after.axis("z").a_w.value,
                                                                      rel=1e-3)
    assert "2 continuous stretches" in rep.comfort.method
    note = after.axis("z").a_w.note
    assert f"{t_after:.1f}–" in note and "sliced to" in note
