"""The virtual tuk-tuk: sensor model, firmware framing, faults, demo recording."""

from __future__ import annotations

import lzma
from pathlib import Path

import numpy as np
import pytest
from scipy.signal import welch

from tuktuk_tui.device import protocol as P
from tuktuk_tui.device.decoder import decode_bytes
from tuktuk_tui.errors import InputError
from tuktuk_tui.recording.session import Session
from tuktuk_tui.sim.virtual import (DEMO_PLAN, FirmwareStream, VirtualTukTuk, campus_route,
                                make_demo, parse_faults, raw_counts)

DEMO = Path(__file__).resolve().parents[2] / "recordings" / "demo-paper-plan"


def test_counts_shape_gravity_and_noise():
    tuk = VirtualTukTuk(0.0, seed=3)  # standing: gravity, bias and noise only
    counts, flags = tuk.counts(5000)
    assert counts.dtype == np.int16 and counts.shape == (5000, 6)
    assert np.all(flags == P.FLAG_SEAT_OK | P.FLAG_DIFF_OK)
    lsb = 8192  # ±4 g, the firmware's default
    z = counts[:, 2] / lsb
    assert abs(z.mean() - 1.0) < 0.03  # bias within a third of the 80 mg tolerance
    # MPU-6050 noise density 400 µg/√Hz over the 94 Hz DLPF bandwidth ≈ 3.9 mg r.m.s.
    assert z.std() == pytest.approx(400e-6 * np.sqrt(94), rel=0.1)


def test_spectral_peaks_are_the_measured_ones():
    # field-soft preset: undamped 1.058 Hz body, 9.428 Hz wheel (the paper's road FFT peaks).
    counts, _ = raw_counts(250 * 240, speed_kmh=30, seed=1)
    f, seat = welch(counts[:, 2].astype(float), fs=250, nperseg=8192)
    _, diff = welch(counts[:, 5].astype(float), fs=250, nperseg=8192)
    body = (f > 0.5) & (f < 3)
    wheel = (f > 5) & (f < 20)
    assert 0.85 < f[body][np.argmax(seat[body])] < 1.35
    assert 8.0 < f[wheel][np.argmax(diff[wheel])] < 11.0


def test_same_seed_same_data_and_chunking_is_seamless():
    a, _ = VirtualTukTuk(30, seed=5).counts(2000)
    tuk = VirtualTukTuk(30, seed=5)
    b = np.vstack([tuk.counts(n)[0] for n in (1, 7, 500, 1492)])
    # The quarter car carries its state across chunks: identical up to float rounding.
    assert np.abs(a.astype(int) - b.astype(int)).max() <= 1
    c, _ = VirtualTukTuk(30, seed=6).counts(2000)
    assert not np.array_equal(a, c)


def test_range_clipping_saturates_at_int16():
    tuk = VirtualTukTuk(40, road_class="H", seed=2, range_g=2)
    counts, _ = tuk.counts(250 * 20)
    assert counts[:, 5].max() == 32767 or counts[:, 5].min() == -32768


def test_route_layout():
    route = campus_route()
    names = [f.name for f in route]
    assert sum(n.startswith("left curve") for n in names) == 4
    assert sum(n.startswith("right curve") for n in names) == 1
    assert sum(n.startswith("uphill turn") for n in names) == 3
    assert route[-1].start_m + route[-1].length_m == pytest.approx(700.0)


def test_stream_is_the_firmware_format_with_configs_every_2s():
    stream = FirmwareStream(VirtualTukTuk(20, seed=1))
    data = b"".join(stream.next_bytes(n) for n in (3, 997, 1500))
    block, dec = decode_bytes(data)
    assert np.array_equal(block.seq, np.arange(2500))
    np.testing.assert_allclose(np.diff(block.t), 0.004)
    assert dec.stats.config_frames == 5 and dec.stats.text_frames == 1  # t = 0, 2, 4, 6, 8 s
    assert dec.config.range_g == 4 and dec.config.rate_hz == 250 and dec.config.firmware == "1.0.0"
    assert block.texts[0].startswith("tuktuk fw 1.0.0 rate 250 Hz range 4 g")
    assert stream.counters.sent == stream.counters.generated == 2500


