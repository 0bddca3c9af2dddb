"""The ``bt://MAC`` link: the virtual tuk-tuk's stream through BlueZ's serial profile (fd passing).

BlueZ is python-dbusmock on a private bus (conftest.py); its ConnectProfile bridges the
socket it hands over to the pty of a real ``tuktuk simulate``. Python here has no
``AF_BLUETOOTH`` (built without the BlueZ headers), so this is the profile path; the
RFCOMM-socket path needs a real adapter and module.
"""

from __future__ import annotations

import os
import socket
import subprocess
import sys

import pytest

from tuktuk_tui.acquire.reader import Acquisition
from tuktuk_tui.cli import main
from tuktuk_tui.device.decoder import FrameDecoder
from tuktuk_tui.device.link import Backoff, LinkError, SerialLink
from tuktuk_tui.acquire import events as ev
from tests.support import wait_until

HC05 = "98:D3:31:F5:12:34"
URL = f"bt://{HC05}"

pytestmark = pytest.mark.skipif(hasattr(socket, "AF_BLUETOOTH"),
                                reason="this Python opens bt:// with its own RFCOMM socket")


@pytest.fixture
def simulator(tmp_path):
    """``tuktuk simulate`` on a pty behind a stable symlink (like /dev/rfcomm0)."""
    procs = []

    def start(*args):
        link = tmp_path / "ttyHC05"
        proc = subprocess.Popen(
            [sys.executable, "-m", "tuktuk_tui", "simulate", "--link", str(link), *args],
            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
            env=dict(os.environ, PYTHONUNBUFFERED="1"))
        procs.append(proc)
        assert proc.stdout.readline().strip() == str(link)
        return proc, link

    yield start
    for proc in procs:
        proc.kill()
        proc.wait(5)


def test_bt_link_streams_frames_through_the_serial_profile(bluez, simulator):
    _, link = simulator("--duration", "20", "--seed", "4")
    bluez.add_hc05()
    bluez.SetSerialPeer(HC05, str(link))
    assert main(["pair", "--scan", "0.3", "--no-connect"]) == 0
    serial_link = SerialLink(URL)
    serial_link.open()
    decoder = FrameDecoder()
    samples = []
    try:
        wait_until(lambda: samples.append(len(decoder.feed(serial_link.read()))) or
                   sum(samples) >= 500 and decoder.config is not None, timeout=30.0,
                   what="500 samples and the config frame over bt://")
    finally:
        serial_link.close()
    assert decoder.stats.crc_errors == 0
    assert decoder.config.rate_hz == 250
    assert bluez.device()["Connected"]


def test_pair_opens_the_profile_and_counts_bytes(bluez, simulator, capsys):
    _, link = simulator("--duration", "20")
    bluez.add_hc05()
    bluez.SetSerialPeer(HC05, str(link))
    assert main(["pair", "--scan", "0.3", "--address", HC05]) == 0
    out = capsys.readouterr().out
    line = next(ln for ln in out.splitlines() if ln.startswith("serial profile open"))
    # 250 frames/s of 24 bytes: about 6000 bytes in the second counted
    assert int(line.split()[3]) > 1000, line


def test_acquisition_reconnects_along_the_same_path_after_a_link_loss(bluez, simulator):
    proc, link = simulator("--duration", "8", "--seed", "3", "--link-loss", "1.5@2.5")
    bluez.add_hc05()
    bluez.SetSerialPeer(HC05, str(link))
    assert main(["pair", "--scan", "0.3", "--no-connect"]) == 0
    events = []
    acq = Acquisition(URL, on_event=events.append, backoff=Backoff(0.05, 0.2))
    acq.start()
    try:
        wait_until(lambda: any(isinstance(e, ev.LinkReconnected) for e in events), timeout=40.0,
                   what="the reconnect", shows=lambda: str([type(e).__name__ for e in events]))
        total = acq.ring.total
        wait_until(lambda: acq.ring.total > total + 200, timeout=20.0, what="streaming again")
    finally:
        acq.stop()
    assert any(isinstance(e, ev.LinkLost) for e in events)


def test_unpaired_unknown_module_is_a_link_error_with_the_fallback(bluez):
    fallback = r"not among the devices.*rfcomm bind 0 98:D3:31:F5:12:34 1"
    with pytest.raises(LinkError, match=fallback):
        SerialLink(URL).open()
