"""Link, ring buffer, text fallback and the producer thread (loop:// and real ptys)."""

from __future__ import annotations

import os
import threading
import time
import tty

import numpy as np
import pytest

from tuktuk_tui.acquire import events as ev
from tuktuk_tui.device import protocol as P
from tuktuk_tui.acquire.reader import Acquisition
from tuktuk_tui.device.decoder import SampleBlock
from tuktuk_tui.device.link import Backoff, LinkError, LinkLost, SerialLink, is_bluetooth, list_ports
from tuktuk_tui.acquire.ring import RingBuffer
from tuktuk_tui.recording.session import Session
from tuktuk_tui.device.text_decoder import AutoDecoder, TextLineDecoder

from tests.support import wait_until


@pytest.mark.parametrize("device,desc,hwid,expected", [
    ("/dev/rfcomm0", "", "n/a", True),
    ("/dev/cu.HC-05-DevB", "n/a", "n/a", True),
    ("/dev/cu.HC-05", "", "", True),
    ("COM7", "Standard Serial over Bluetooth link (COM7)", "BTHENUM\\{00001101-0000}_LOCALMFG", True),
    ("/dev/ttyUSB0", "USB2.0-Serial", "USB VID:PID=1A86:7523", False),
    ("/dev/ttyS0", "n/a", "n/a", False),
])
def test_bluetooth_marking(device, desc, hwid, expected):
    assert is_bluetooth(device, desc, hwid) is expected


def test_list_ports_returns_port_infos():
    ports = list_ports()
    assert all(p.kind in ("bluetooth", "usb", "serial") for p in ports)
    assert [p.bluetooth for p in ports] == sorted((p.bluetooth for p in ports), reverse=True)


def test_loop_read_write_and_silence():
    link = SerialLink("loop://", silence_s=0.3)
    link.open()
    link.write(b"\x01\x02")
    assert link.read() == b"\x01\x02"
    t0 = time.monotonic()
    with pytest.raises(LinkLost, match="silent"):
        while time.monotonic() - t0 < 3:
            link.read()  # each read returns after the 0.1 s timeout: no busy loop
    assert 0.3 <= time.monotonic() - t0 < 1.0
    link.close()
    link.close()


def test_open_missing_port_is_link_error(tmp_path):
    with pytest.raises(LinkError, match="cannot open"):
        SerialLink(str(tmp_path / "ttyNOPE")).open()


def test_backoff_doubles_and_resets():
    b = Backoff(0.1, 0.5)
    assert [b.next() for _ in range(5)] == [0.1, 0.2, 0.4, 0.5, 0.5]
    b.reset()
    assert b.next() == 0.1


def test_ring_buffer_keeps_last_window_thread_safe():
    ring = RingBuffer(seconds=1.0, rate_hz=100)
    stop = threading.Event()
    bad = []

    def reader():
        while not stop.is_set():
            snap = ring.snapshot()
            if len(snap) and not np.all(np.diff(snap.seq) == 1):
                bad.append(snap.seq)

    th = threading.Thread(target=reader)
    th.start()
    for k in range(300):
        n = 7
        seq = np.arange(k * n, (k + 1) * n)
        ring.append(SampleBlock(seq, seq / 100.0, np.ones((n, 3)) * seq[:, None],
                                np.zeros((n, 3)), np.zeros(n, np.uint8)))
    stop.set()
    th.join()
    assert not bad
    snap = ring.snapshot()
    assert len(snap) == 100 and snap.seq[-1] == 2099 and snap.seat[-1, 0] == 2099
    assert ring.total == 2100 and ring.latest_t() == pytest.approx(20.99)


