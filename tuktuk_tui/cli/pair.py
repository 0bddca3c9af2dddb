"""Pair with the HC-05 through BlueZ (Linux): scan, pair with the PIN, trust, test the link.

Scans for --scan seconds (HC-05/HC-06 and tuktuk-named modules marked and listed first),
pairs with the module given by --address, or with the only HC-05 found, using the PIN
(--pin, else asked on a terminal, default 1234), marks it trusted, then opens its serial port
profile once through BlueZ (no 'rfcomm bind', no root) and counts the bytes that arrive.
Afterwards record from it with 'tuktuk record --port bt://MAC' or the app's connect screen.

macOS and Windows pair in the system settings instead; the paired module is then a serial
port (/dev/cu.HC-05*, or a COM port with a BTHENUM hardware id) listed first by 'tuktuk ports'.
"""

from __future__ import annotations

import argparse
import sys

__all__ = ["add_arguments", "run", "choose_device"]


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """Options of ``tuktuk pair``."""
    parser.add_argument("--address", metavar="MAC", default=None,
                        help="the module's address, e.g. 98:D3:31:F5:12:34 (default: the only "
                             "HC-05 found)")
    parser.add_argument("--pin", default=None,
                        help="the module's PIN (default: asked on a terminal, else 1234)")
    parser.add_argument("--scan", type=float, default=8.0, metavar="S",
                        help="seconds to scan (default 8; ends early once --address is seen)")
    parser.add_argument("--adapter", default=None, metavar="HCI",
                        help="Bluetooth adapter, e.g. hci0 (default: the first)")
    parser.add_argument("--list", action="store_true",
                        help="only scan and list the devices found")
    parser.add_argument("--no-connect", action="store_true",
                        help="pair and trust only; do not open the serial profile")


def choose_device(devices, address: str | None):
    """The device to pair: the one with ``address``, else the only HC-05; InputError otherwise."""
    from tuktuk_tui.device.bluetooth import BluetoothError

    if address:
        for device in devices:
            if device.address == address.upper():
                return device
        raise BluetoothError(f"{address} was not found in the scan: power the module (its LED "
                             "blinks fast when it can be found), bring it within a few metres, "
                             "and scan longer with --scan 20")
    modules = [d for d in devices if d.hc05]
    if len(modules) == 1:
        return modules[0]
    if not modules:
        raise BluetoothError("no HC-05 found in the scan: power the module (its LED blinks fast "
                             "when it can be found), scan longer with --scan 20, or give its "
                             "address with --address")
    raise BluetoothError("several HC-05 found (" + ", ".join(d.address for d in modules)
                         + "): give the one to pair with --address")


def _ask_pin(given: str | None) -> str:
    if given is not None:
        return given
    if sys.stdin.isatty():
        typed = input("PIN of the module [1234]: ").strip()
        return typed or "1234"
    return "1234"


async def _pair(args: argparse.Namespace) -> int:
    from tuktuk_tui.device.bluetooth import BlueZ, parse_bt_url

    address = parse_bt_url(f"bt://{args.address}")[0] if args.address else None
    bluez = await BlueZ.connect()
    try:
        await bluez.adapter(args.adapter)
        devices = await bluez.scan(args.scan, address=address)
        for device in devices:
            print(device.label())
        if args.list:
            return 0
        device = choose_device(devices, address)
        pin = _ask_pin(args.pin)
        await bluez.pair(device, pin)
        print(f"paired and trusted {device.name or '(no name)'} {device.address}")
        if not args.no_connect:
            sock = await bluez.open_serial(device)
            try:
                received = await _count_bytes(sock, 1.0)
            finally:
                sock.close()
            print(f"serial profile open: {received} bytes in 1.0 s"
                  + ("" if received else " (nothing yet: is the firmware running?)"))
        print(f"record with: tuktuk record --port {device.url}  (or enter it on the "
              "connect screen)")
        return 0
    finally:
        await bluez.close()


async def _count_bytes(sock, seconds: float) -> int:
    import asyncio

    loop = asyncio.get_running_loop()
    sock.setblocking(False)
    received = 0
    deadline = loop.time() + seconds
    while (left := deadline - loop.time()) > 0:
        try:
            data = await asyncio.wait_for(loop.sock_recv(sock, 4096), left)
        except asyncio.TimeoutError:
            break
        if not data:
            break
        received += len(data)
    return received


def run(args: argparse.Namespace) -> int:
    """Scan, pair, trust, test."""
    import asyncio
    import math

    from tuktuk_tui.errors import InputError

    if not (math.isfinite(args.scan) and 0 < args.scan <= 120):
        raise InputError("--scan must be between 0 and 120 seconds")
    if args.pin is not None and not (args.pin.isdigit() and 4 <= len(args.pin) <= 16):
        raise InputError(f"--pin {args.pin!r}: the HC-05's PIN is 4-16 digits (factory 1234)")
    return asyncio.run(_pair(args))
