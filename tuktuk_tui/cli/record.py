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
    parser.add_argument("--resume", action="store_true",
                        help="continue the newest interrupted recording under --root (same "
                             "folder; the new connection joins as a gap)")
    parser.add_argument("--json", action="store_true", help="final summary as JSON on stdout")


def _status(stats, elapsed: float, name: str) -> str:
    """The one status line from an :class:`~tuktuk_tui.acquire.events.AcquisitionStats`."""
    return (f"● REC {name}  {elapsed:6.1f} s  {stats.frames:>8} frames  "
            f"{stats.frames_per_s:5.0f}/s  lost {stats.lost_frames}  "
            f"crc {stats.crc_errors}  gaps {stats.gaps}  {stats.state}")


def _discard_empty(folder: Path, root: Path | None) -> None:
    """Remove a session folder that recorded nothing (and ``root`` if made for it)."""
    from tuktuk_tui.recording.folder import RAW

    if (folder / RAW).is_file() and (folder / RAW).stat().st_size:
        return  # bytes arrived after all: keep them
    for child in folder.iterdir():
        child.unlink()
    folder.rmdir()
    if root is not None and not any(root.iterdir()):
        root.rmdir()


def _check(args: argparse.Namespace) -> None:
    """Refuse impossible options in one line each (NaN and inf pass a plain "<= 0" test)."""
    import math

    from tuktuk_tui.errors import InputError

    if args.duration is not None and not (math.isfinite(args.duration) and args.duration > 0):
        raise InputError("--duration must be positive (seconds); leave it out to record until "
                         "Ctrl-C")
    for option, value in (("--silence", args.silence), ("--open-timeout", args.open_timeout)):
        if not (math.isfinite(value) and value > 0):
            raise InputError(f"{option} {value}: give a positive number of seconds")
    if args.baud <= 0:
        raise InputError(f"--baud {args.baud}: give the port's baud rate (115200 for tuktuk)")


def run(args: argparse.Namespace) -> int:
    """Record until the duration, Ctrl-C or SIGTERM.

    The signal handlers are installed before anything is created and restored at the end:
    a Ctrl-C at any moment after that only sets the stop flag, so the session folder is
    either kept with what it recorded or removed when nothing arrived, never left empty.
    """
    import signal
    import threading

    _check(args)
    stop = threading.Event()

    def _stop(signum, frame):  # noqa: ARG001 - signal API
        stop.set()

    previous = {sig: signal.signal(sig, _stop) for sig in (signal.SIGINT, signal.SIGTERM)}
    try:
        return _record(args, stop)
    finally:
        for sig, handler in previous.items():
            signal.signal(sig, handler)


def _wait_open(events, stop, deadline: float) -> tuple[bool, str]:
    """Wait for the port to open: (opened, the last reason it did not)."""
    import queue
    import time

    from tuktuk_tui.acquire import events as ev

    last_error = ""
    while time.monotonic() < deadline and not stop.is_set():
        try:
            event = events.get(timeout=0.1)
        except queue.Empty:
            continue
        if isinstance(event, ev.LinkOpened):
            return True, last_error
        if isinstance(event, ev.OpenFailed):
            last_error = event.reason
    return False, last_error


def _record(args: argparse.Namespace, stop) -> int:
    """Open the port into a new session, then stream until the end (see :func:`run`)."""
    import queue
    import sys
    import time

    from tuktuk_tui.acquire.reader import Acquisition
    from tuktuk_tui.errors import InputError
    from tuktuk_tui.recording.session import Session

    events: queue.Queue = queue.Queue()
    acq = Acquisition(args.port, baudrate=args.baud, on_event=events.put,
                      silence_s=args.silence)
    # Record from the first byte after the port opens (a session started only once the port
    # is open loses what arrives meanwhile); a port that never opens leaves no folder behind.
    root = Path(args.root)
    root_existed = root.exists()
    session = (_resumed(root, acq) if args.resume else
               Session.create(root, args.session, vehicle=args.vehicle, port=args.port))
    opened = False
    try:
        acq.start_recording(session)
        acq.start()
        opened, last_error = _wait_open(events, stop, time.monotonic() + args.open_timeout)
    finally:
        if not opened:
            acq.stop()
            # a continued recording stays what it was: interrupted, offered again
            acq.stop_recording("interrupted" if args.resume else "failed")
            if not args.resume:
                _discard_empty(session.path, root if not root_existed else None)
    if not opened:
        if stop.is_set():
            print(f"tuktuk record: interrupted before {args.port} opened; nothing recorded",
                  file=sys.stderr)
            return 130
        raise InputError(f"{last_error or 'cannot open ' + args.port}; check the path with "
                         "'tuktuk ports' (or start 'tuktuk simulate')")
    return _stream(args, acq, events, stop, session)


def _resumed(root: Path, acq):
    """The newest interrupted recording under ``root``, opened to go on (recording/resume.py)."""
    from tuktuk_tui.errors import InputError
    from tuktuk_tui.recording.resume import resumable, resume_session

    info = resumable(root)
    if info is None:
        raise InputError(f"no interrupted recording under {root} to continue; leave out "
                         "--resume to start a new one")
    session = resume_session(info.path)
    if session.resumed_after is not None:
        acq.decoder.continue_after(*session.resumed_after, session.resume_outage_s)
    return session


def _stream(args: argparse.Namespace, acq, events, stop, session) -> int:
    """Show events and the status line until the duration, a stop or a recording failure."""
    import json
    import queue
    import sys
    import time

    from tuktuk_tui.acquire import events as ev
    from tuktuk_tui.safe_text import printable

    tty = sys.stderr.isatty()
    started = time.monotonic()
    next_status = started
    failure = ""
    messages: list[str] = []
    shown = (ev.LinkLost, ev.LinkReconnected, ev.GapRecorded, ev.RecordingFailed,
             ev.FormatDetected, ev.ConfigReceived, ev.TextReceived, ev.SensorWarned,
             ev.LostFramesCapped)
    while not stop.is_set():
        elapsed = time.monotonic() - started
        if args.duration is not None and elapsed >= args.duration:
            break
        try:
            event = events.get(timeout=0.1)
        except queue.Empty:
            event = None
        if isinstance(event, shown):
            line = printable(f"{event.label}: {event.detail}")
            messages.append(line)
            print(("\r\x1b[K" if tty else "") + line, file=sys.stderr, flush=True)
            if isinstance(event, ev.RecordingFailed):
                failure = event.detail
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
    summary = {"session": str(session.path), "frames": stats.frames,
               "lost_frames": stats.lost_frames, "crc_errors": stats.crc_errors,
               "gaps": len(acq.gaps), "reconnects": acq.reconnects, "format": stats.format,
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