@pytest.mark.parametrize("text,fmt,seat_z,diff_z", [
    (b"AcX = -1524 | AcY = 312 | AcZ = 16020 | Tmp = 24.71 | GyX = -310 | GyY = 125 | GyZ = -48\r\n",
     "mpu6050-labelled", 16020, None),
    (b"a/g:\t-1524\t312\t16020\t-310\t125\t-48\n", "i2cdevlib-raw", 16020, None),
    (b"AccelX:-0.58,AccelY:0.12,AccelZ:9.61, GyroX:-0.02,GyroY:0.01,GyroZ:-0.00\n",
     "adafruit-plotter", "9.61", None),
    (b"104 : -1524,312,16020\n105 : 820,-96,16210\n", "address-prefixed", 16020, 16210),
    (b"-1524,312,16020,820,-96,16210\n", "csv", 16020, 16210),
    (b"t,ax,ay,az\n-1524;312;16020\n", "csv", 16020, None),
])
def test_text_formats_detected(text, fmt, seat_z, diff_z):
    dec = TextLineDecoder(rate_hz=100)
    block = SampleBlock.concat([dec.feed((text * 3)[i : i + 5]) for i in range(0, len(text) * 3, 5)])
    assert dec.format == fmt
    assert len(block) == 3
    expect = float(seat_z) if isinstance(seat_z, str) else seat_z * P.G0 / 16384
    assert block.seat[0, 2] == pytest.approx(expect)
    if diff_z is None:
        assert np.isnan(block.diff[0, 2]) and block.flags[0] == P.FLAG_SEAT_OK
    else:
        assert block.diff[0, 2] == pytest.approx(diff_z * P.G0 / 16384)
    np.testing.assert_allclose(np.diff(block.t), 0.01)


def test_csv_time_column_units():
    dec = TextLineDecoder()
    block = dec.feed(b"1000,0,0,16384\n5000,0,0,16384\n9000,0,0,16384\n")
    np.testing.assert_allclose(block.t, [0, 0.004, 0.008])
    assert "µs" in dec.timing
    dec = TextLineDecoder()
    block = dec.feed(b"10,0.1,0.2,9.8\n14,0.1,0.2,9.8\n")
    assert dec.units == "m/s2" and "ms" in dec.timing
    np.testing.assert_allclose(block.t, [0, 0.004])


def test_auto_decoder_picks_binary_or_text():
    auto = AutoDecoder()
    data = P.encode_sample_frames(np.arange(50), np.arange(50) * 4000, np.zeros((50, 6)), 3)
    data = P.encode_config_frame(0, 0) + data
    assert len(SampleBlock.concat(auto.feed(data[i : i + 10]) for i in range(0, len(data), 10))) == 50
    assert auto.mode == "binary" and auto.format == "tuktuk-binary"
    auto = AutoDecoder()
    block = auto.feed(b"a/g:\t1\t2\t16384\t0\t0\t0\n" * 5)
    assert auto.mode == "text" and auto.format == "i2cdevlib-raw" and len(block) == 5


def test_acquisition_records_and_fills_ring_from_loop(tmp_path):
    link = SerialLink("loop://", silence_s=5)
    events = []
    acq = Acquisition("loop://", link=link, on_event=events.append, stats_every_s=0.2)
    session = Session.create(tmp_path, "loop")
    acq.start_recording(session)
    acq.start()
    assert wait_until(lambda: link.is_open, timeout=10.0)
    seq = np.arange(1000)
    data = P.encode_config_frame(0, 0) + P.encode_sample_frames(
        seq, 10_000 + seq * 4000, np.zeros((1000, 6)), 3)
    for i in range(0, len(data), 2048):  # loop:// holds 4 KB
        link.write(data[i : i + 2048])
    assert wait_until(lambda: acq.ring.total == 1000, timeout=10.0)
    assert wait_until(lambda: any(isinstance(e, ev.StatsUpdated) and e.stats.frames == 1000 for e in events),
                timeout=10.0)
    acq.stop()
    acq.stop_recording()
    kinds = [type(e).__name__ for e in events]
    assert kinds[0] == "LinkOpened" and kinds[-1] == "Stopped" and "ConfigReceived" in kinds
    # Rare events only: nowhere near one per sample.
    assert len(events) < 40
    assert len(Session.open(session.path).samples()) == 1000
    assert not acq.running


