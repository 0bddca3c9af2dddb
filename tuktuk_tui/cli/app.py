"""Start the field-test app (the default when ``tuktuk`` runs without a command).

``tuktuk`` opens the connect screen; ``tuktuk --virtual`` connects straight to the virtual
tuk-tuk; ``tuktuk --port /dev/rfcomm0`` to a paired HC-05; ``tuktuk --open RECORDING`` opens the
reports of a recording; ``tuktuk --resume`` continues the newest interrupted recording.
"""

from __future__ import annotations

import argparse
from pathlib import Path

from tuktuk_tui.errors import InputError

__all__ = ["add_arguments", "run", "options_from_args"]


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """The app's options on the top-level ``tuktuk`` parser."""
    group = parser.add_argument_group("field-test app")
    group.add_argument("--port", metavar="PORT",
                       help="connect to PORT at start (/dev/rfcomm0, COM5, socket://host:port)")
    group.add_argument("--baud", type=int, default=115200, help="baud rate (default 115200)")
    group.add_argument("--virtual", action="store_true",
                       help="start the virtual tuk-tuk (tuktuk simulate on a pty) and connect")
    group.add_argument("--open", metavar="RECORDING", type=Path, dest="open_recording",
                       help="open the reports of a recording folder")
    group.add_argument("--recordings", metavar="DIR", type=Path, default=Path("recordings"),
                       help="where sessions are recorded and listed (default ./recordings)")
    group.add_argument("--theme", choices=("dark", "sun"), default="dark",
                       help="colour theme; 'sun' is high contrast for sunlight (F2 toggles)")
    group.add_argument("--plan", metavar="PLAN",
                       help="test plan, e.g. '20 30 40 x2 700m' (default: the paper's matrix)")
    group.add_argument("--route", metavar="SEGMENTS",
                       help="route segments in order, comma-separated (default: campus loop)")
    group.add_argument("--refresh", type=float, default=5.0, metavar="HZ",
                       help="live redraw rate, 4-10 Hz (default 5)")
    group.add_argument("--vehicle", default="tuktuk", help="vehicle name in session folders")
    group.add_argument("--resume", action="store_true",
                       help="continue the newest interrupted recording (same folder, plan and "
                            "route; the new connection joins as a gap)")


def options_from_args(args: argparse.Namespace):
    """Validate the options into :class:`tuktuk_tui.ui.app.AppOptions` (InputError when bad)."""
    from tuktuk_tui.ui.app import AppOptions
    from tuktuk_tui.fieldtest.route import RouteTemplate
    from tuktuk_tui.fieldtest.plan import TestPlan

    if not 4.0 <= args.refresh <= 10.0:
        raise InputError(f"--refresh must be 4..10 Hz, got {args.refresh:g}")
    if args.baud <= 0:
        raise InputError(f"--baud must be positive, got {args.baud}")
    if args.open_recording is not None and not args.open_recording.is_dir():
        raise InputError(f"no recording folder at {args.open_recording}; "
                         "list them with 'tuktuk' then o, or pass --recordings DIR")
    if args.virtual and args.port:
        raise InputError("choose --virtual or --port, not both")
    return AppOptions(
        port=args.port, baud=args.baud, virtual=args.virtual,
        open_recording=args.open_recording, recordings_dir=args.recordings, theme=args.theme,
        refresh_hz=args.refresh, vehicle=args.vehicle, resume=args.resume,
        plan=TestPlan.parse(args.plan) if args.plan else TestPlan.default(),
        route=RouteTemplate.parse(args.route) if args.route else RouteTemplate.campus_loop(),
    )


def run(args: argparse.Namespace) -> int:
    """Start the app; return 0 when it was quit normally."""
    options = options_from_args(args)
    from tuktuk_tui.ui.app import TuktukApp

    app = TuktukApp(options)
    try:
        app.run()
    finally:
        simulator = getattr(app, "simulator", None)
        if simulator is not None:
            simulator.stop()
    return 0 if app.return_code in (None, 0) else int(app.return_code)
