"""Check the rig before the first lap: one go / no-go line, and what to fix for each no-go.

Listens to the port for --seconds (default 5) with the tuk-tuk at rest, engine off, and
checks per sensor WHO_AM_I (0x68 genuine; a clone is a warning), gravity (z near +1 g, z
up, tilt), the noise floor against the MPU-6050 datasheet (400 ug/sqrt(Hz) over the DLPF
bandwidth), the rate (announced vs --rate, and measured by the device's and the laptop's
clocks), and the link (frames lost, CRC errors, delivery delay spread). The port is any the
recorder takes: bt://MAC, /dev/rfcomm0, COM5, a pty of 'tuktuk simulate'.

With --session DIR the verdict is also stored in that session's manifest.json (key
rig_check). Exit code 0 for go, 1 for no-go, 2 for bad input.
"""

from __future__ import annotations

import argparse

__all__ = ["add_arguments", "run"]


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """Options of ``tuktuk check``."""
    parser.add_argument("--port", required=True, help="the rig's port or URL (see 'tuktuk ports')")
    parser.add_argument("--seconds", type=float, default=5.0, metavar="S",
                        help="seconds of samples to check (default 5)")
    parser.add_argument("--rate", type=int, default=None, metavar="HZ",
                        help="the rate the test plan expects (default 250, the firmware's)")
    parser.add_argument("--baud", type=int, default=115200, help="baud rate (default 115200)")
    parser.add_argument("--session", default=None, metavar="DIR",
                        help="store the verdict in the manifest of this recording's folder")
    parser.add_argument("--json", action="store_true", help="the full check as JSON on stdout")


def run(args: argparse.Namespace) -> int:
    """Listen, check, print; 0 go, 1 no-go."""
    import json
    import math
    from pathlib import Path

    from tuktuk_tui.device.link import LinkError
    from tuktuk_tui.device.protocol import DEFAULT_RATE_HZ
    from tuktuk_tui.device.rig_check import listen
    from tuktuk_tui.errors import InputError

    if not (math.isfinite(args.seconds) and 1.0 <= args.seconds <= 60.0):
        raise InputError("--seconds must be between 1 and 60")
    session = None
    if args.session is not None:
        from tuktuk_tui.recording.session import Session

        if not (Path(args.session) / "manifest.json").is_file():
            raise InputError(f"--session {args.session}: not a session folder (no manifest.json)")
        session = Session.open(args.session)
    try:
        check = listen(args.port, args.seconds, baud=args.baud,
                       expected_rate_hz=args.rate or DEFAULT_RATE_HZ)
    except LinkError as exc:
        raise InputError(f"{exc}; give the rig's port with --port (see 'tuktuk ports')") from exc
    if session is not None:
        session.update(rig_check=check.as_dict())
    if args.json:
        print(json.dumps(check.as_dict(), indent=1))
    else:
        print(check.verdict())
        for finding in check.problems:
            print("  " + finding.line())
        for finding in check.findings:
            if finding.level == "ok":
                print("  " + finding.line())
    return 0 if check.go else 1