def test_reader_survives_a_pty_that_vanishes_and_returns(tmp_path):
    """A port path (symlink, like /dev/rfcomm0) whose pty is closed and recreated."""
    link_path = tmp_path / "rfcomm0"

    def new_pty():
        master, slave = os.openpty()
        tty.setraw(slave)
        if link_path.is_symlink():
            link_path.unlink()
        link_path.symlink_to(os.ttyname(slave))
        return master, slave

    master, slave = new_pty()
    events = []
    acq = Acquisition(str(link_path), on_event=events.append, silence_s=0.5,
                      backoff=Backoff(0.05, 0.2))
    session = Session.create(tmp_path, "vanish")
    acq.start_recording(session)
    acq.start()
    assert wait_until(lambda: any(isinstance(e, ev.LinkOpened) for e in events), timeout=10.0)
    counts = np.zeros((600, 6), np.int16)
    seq = np.arange(600)
    frames = P.encode_sample_frames(seq, seq * 4000, counts, 3)
    os.write(master, P.encode_config_frame(0, 0) + frames[: 200 * 24])
    assert wait_until(lambda: acq.ring.total == 200, timeout=10.0)
    os.close(master)
    os.close(slave)
    link_path.unlink()
    assert wait_until(lambda: any(isinstance(e, ev.LinkLost) for e in events), timeout=10.0)
    master, slave = new_pty()
    assert wait_until(lambda: any(isinstance(e, ev.LinkReconnected) for e in events), timeout=10.0)
    # The device kept counting while away: frames 200..399 were lost on the way.
    os.write(master, P.encode_config_frame(400, 1_600_000) + frames[400 * 24 :])
    assert wait_until(lambda: acq.ring.total == 400, timeout=10.0)
    acq.stop()
    acq.stop_recording()
    os.close(master)
    os.close(slave)
    r = Session.open(session.path)
    assert r.manifest["name"] == "vanish"  # the same session
    assert len(r.samples()) == 400
    assert len(r.gaps) == 1
    gap = r.gaps[0]
    assert gap["lost_frames"] == 200 and gap["reason"].startswith("link lost")
    assert gap["t_start"] == pytest.approx(199 * 0.004) and gap["t_end"] == pytest.approx(400 * 0.004)


from hypothesis import given, settings, strategies as st  # noqa: E402


@settings(max_examples=150, deadline=None)
@given(st.lists(st.one_of(
    st.binary(max_size=80),
    st.sampled_from([b"a/g:\t1\t2\t3\t4\t5\t6\n", b"AcX = 1 | AcY = 2 | AcZ = 3\n", b"104 : 1,2,3\n",
                     b"105 : 4,5,6\n", b"1,2,3\n", b"1.5,2,3,4\n", b"seq,t_s\n", b"\r\n", b"nan,1,2\n"]),
), max_size=30))
def test_text_and_auto_decoders_never_raise(pieces):
    text, auto = TextLineDecoder(), AutoDecoder(max_probe=200)
    for piece in pieces:
        for dec in (text, auto):
            block = dec.feed(piece)
            assert block.seat.shape == (len(block), 3) and block.diff.shape == (len(block), 3)


def test_clone_whoami_is_a_warning_not_a_refusal():
    link = SerialLink("loop://", silence_s=5)
    events = []
    acq = Acquisition("loop://", link=link, on_event=events.append)
    acq.start()
    assert wait_until(lambda: link.is_open, timeout=10.0)
    link.write(P.encode_config_frame(0, 0, whoami_diff=0x98)
               + P.encode_sample_frames([0, 1], [0, 4000], np.zeros((2, 6)), 3))
    assert wait_until(lambda: acq.ring.total == 2, timeout=10.0)
    acq.stop()
    warnings_ = [e.detail for e in events if isinstance(e, ev.SensorWarned)]
    assert warnings_ == ["differential sensor WHO_AM_I 0x98 (not 0x68: a clone or no sensor); "
                         "data kept"]


def test_rank_ports_macos_twins_and_windows_incoming():
    from tuktuk_tui.device.link import rank_ports

    ports = rank_ports([
        ("/dev/ttyS0", "n/a", "n/a", None),
        ("/dev/tty.HC-05", "", "", None),
        ("/dev/cu.HC-05", "", "", None),
        ("/dev/ttyUSB0", "USB2.0-Serial", "USB VID:PID=1A86:7523", 0x1A86),
        ("COM4", "Standard Serial over Bluetooth link (COM4)",
         "BTHENUM\\{00001101-0000-1000-8000-00805F9B34FB}_LOCALMFG&0000\\7&1&0&000000000000_00000000", None),
        ("COM5", "Standard Serial over Bluetooth link (COM5)",
         "BTHENUM\\{00001101-0000-1000-8000-00805F9B34FB}_LOCALMFG&0002\\7&1&0&98D331F5B7A1_C00000000", None),
    ])
    assert [p.device for p in ports] == ["/dev/cu.HC-05", "COM5", "COM4", "/dev/ttyUSB0", "/dev/ttyS0"]
    assert "incoming" in ports[2].description and ports[3].kind == "usb"


