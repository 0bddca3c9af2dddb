"""Set the HC-05 up once: 'tuktuk hc05 setup --port /dev/ttyUSB0'.

Wire the HC-05 to a USB-serial adapter (3.3 V logic on its RXD), power it up with KEY/EN held
high so that it blinks slowly (AT mode, always 38400 baud), then run this. It asks the
firmware version, sets the data rate to 115200 8N1 (what the tuktuk firmware sends), and
optionally the name and the PIN, in the syntax of that firmware (2.0-20100601:
AT+PSWD=1234; 3.0-20170601: AT+PSWD="1234"); each value is queried back before it is
reported as set. Power the module again without KEY afterwards: it then talks at the new rate.
"""

from __future__ import annotations

import argparse

__all__ = ["add_arguments", "run"]


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """Options of ``tuktuk hc05``."""
    actions = parser.add_subparsers(dest="action", metavar="ACTION", required=True)
    setup = actions.add_parser("setup", help="set baud, name and PIN over AT mode",
                               description=__doc__.strip(),
                               formatter_class=argparse.RawDescriptionHelpFormatter)
    setup.add_argument("--port", required=True,
                       help="the USB-serial adapter wired to the HC-05 (e.g. /dev/ttyUSB0, COM4)")
    setup.add_argument("--name", default=None, help="Bluetooth name to set, e.g. TUKTUK-1")
    setup.add_argument("--pin", default=None, help="PIN to set, 4-16 digits (factory 1234)")
    setup.add_argument("--baud", type=int, default=115200,
                       help="data-mode baud (default 115200, the tuktuk firmware's)")
    setup.add_argument("--timeout", type=float, default=1.0, metavar="S",
                       help="seconds to wait for each answer (default 1)")


def run(args: argparse.Namespace) -> int:
    """Run the setup and print what changed."""
    from tuktuk_tui.device.hc05 import setup

    report = setup(args.port, name=args.name, pin=args.pin, baud=args.baud,
                   timeout_s=args.timeout)
    for line in report.lines():
        print(line)
    if report.changed:
        print("changed: " + ", ".join(report.changed) + ". Power the module again without "
              "KEY/EN: it then pairs and streams at the new settings")
    else:
        print("nothing to change: the module is already set up")
    return 0