def test_dropouts_are_exact_and_seq_keeps_counting():
    stream = FirmwareStream(VirtualTukTuk(20, seed=1), dropouts=parse_faults(["0.5@2", "0.2@5/3"], "d"),
                            start_seq=65000, start_us=2**32 - 3_000_000)
    data = stream.next_bytes(250 * 10)
    block, dec = decode_bytes(data)
    c = stream.counters
    # 0.5 s at 2 s, then 0.2 s at 5 and 8 s: 125 + 50 + 50 frames.
    assert c.dropped_dropout == 225 and dec.stats.lost_frames == 225
    assert len(block) == c.sent == 2500 - 225
    assert block.seq[0] == 65000 and block.seq[-1] == 65000 + 2499  # unwrapped past 65535
    assert np.all(np.diff(block.t) > 0)  # micros unwrapped past 2^32
    assert [r[2] for r in c.dropped_ranges] == ["dropout"] * 3


def test_tx_drops_are_flagged_on_the_next_frame():
    stream = FirmwareStream(VirtualTukTuk(20, seed=1))
    data = stream.next_bytes(10) + stream.next_bytes(5, tx_blocked=True) + stream.next_bytes(10)
    block, dec = decode_bytes(data)
    assert dec.stats.lost_frames == 5 and stream.counters.dropped_tx == 5
    flagged = block.seq[(block.flags & P.FLAG_TX_DROPPED) != 0]
    assert flagged.tolist() == [15]


def test_corruption_is_caught():
    stream = FirmwareStream(VirtualTukTuk(20, seed=1), corrupt=1e-3)
    clean = FirmwareStream(VirtualTukTuk(20, seed=1))
    block, dec = decode_bytes(stream.next_bytes(250 * 20))
    ref, _ = decode_bytes(clean.next_bytes(250 * 20))
    assert stream.counters.corrupted_bytes > 0
    assert dec.stats.crc_errors + dec.stats.length_errors > 0
    assert len(block) >= 0.95 * len(ref)
    np.testing.assert_array_equal(block.counts, ref.counts[block.seq])  # nothing wrong accepted


@pytest.mark.parametrize("spec", ["x", "0@1", "3/2", "-1"])
def test_bad_fault_specs(spec):
    with pytest.raises(InputError):
        parse_faults([spec], "--dropout")


def test_shipped_demo_recording():
    assert DEMO.is_dir(), "recordings/demo-paper-plan is missing: python -m tuktuk_tui.sim.demo --make-demo"
    size = sum(p.stat().st_size for p in DEMO.iterdir())
    assert size <= 5_000_000
    s = Session.open(DEMO)
    laps = s.laps
    assert [(l["speed_kmh"], l["run"]) for l in laps] == list(DEMO_PLAN)
    for lap in laps:
        expected = {20.0: 126.0, 30.0: 84.0, 40.0: 63.0}[lap["speed_kmh"]]
        assert lap["t_end"] - lap["t_start"] == pytest.approx(expected, abs=0.01)
        assert len(lap["segments"]) == 16 and lap["distance_m"] == 700.0
    block = s.samples()
    assert len(block) == s.manifest["frames"] and np.all(np.diff(block.seq) == 1)
    assert block.t[-1] - block.t[0] > 546
    assert len(s.samples(lap=laps[4]["id"], segment="right curve")) > 0
    # The samples are exactly what the raw log decodes to.
    again = s.redecode()
    np.testing.assert_allclose(again.seat, block.seat, atol=6e-6)


@pytest.mark.slow
def test_demo_regenerates_byte_for_byte(tmp_path):
    seed = Session.open(DEMO).manifest["generator"]["seed"]
    path = make_demo(tmp_path / "demo", seed=seed, compress=False)
    with lzma.open(DEMO / "raw.bin.xz") as fh:
        assert (path / "raw.bin").read_bytes() == fh.read()


def test_speed_plan_changes_speed_each_lap():
    tuk = VirtualTukTuk(5, seed=1)
    tuk.speed_plan = (20.0, 40.0)
    speeds = []
    for _ in range(200 * 10):  # 200 s in 0.1 s chunks
        tuk.counts(25)
        speeds.append(tuk.speed_kmh)
    changes = np.flatnonzero(np.diff(speeds)) + 1
    # 700 m at 20 km/h = 126 s, then 700 m at 40 km/h = 63 s (paper section III.C).
    np.testing.assert_allclose(np.array(changes) * 0.1, [126.1, 189.1], atol=0.11)