def test_silence_without_lost_frames_is_still_a_gap(tmp_path):
    link = SerialLink("loop://", silence_s=0.3)
    events = []
    acq = Acquisition("loop://", link=link, on_event=events.append, backoff=Backoff(0.05, 0.1))
    session = Session.create(tmp_path, "quiet")
    acq.start_recording(session)
    acq.start()
    assert wait_until(lambda: link.is_open, timeout=10.0)
    seq = np.arange(200)
    frames = P.encode_sample_frames(seq, seq * 4000, np.zeros((200, 6)), 3)
    link.write(P.encode_config_frame(0, 0) + frames[: 100 * 24])
    assert wait_until(lambda: acq.ring.total == 100, timeout=10.0)
    # silence → lost → reopen
    assert wait_until(lambda: any(isinstance(e, ev.LinkReconnected) for e in events), timeout=10.0)
    link.write(frames[100 * 24 :])  # the device only paused: no sequence gap
    assert wait_until(lambda: acq.ring.total == 200, timeout=10.0)
    acq.stop()
    acq.stop_recording()
    gaps = Session.open(session.path).gaps
    assert len(gaps) == 1 and gaps[0]["lost_frames"] == 0
    assert gaps[0]["reason"].startswith("link lost") and "silent" in gaps[0]["reason"]


def test_start_and_stop_recording_while_streaming(tmp_path):
    """Recordings toggled from another thread while the producer writes: never a write to a
    closed file, never a dead reader; each session holds a contiguous run of samples."""
    link = SerialLink("loop://", silence_s=5)
    events = []
    acq = Acquisition("loop://", link=link, on_event=events.append)
    acq.start()
    assert wait_until(lambda: link.is_open, timeout=10.0)
    stop = threading.Event()

    def device():
        k = 0
        link.write(P.encode_config_frame(0, 0))
        while not stop.is_set():
            seq = np.arange(k, k + 20)
            link.write(P.encode_sample_frames(seq, seq * 4000, np.zeros((20, 6)), 3))
            k += 20
            time.sleep(0.0005)

    th = threading.Thread(target=device)
    th.start()
    sessions = []
    try:
        for i in range(30):
            s = Session.create(tmp_path, f"toggle{i}")
            acq.start_recording(s)
            sessions.append(s)
            time.sleep(0.001 * (i % 7))
            acq.stop_recording()
    finally:
        stop.set()
        th.join()
    acq.stop()
    assert not [e for e in events if isinstance(e, (ev.ReaderFailed, ev.RecordingFailed))]
    for s in sessions:
        block = Session.open(s.path).samples()
        assert np.all(np.diff(block.seq) == 1)


def test_text_sketch_through_a_pty_is_recorded(tmp_path):
    master, slave = os.openpty()
    tty.setraw(slave)
    events = []
    acq = Acquisition(os.ttyname(slave), on_event=events.append)
    session = Session.create(tmp_path, "sketch")
    acq.start_recording(session)
    acq.start()
    try:
        assert wait_until(lambda: any(isinstance(e, ev.LinkOpened) for e in events), timeout=10.0)
        for k in range(60):
            os.write(master, f"a/g:\t{k}\t-3\t16384\t1\t2\t3\r\n".encode())
        assert wait_until(lambda: acq.ring.total == 60, timeout=10.0)
    finally:
        acq.stop()
        acq.stop_recording()
        os.close(master)
        os.close(slave)
    assert [e.detail for e in events if isinstance(e, ev.FormatDetected)] == ["i2cdevlib-raw"]
    assert acq.stats().format == "i2cdevlib-raw"
    block = Session.open(session.path).samples()
    assert len(block) == 60 and block.seat[:, 2] == pytest.approx(P.G0)
    assert np.isnan(block.diff).all()  # a one-sensor sketch
