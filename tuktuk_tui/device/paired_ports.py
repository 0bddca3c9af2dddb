"""What to do when no paired HC-05 port is listed: one line per operating system.

On macOS and Windows the system pairs the module and makes a serial port for it
(``/dev/cu.HC-05*``; a "Standard Serial over Bluetooth link" COM port whose hardware id starts
with ``BTHENUM``), which :func:`tuktuk_tui.device.link.rank_ports` lists first. On Linux the app
pairs through BlueZ itself and opens ``bt://MAC``; a port is only there when someone bound
``/dev/rfcomm0`` by hand.

Examples
--------
>>> pairing_hint([], "darwin").startswith("no paired HC-05 port: pair it in System Settings")
True
"""

from __future__ import annotations

import sys
from typing import Sequence

__all__ = ["pairing_hint"]

_HINTS = {
    "darwin": "no paired HC-05 port: pair it in System Settings > Bluetooth (PIN 1234); macOS "
              "then lists /dev/cu.HC-05 (open cu.*, not tty.*)",
    "win32": "no Bluetooth COM port: pair the HC-05 in Settings > Bluetooth & devices (PIN 1234), "
             "then open the 'Outgoing' COM port that 'More Bluetooth settings > COM Ports' shows",
    "linux": "no Bluetooth port: run 'tuktuk pair' (or p on the connect screen) and connect to "
             "bt://MAC; no rfcomm bind needed",
}


def pairing_hint(ports: Sequence, platform: str = sys.platform) -> str | None:
    """The one line to show when ``ports`` holds no Bluetooth port (``None`` when one is there)."""
    if any(getattr(p, "bluetooth", False) for p in ports):
        return None
    key = "linux" if platform.startswith("linux") else platform
    return _HINTS.get(key, "no Bluetooth port: pair the HC-05 in the system's Bluetooth "
                           "settings (PIN 1234), then rescan")
