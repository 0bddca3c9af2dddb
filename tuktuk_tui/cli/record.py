"""Record a session headless from a port (an HC-05, a pty of 'tuktuk simulate', a URL).

Writes recordings/<date>_<vehicle>_<name>/ (manifest.json, raw.bin, samples.csv) while
showing one status line. A lost link is reopened with back-off; the gap goes into the
manifest. Stops after --duration seconds, on Ctrl-C or on SIGTERM; the folder is valid at
any moment (crash-safe: a kill loses at most the last second).
"""

from __future__ import annotations

import argparse
from pathlib import Path

__all__ = ["add_arguments", "run"]


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """Options of ``tuktuk record``."""
    parser.add_argument("--port", required=True, metavar="PORT",
                        help="device path or pyserial URL (see 'tuktuk ports')")
    parser.add_argument("--duration", type=float, default=None, metavar="S",
                        help="stop after S seconds of streaming (default: until Ctrl-C)")
    parser.add_argument("--session", default="session", metavar="NAME",
                        help="session name (folder <date>_<vehicle>_<NAME>)")
    parser.add_argument("--vehicle", default="tuk-tuk", help="vehicle name for the manifest")
    parser.add_argument("--root", default="recordings", metavar="DIR",
                        help="where session folders go (default recordings/)")
    parser.add_argument("--baud", type=int, default=115200, help="baud rate (default 115200)")
    parser.add_argument("--silence", type=float, default=1.0, metavar="S",
                        help="no byte for S seconds = link lost (default 1)")
    parser.add_argument("--open-timeout", type=float, default=10.0, metavar="S",
                        help="give up when the port does not open within S s (default 10)")
    parser.add_argument("--json", action="store_true", help="final summary as JSON on stdout")


def _status(stats: dict, elapsed: float, name: str) -> str:
    return (f"● REC {name}  {elapsed:6.1f} s  {stats.get('frames', 0):>8} frames  "
            f"{stats.get('frames_per_s', 0):5.0f}/s  lost {stats.get('lost_frames', 0)}  "
            f"crc {stats.get('crc_errors', 0)}  gaps {stats.get('gaps', 0)}  "
            f"{stats.get('state', '')}")


def _discard_empty(folder: Path, root: Path | None) -> None:
    """Remove a session folder that recorded nothing (and ``root`` if made for it)."""
    from tuktuk_tui.recording.session import RAW

    if (folder / RAW).is_file() and (folder / RAW).stat().st_size:
        return  # bytes arrived after all: keep them
    for child in folder.iterdir():
        child.unlink()
    folder.rmdir()
    if root is not None and not any(root.iterdir()):
        root.rmdir()


def run(args: argparse.Namespace) -> int:
    """Record until the duration, Ctrl-C or SIGTERM."""
    import json
    import math
    import queue
    import signal
    import sys
    import threading
    import time

    from tuktuk_tui.acquire.reader import Acquisition
    from tuktuk_tui.errors import InputError
    from tuktuk_tui.recording.session import Session

    # NaN and inf pass a plain "<= 0" test.
    if args.duration is not None and not (math.isfinite(args.duration) and args.duration > 0):
        raise InputError("--duration must be positive (seconds); leave it out to record until "
                         "Ctrl-C")
    for option, value in (("--silence", args.silence), ("--open-timeout", args.open_timeout)):
        if not (math.isfinite(value) and value > 0):
            raise InputError(f"{option} {value}: give a positive number of seconds")
    if args.baud <= 0:
        raise InputError(f"--baud {args.baud}: give the port's baud rate (115200 for tuktuk)")
    events: queue.Queue = queue.Queue()
    acq = Acquisition(args.port, baudrate=args.baud, on_event=events.put,
                      silence_s=args.silence)
    # Record from the first byte after the port opens (a session started only once the port
    # is open loses what arrives meanwhile); a port that never opens leaves no folder behind.
    root = Path(args.root)
    root_existed = root.exists()
    session = Session.create(root, args.session, vehicle=args.vehicle, port=args.port)
    acq.start_recording(session)
    stop = threading.Event()

    def _stop(signum, frame):  # noqa: ARG001 - signal API
        stop.set()

    # Installed before the port opens: Ctrl-C while waiting must still clean up the folder.
    signal.signal(signal.SIGTERM, _stop)
    signal.signal(signal.SIGINT, _stop)
    deadline = time.monotonic() + args.open_timeout
    acq.start()
    opened = False
    last_error = ""
    while time.monotonic() < deadline and not stop.is_set():
        try:
            ev = events.get(timeout=0.1)
        except queue.Empty:
            continue
        if ev.kind == "opened":
            opened = True
            break
        if ev.kind == "open_failed":
            last_error = ev.detail
    if not opened:
        acq.stop()
        acq.stop_recording("failed")
        _discard_empty(session.path, root if not root_existed else None)
        if stop.is_set():
            print(f"tuktuk record: interrupted before {args.port} opened; nothing recorded",
                  file=sys.stderr)
            return 130
        raise InputError(f"{last_error or 'cannot open ' + args.port}; check the path with "
                         "'tuktuk ports' (or start 'tuktuk simulate')")
    tty = sys.stderr.isatty()
    started = time.monotonic()
    next_status = started
    failure = ""
    messages: list[str] = []
    while not stop.is_set():
        elapsed = time.monotonic() - started
        if args.duration is not None and elapsed >= args.duration:
            break
        try:
            ev = events.get(timeout=0.1)
        except queue.Empty:
            ev = None
        if ev is not None and ev.kind in ("lost", "reconnected", "gap", "disk_full",
                                          "record_error", "format", "config", "text",
                                          "sensor_warning"):
            line = f"{ev.kind}: {ev.detail}"
            messages.append(line)
            print(("\r\x1b[K" if tty else "") + line, file=sys.stderr, flush=True)
            if ev.kind in ("disk_full", "record_error"):
                failure = ev.detail
                break
        now = time.monotonic()
        if now >= next_status:
            next_status = now + (0.5 if tty else 10.0)
            line = _status(acq.stats(), elapsed, session.path.name)
            print(("\r\x1b[K" + line) if tty else line, end="" if tty else "\n",
                  file=sys.stderr, flush=True)
    acq.stop()
    stats = acq.stats()
    if acq.session is not None:
        acq.stop_recording()
    if tty:
        print(file=sys.stderr)
    summary = {"session": str(session.path), "frames": stats["frames"],
               "lost_frames": stats["lost_frames"], "crc_errors": stats["crc_errors"],
               "gaps": len(acq.gaps), "reconnects": acq.reconnects, "format": stats["format"],
               "error": failure}
    if args.json:
        print(json.dumps(summary))
    else:
        print(f"recorded {summary['frames']} frames to {session.path} "
              f"(lost {summary['lost_frames']}, gaps {summary['gaps']}, "
              f"reconnects {summary['reconnects']})")
    if failure:
        print(f"tuktuk record: error: {failure}", file=sys.stderr)
        return 1
    return 0
