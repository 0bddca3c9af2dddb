"""Paired-port listing on each system: the Bluetooth port first, one line when there is none."""

from __future__ import annotations

import pytest

from tuktuk_tui.device.link import rank_ports
from tuktuk_tui.device.paired_ports import pairing_hint

MAC_ROWS = [
    ("/dev/cu.usbserial-1410", "FT232R", "USB VID:PID=0403:6001", 0x0403),
    ("/dev/cu.HC-05", "n/a", "n/a", None),
    ("/dev/tty.HC-05", "n/a", "n/a", None),
    ("/dev/cu.Bluetooth-Incoming-Port", "n/a", "n/a", None),
]
WINDOWS_ROWS = [
    ("COM3", "USB Serial Device (COM3)", "USB VID:PID=2341:0043", 0x2341),
    ("COM7", "Standard Serial over Bluetooth link (COM7)",
     "BTHENUM\\{00001101-0000-1000-8000-00805F9B34FB}_LOCALMFG&0000\\7&1234&0&000000000000_00000000",
     None),
    ("COM6", "Standard Serial over Bluetooth link (COM6)",
     "BTHENUM\\{00001101-0000-1000-8000-00805F9B34FB}_LOCALMFG&0002\\7&1234&0&98D331F51234_C00000000",
     None),
]


def test_macos_lists_the_cu_node_of_the_paired_module_first():
    ports = rank_ports(MAC_ROWS)
    assert ports[0].device == "/dev/cu.HC-05"
    assert "/dev/tty.HC-05" not in [p.device for p in ports]
    assert pairing_hint(ports, "darwin") is None


def test_windows_lists_the_outgoing_bthenum_port_first():
    ports = rank_ports(WINDOWS_ROWS)
    assert [p.device for p in ports[:2]] == ["COM6", "COM7"]
    assert "incoming" in ports[1].description and "incoming" not in ports[0].description
    assert pairing_hint(ports, "win32") is None


@pytest.mark.parametrize("platform, words", [
    ("darwin", "System Settings > Bluetooth"),
    ("win32", "'Outgoing' COM port"),
    ("linux", "tuktuk pair"),
    ("freebsd14", "system's Bluetooth settings"),
])
def test_no_paired_port_is_one_line_saying_what_to_do(platform, words):
    usb_only = rank_ports([("/dev/ttyUSB0", "CP2102", "USB VID:PID=10C4:EA60", 0x10C4)])
    hint = pairing_hint(usb_only, platform)
    assert words in hint and "\n" not in hint
    # the OS pairs elsewhere (it asks the PIN); on Linux 'tuktuk pair' asks it
    assert ("PIN 1234" in hint) == (platform != "linux")
