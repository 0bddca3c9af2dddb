"""List serial ports; likely HC-05/Bluetooth ports are marked and listed first.

Linux: pair with 'tuktuk pair' and use bt://MAC (or a hand-bound /dev/rfcomm*); macOS:
/dev/cu.HC-05*; Windows:
"Standard Serial over Bluetooth link" COM ports (BTHENUM). Any path or pyserial URL can be
given to 'tuktuk record --port' even when it is not listed (a pty of 'tuktuk simulate',
socket://host:port, loop://).
"""

from __future__ import annotations

import argparse

__all__ = ["add_arguments", "run"]


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """Options of ``tuktuk ports``."""
    parser.add_argument("--json", action="store_true", help="a JSON list on stdout")


def run(args: argparse.Namespace) -> int:
    """Print the ports."""
    import json

    from tuktuk_tui.device.link import list_ports
    from tuktuk_tui.safe_text import printable

    ports = list_ports()
    if args.json:
        print(json.dumps([p.as_dict() for p in ports], indent=1))
        return 0
    if not ports:
        from tuktuk_tui.device.paired_ports import pairing_hint

        print(f"{pairing_hint(ports)}; or run 'tuktuk simulate' for a virtual one")
        return 0
    width = max(len(p.device) for p in ports)
    for p in ports:
        mark = "BT " if p.bluetooth else "   "
        detail = p.description or ("" if p.hwid == "n/a" else p.hwid)
        print(printable(f"{mark}{p.device:<{width}}  {p.kind:<9}  {detail}".rstrip()))
    from tuktuk_tui.device.paired_ports import pairing_hint

    hint = pairing_hint(ports)
    if hint:
        print(hint)
    return 0
