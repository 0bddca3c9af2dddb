"""The acquisition commands: simulate --out, record, ports, export (exit codes, one-line errors)."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from tuktuk_tui.cli import main
from tuktuk_tui.device.decoder import decode_bytes
from tuktuk_tui.recording.session import Session

from tests.support import wait_until

DEMO = Path(__file__).resolve().parents[2] / "recordings" / "demo-paper-plan"


def _one_line_error(capsys, code):
    assert code == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "error" in err[0], err
    return err[0]


def test_simulate_out_writes_the_stream_as_fast_as_possible(tmp_path, capsys):
    out = tmp_path / "stream.bin"
    code = main(["simulate", "--out", str(out), "--duration", "20", "--speed", "20",
                 "--dropout", "1@5", "--json", "--seed", "4"])
    assert code == 0
    summary = json.loads(capsys.readouterr().err.strip())
    block, dec = decode_bytes(out.read_bytes())
    assert len(block) == summary["sent"] == 5000 - 250
    assert dec.stats.lost_frames == summary["dropped_dropout"] == 250
    assert dec.stats.config_frames == 10 and dec.config.range_g == 4


def test_simulate_corrupt_out(tmp_path, capsys):
    out = tmp_path / "bad.bin"
    assert main(["simulate", "--out", str(out), "--duration", "10", "--corrupt", "1e-3"]) == 0
    block, dec = decode_bytes(out.read_bytes())
    assert dec.stats.resyncs > 0 and 0.9 * 2500 < len(block) < 2500


@pytest.mark.parametrize("argv", [
    ["simulate", "--dropout", "soon", "--out", "x", "--duration", "1"],
    ["simulate", "--road", "Z", "--out", "x", "--duration", "1"],
    ["simulate", "--out", "x"],
    ["simulate", "--corrupt", "0.9", "--out", "x", "--duration", "1"],
    ["simulate", "--speed", "nan", "--out", "x", "--duration", "1"],
    ["simulate", "--out", "x", "--duration", "inf"],
    ["simulate", "--out", "x", "--duration", "nan"],
    ["simulate", "--start-seq", "70000", "--out", "x", "--duration", "1"],
    ["simulate", "--start-micros", "-5", "--out", "x", "--duration", "1"],
    ["simulate", "--link", "no/such/folder/tty", "--duration", "1"],
    ["simulate", "--firmware", "--speed", "nan", "--duration", "1"],
])
def test_simulate_bad_input_is_one_line(argv, capsys, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    _one_line_error(capsys, main(argv))


def test_record_missing_port_is_one_line(tmp_path, capsys):
    code = main(["record", "--port", str(tmp_path / "ttyNOPE"), "--open-timeout", "0.5",
                 "--root", str(tmp_path / "rec")])
    line = _one_line_error(capsys, code)
    assert "ttyNOPE" in line and "tuktuk ports" in line
    assert not (tmp_path / "rec").exists()  # no empty session folder left behind


def test_record_from_simulate_headless(tmp_path):
    link = tmp_path / "ttyV"
    sim = subprocess.Popen([sys.executable, "-m", "tuktuk_tui", "simulate", "--link", str(link),
                            "--duration", "4"], stdout=subprocess.PIPE,
                           stderr=subprocess.DEVNULL, text=True)
    assert sim.stdout.readline().strip() == str(link)
    rec = subprocess.run([sys.executable, "-m", "tuktuk_tui", "record", "--port", str(link),
                          "--duration", "2", "--root", str(tmp_path / "rec"), "--session",
                          "cli", "--json"], capture_output=True, text=True, timeout=60)
    sim.communicate(timeout=30)
    assert rec.returncode == 0, rec.stderr
    summary = json.loads(rec.stdout)
    assert summary["frames"] > 300 and summary["format"] == "tuktuk-binary"
    s = Session.open(summary["session"])
    assert s.manifest["status"] == "closed" and s.manifest["device"]["range_g"] == 4
    assert len(s.samples()) == summary["frames"]
    assert "● REC" in rec.stderr  # the live status line


def test_ports_json(capsys):
    assert main(["ports", "--json"]) == 0
    ports = json.loads(capsys.readouterr().out)
    assert isinstance(ports, list)
    for p in ports:
        assert set(p) == {"device", "description", "hwid", "kind", "bluetooth"}


def test_export_demo_lap_and_segment(tmp_path, capsys):
    out = tmp_path / "lap5-right.csv"
    assert main(["export", str(DEMO), "--lap", "5", "--segment", "right curve", "--out",
                 str(out), "--json"]) == 0
    result = json.loads(capsys.readouterr().out)
    rows = out.read_text().splitlines()
    assert result["rows"] == len(rows) - 1 > 100
    table = np.loadtxt(rows[1:], delimiter=",", usecols=range(9))
    s = Session.open(DEMO)
    (name, t0, t1), = [r for r in s.segment_ranges(5) if r[0] == "right curve"]
    assert table[0, 1] >= t0 and table[-1, 1] < t1
    assert rows[1].endswith(",5,right curve")
    assert main(["export", str(DEMO), "--list"]) == 0
    listing = capsys.readouterr().out
    assert "lap 6: 40 km/h run 2" in listing and "uphill turn 3" in listing
    # The listing's times are on analyze's base: seconds from the first sample.
    assert listing.startswith("times: seconds from the first sample (device clock 1.873 s")
    assert "lap 2: 20 km/h run 2, 129.00–255.00 s" in listing


def test_export_errors_are_one_line(tmp_path, capsys):
    _one_line_error(capsys, main(["export", str(tmp_path / "none")]))
    _one_line_error(capsys, main(["export", str(DEMO), "--segment", "moon", "--out",
                                  str(tmp_path / "x.csv")]))
    _one_line_error(capsys, main(["export", str(DEMO), "--lap", "99", "--out",
                                  str(tmp_path / "x.csv")]))


def test_record_keeps_every_frame_from_the_moment_the_port_opens(tmp_path):
    """The session exists before the port opens: nothing decoded is missing from the folder."""
    import os
    import threading
    import tty

    from tuktuk_tui.device import protocol as P

    master, slave = os.openpty()
    tty.setraw(slave)
    link = tmp_path / "ttyFAST"
    link.symlink_to(os.ttyname(slave))
    stop = threading.Event()

    def device():  # 2000 frames/s in small bursts, config first and every 500 frames
        k = 0
        while not stop.is_set():
            seq = np.arange(k, k + 4)
            chunk = P.encode_sample_frames(seq, seq * 500, np.zeros((4, 6)), 3)
            if k % 500 == 0:
                chunk = P.encode_config_frame(k, k * 500, rate_hz=2000) + chunk
            try:
                os.write(master, chunk)
            except OSError:
                return
            k += 4
            stop.wait(0.002)

    writer = threading.Thread(target=device, daemon=True)
    writer.start()
    try:
        rec = subprocess.run([sys.executable, "-m", "tuktuk_tui", "record", "--port", str(link),
                              "--duration", "1.5", "--root", str(tmp_path / "rec"),
                              "--session", "fast", "--json"],
                             capture_output=True, text=True, timeout=60)
    finally:
        stop.set()
        writer.join(5)
        os.close(master)
        os.close(slave)
    assert rec.returncode == 0, rec.stderr
    summary = json.loads(rec.stdout)
    s = Session.open(summary["session"])
    assert summary["frames"] > 1000
    assert len(s.samples()) == s.manifest["frames"] == summary["frames"]
    assert len(s.redecode()) == summary["frames"]  # raw.bin holds them all too


@pytest.mark.parametrize("extra", [
    ["--silence", "0"], ["--silence", "-1"], ["--open-timeout", "0"], ["--baud", "0"],
    ["--duration", "nan"],
])
def test_record_bad_numbers_are_one_line_and_leave_no_folder(extra, tmp_path, capsys):
    code = main(["record", "--port", "loop://", "--root", str(tmp_path / "rec"), *extra])
    line = _one_line_error(capsys, code)
    assert extra[0] in line
    assert not (tmp_path / "rec").exists()


def test_simulate_never_overwrites_a_file_at_the_link_path(tmp_path, capsys):
    precious = tmp_path / "notes.txt"
    precious.write_text("field notes\n")
    line = _one_line_error(capsys, main(["simulate", "--link", str(precious), "--duration", "1"]))
    assert "not a symlink" in line
    assert precious.read_text() == "field notes\n" and not precious.is_symlink()


def test_ctrl_c_while_waiting_for_the_port_leaves_no_folder(tmp_path):
    import signal

    root = tmp_path / "rec"
    rec = subprocess.Popen([sys.executable, "-m", "tuktuk_tui", "record", "--port",
                            str(tmp_path / "ttyLATER"), "--open-timeout", "60", "--root",
                            str(root)], stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    # The handlers are installed before the folder is made: once it exists, Ctrl-C is handled.
    assert wait_until(lambda: any(root.glob("*/manifest.json")), timeout=60.0), \
        "the session folder should exist while waiting"
    rec.send_signal(signal.SIGINT)
    out, err = rec.communicate(timeout=30)
    assert rec.returncode == 130
    assert len(err.strip().splitlines()) == 1 and "interrupted" in err, err
    assert not root.exists()  # nothing recorded, nothing left behind
