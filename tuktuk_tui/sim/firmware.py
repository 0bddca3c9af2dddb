"""The real UNO firmware in the loop: simavr with two virtual MPU-6050s.

Builds ``firmware/`` if needed (``bash firmware/build.sh``), starts the harness
``firmware/build/tuktuk_sim`` on the built ``tuktuk.elf`` and feeds it raw accelerometer counts
from the virtual tuk-tuk's sensor model through a pipe. The firmware's UART0 appears on a
pseudo-terminal that the app, ``tuktuk record`` or pyserial open exactly like the HC-05's
``/dev/rfcomm0``. Used by ``tuktuk simulate --firmware``.

By default the harness serves feed row *n* to the *n*-th burst read of each sensor, so with
the firmware's sample clock the feed is consumed at the configured rate (250 Hz by default).
With ``clocks`` a sensor samples on its own oscillator instead (its rate set by SMPLRT_DIV,
off by a fraction), keeps its last sample between updates and raises DATA_RDY only for a
new one, as the real part does; ``parts`` gives a sensor the MPU-6500 register map,
``faults`` can put one to sleep (a power glitch), and ``feed_range`` makes each sensor
convert and saturate the feed at its own ACCEL_CONFIG range.

Examples
--------
>>> from tuktuk_tui.sim.firmware import FirmwareSim            # doctest: +SKIP
>>> with FirmwareSim(seconds=3.0, realtime=False) as sim:      # doctest: +SKIP
...     print(sim.pty_path)
...     sim.wait()
"""

from __future__ import annotations

import os
import re
import shutil
import signal
import subprocess
import sys
import threading
from pathlib import Path
from typing import Callable, Iterator, Sequence

import numpy as np

from tuktuk_tui.errors import InputError
from tuktuk_tui.device.protocol import G0, lsb_per_g
from tuktuk_tui.sim.firmware_log import SimLog, parse_log

__all__ = ["FIRMWARE_RANGE_G", "FIRMWARE_RATE_HZ", "SimLog", "FirmwareSim", "firmware_dir",
           "ensure_built", "fallback_counts", "feed_chunks", "parse_log", "run", "run_from_args",
           "main"]

#: The firmware's defaults (firmware/tuktuk/tuktuk_config.h TT_RATE_HZ, TT_RANGE_G).
FIRMWARE_RATE_HZ = 250
FIRMWARE_RANGE_G = 4

_TIME = r"(?:\d+(?:\.\d*)?|\.\d+)"
_FAULT_RE = re.compile(
    rf"(?:nack|oflow|glitch):0x6[89]:{_TIME}:(?:{_TIME}|inf)|stuck:{_TIME}:(?:{_TIME}|inf)"
    rf"|sleep:0x6[89]:{_TIME}"
)

_SOURCES = ("tuktuk/tuktuk.ino", "tuktuk/tuktuk_config.h", "tuktuk/tuktuk_mpu.h",
            "tuktuk/tuktuk_mpu.cpp", "protocol/tuktuk_protocol.c", "protocol/tuktuk_protocol.h",
            "sim/tuktuk_sim.c", "build.sh")


def firmware_dir() -> Path:
    """The repository's ``firmware/`` folder (the app must run from a source checkout)."""
    path = Path(__file__).resolve().parents[2] / "firmware"
    if not (path / "build.sh").is_file():
        raise InputError(
            f"firmware sources not found at {path}; run from a git checkout of tuktuk"
        )
    return path


def ensure_built(force: bool = False) -> Path:
    """Run ``firmware/build.sh`` when the harness or the .elf is missing or older than its
    sources; return the build folder.

    Raises
    ------
    InputError
        When the AVR toolchain or libsimavr-dev is missing, or the build fails.
    """
    root = firmware_dir()
    build = root / "build"
    outputs = [build / "tuktuk.elf", build / "tuktuk_sim"]
    newest_source = max((root / s).stat().st_mtime for s in _SOURCES)
    stale = force or any(
        not p.is_file() or p.stat().st_mtime < newest_source for p in outputs
    )
    if stale:
        missing = [t for t in ("avr-gcc", "avr-g++", "gcc") if shutil.which(t) is None]
        if missing or not Path("/usr/include/simavr/sim_avr.h").is_file():
            raise InputError(
                "the firmware simulator needs gcc-avr, avr-libc, arduino-core-avr and "
                "libsimavr-dev; install them with: sudo apt-get install gcc-avr avr-libc "
                "arduino-core-avr libsimavr-dev"
            )
        proc = subprocess.run(["bash", str(root / "build.sh")], capture_output=True, text=True)
        if proc.returncode != 0 or not all(p.is_file() for p in outputs):
            tail = (proc.stderr or proc.stdout).strip().splitlines()[-1:] or ["no output"]
            raise InputError(f"firmware build failed ({tail[0]}); run 'bash firmware/build.sh'")
    return build


def fallback_counts(
    n: int, start: int = 0, rate_hz: float = FIRMWARE_RATE_HZ, range_g: int = FIRMWARE_RANGE_G,
    seed: int = 1,
) -> np.ndarray:
    """A simple stand-in for the virtual tuk-tuk: (n, 6) int16 counts of rows start..start+n.

    Seat: gravity on z plus a 1.2 Hz body bounce (0.8 m/s²); differential: gravity plus an
    11 Hz wheel hop (3 m/s²) and broadband road noise; both with MPU-6050 noise (≈ 0.04 m/s²
    r.m.s.: 400 µg/√Hz over 94 Hz), quantised and clipped like the sensor. Row k is a pure
    function of (seed, k), so chunks join seamlessly.
    """
    k = np.arange(start, start + n, dtype=np.float64)
    t = k / rate_hz
    noise = np.random.default_rng([seed, start]).normal(0.0, 0.04, size=(n, 6))
    road = np.random.default_rng([seed, start, 1]).normal(0.0, 0.6, size=n)
    accel = np.zeros((n, 6))
    accel[:, 0] = 0.15 * np.sin(2 * np.pi * 0.7 * t)
    accel[:, 1] = 0.10 * np.sin(2 * np.pi * 1.9 * t + 0.4)
    accel[:, 2] = G0 + 0.8 * np.sin(2 * np.pi * 1.2 * t)
    accel[:, 3] = 0.4 * np.sin(2 * np.pi * 3.1 * t)
    accel[:, 4] = 0.3 * np.sin(2 * np.pi * 5.3 * t + 1.0)
    accel[:, 5] = G0 + 3.0 * np.sin(2 * np.pi * 11.0 * t) + road
    accel += noise
    counts = np.rint(accel * (lsb_per_g(range_g) / G0))
    return np.clip(counts, -32768, 32767).astype(np.int16)


def feed_chunks(
    rate_hz: int = FIRMWARE_RATE_HZ, range_g: int = FIRMWARE_RANGE_G, seed: int = 1,
    chunk: int = 250, speed_kmh: float = 30.0, road_class: str = "C", preset: str = "field-soft",
) -> Iterator[np.ndarray]:
    """Endless (chunk, 6) int16 blocks of the sample feed (seat xyz, differential xyz).

    The virtual tuk-tuk's sensor model (:class:`tuktuk_tui.sim.virtual.VirtualTukTuk`, the same
    quarter car, road and MPU-6050 errors that ``tuktuk simulate`` frames), one continuous
    drive; :func:`fallback_counts` only if that module cannot be imported.
    """
    try:
        from tuktuk_tui.sim.virtual import VirtualTukTuk  # noqa: PLC0415 - numpy/scipy/control
    except ImportError:
        VirtualTukTuk = None
    if VirtualTukTuk is not None:
        tuk = VirtualTukTuk(speed_kmh, road_class, seed, rate_hz, range_g, preset)
        while True:
            counts, _flags = tuk.counts(chunk)
            yield counts
    start = 0
    while True:
        yield fallback_counts(chunk, start, rate_hz, range_g, seed)
        start += chunk


def _check_options(faults: Sequence[str], clocks: dict | None, parts: dict | None) -> None:
    """Raise :class:`InputError` (one line) for a bad fault spec, sensor clock or part."""
    for spec in faults:
        if not _FAULT_RE.fullmatch(spec):
            raise InputError(
                f"bad firmware fault {spec!r}: use nack:0x69:1.0:2.0, stuck:2.5:3.0, "
                "oflow:0x68:0:1 (address, start and end in simulated seconds, end may be inf) "
                "or sleep:0x69:1.5 (address, time)"
            )
    for addr, offset in (clocks or {}).items():
        off = offset[0] if isinstance(offset, tuple) else offset
        if addr not in (0x68, 0x69) or not -0.5 < off < 0.5:
            raise InputError(f"bad sensor clock {addr:#x}:{off}: address 0x68 or 0x69, "
                             "offset a fraction within ±0.5 (0.01 = 1 % fast)")
    for addr, part in (parts or {}).items():
        if addr not in (0x68, 0x69) or part != "6500":
            raise InputError(f"bad sensor part {addr:#x}:{part}: only '6500' (the MPU-6500 "
                             "register map) at 0x68 or 0x69")


class FirmwareSim:
    """The harness as a subprocess: the firmware on a pty, fed by a thread.

    Parameters
    ----------
    elf : path, optional
        Firmware to run (default: ``firmware/build/tuktuk.elf``, built if needed).
    seconds : float, optional
        Simulated seconds to run (``None``: until :meth:`stop`).
    realtime : bool
        Pace simulated time to the wall clock (what a live app wants).
    feed : (n, 6) int16 array, optional
        Fixed sample feed; default: an endless feed from :func:`feed_chunks`.
    faults : sequence of str
        Harness fault specs: ``nack:0x69:1.0:2.0``, ``stuck:2.5:3.0``, ``oflow:0x68:0:1``,
        ``sleep:0x69:1.5`` (a power glitch: asleep at 1.5 s, still acknowledging),
        ``glitch:0x69:1.0:1.005`` (no acknowledge, state kept: noise on the cable).
    whoami : dict, optional
        WHO_AM_I per address, e.g. ``{0x69: 0x98}`` (a clone).
    clocks : dict, optional
        Sensors on their own sample clock: address -> frequency offset (``0.01`` = 1 % fast),
        or (offset, phase in ms).
    parts : dict, optional
        Register map per address: ``{0x69: "6500"}`` (MPU-6500 family, WHO_AM_I 0x70).
    feed_range : int, optional
        The feed's counts are at ±feed_range g; each sensor converts them to its own range
        and saturates. Default: passed through unchanged.
    feed_rate : float
        Feed rows per second of simulated time, for sensors on their own clock.
    pty : bool
        Expose UART0 on a pty (else only ``uart_out``).
    uart_out, log, frame_times : path, optional
        Files for every UART byte, the event log and the cycle of every frame delimiter.
    seed, speed_kmh, road_class, preset
        The virtual tuk-tuk feeding the sensors (:class:`tuktuk_tui.sim.virtual.VirtualTukTuk`).
    extra_args : sequence of str
        More harness options, e.g. ``["--poke", "0x800353:4:4193280@0.02"]``.
    """

    def __init__(
        self,
        elf: str | os.PathLike | None = None,
        *,
        seconds: float | None = None,
        realtime: bool = True,
        feed: np.ndarray | None = None,
        faults: Sequence[str] = (),
        whoami: dict[int, int] | None = None,
        pty: bool = True,
        uart_out: str | os.PathLike | None = None,
        log: str | os.PathLike | None = None,
        frame_times: str | os.PathLike | None = None,
        seed: int = 1,
        speed_kmh: float = 30.0,
        road_class: str = "C",
        preset: str = "field-soft",
        extra_args: Sequence[str] = (),
        clocks: dict[int, float | tuple[float, float]] | None = None,
        parts: dict[int, str] | None = None,
        feed_range: int | None = None,
        feed_rate: float = FIRMWARE_RATE_HZ,
    ) -> None:
        _check_options(faults, clocks, parts)  # bad input first, before any build
        build = ensure_built()
        self.elf = Path(elf) if elf is not None else build / "tuktuk.elf"
        if not self.elf.is_file():
            raise InputError(f"firmware {self.elf} not found; run 'bash firmware/build.sh'")
        self.harness = build / "tuktuk_sim"
        self._feed = feed
        self._seed = seed
        self._speed = speed_kmh
        self._road = road_class
        self._preset = preset
        args = [str(self.harness), "--feed", "-"]
        if seconds is not None:
            args += ["--seconds", f"{seconds:.6f}"]
        if realtime:
            args.append("--realtime")
        if not pty:
            args.append("--no-pty")
        # The log has a line per sensor read: never leave it on a pipe nobody drains.
        log = os.devnull if log is None else log
        for name, value in (("--uart-out", uart_out), ("--log", log),
                            ("--frame-times", frame_times)):
            if value is not None:
                args += [name, str(value)]
        for spec in faults:
            args += ["--fault", spec]
        for addr, value in (whoami or {}).items():
            args += ["--whoami", f"0x{addr:02x}:0x{value:02x}"]
        for addr, offset in (clocks or {}).items():
            off, phase = offset if isinstance(offset, tuple) else (offset, 0.0)
            args += ["--clock", f"0x{addr:02x}:{off:.9f}:{phase:.6f}"]
        for addr, part in (parts or {}).items():
            args += ["--part", f"0x{addr:02x}:{part}"]
        if feed_range is not None:
            args += ["--feed-range", str(int(feed_range))]
        if clocks:
            args += ["--feed-rate", f"{float(feed_rate):.6f}"]
        args += list(extra_args)
        args.append(str(self.elf))
        self.args = args
        self.process: subprocess.Popen | None = None
        self.pty_path: str | None = None
        self._feeder: threading.Thread | None = None
        self._stop = threading.Event()
        #: The last 4 KB the harness wrote on stderr.
        self.stderr_tail = ""
        self._stderr_thread: threading.Thread | None = None

    def start(self) -> "FirmwareSim":
        """Start the harness and the feeder; return once the pty path is known.

        Call it from a thread that lives as long as the run (the main thread, typically):
        the harness exits when the thread that started it ends (Linux PR_SET_PDEATHSIG), so
        it can never outlive its launcher.
        """
        if self._feed is None:
            # Build the model and its first second before the harness runs, so the firmware
            # never waits for the feed at boot (importing the models takes a moment).
            self._chunks = feed_chunks(seed=self._seed, speed_kmh=self._speed,
                                       road_class=self._road, preset=self._preset)
            self._first = next(self._chunks)
        self.process = subprocess.Popen(
            self.args, stdin=subprocess.PIPE, stdout=subprocess.PIPE, stderr=subprocess.PIPE,
        )
        self._feeder = threading.Thread(target=self._feed_loop, name="firmware-feed", daemon=True)
        self._feeder.start()
        assert self.process.stdout is not None
        for raw in self.process.stdout:
            line = raw.decode(errors="replace").strip()
            if line.startswith("pty "):
                self.pty_path = line[4:]
            if line.startswith("firmware "):
                break
        else:
            err = self.process.stderr.read().decode(errors="replace") if self.process.stderr else ""
            raise InputError(f"firmware simulator did not start: {err.strip()[-200:]}")
        # Keep draining stderr (rare warnings) so a long run can never block on a full pipe.
        self._stderr_thread = threading.Thread(target=self._drain_stderr, name="firmware-stderr",
                                               daemon=True)
        self._stderr_thread.start()
        return self

    def _drain_stderr(self) -> None:
        assert self.process is not None and self.process.stderr is not None
        for raw in self.process.stderr:
            self.stderr_tail = (self.stderr_tail + raw.decode(errors="replace"))[-4096:]

    def _feed_loop(self) -> None:
        assert self.process is not None and self.process.stdin is not None
        stdin = self.process.stdin
        try:
            if self._feed is not None:
                rows = np.asarray(self._feed, dtype=np.int16)
                stdin.write(_rows_text(rows))
            else:
                stdin.write(_rows_text(self._first))
                stdin.flush()
                for rows in self._chunks:
                    if self._stop.is_set():
                        break
                    stdin.write(_rows_text(rows))  # blocks while the pipe is full
                    stdin.flush()
            stdin.close()
        except (BrokenPipeError, ValueError, OSError):
            pass  # the harness ended (its time limit) or was stopped: nothing left to feed

    def wait(self, timeout: float | None = None) -> int:
        """Wait for the harness to finish (a ``seconds`` limit); return its exit status."""
        assert self.process is not None
        code = self.process.wait(timeout)
        self._stop.set()
        return code

    def stop(self) -> int:
        """Stop the harness (SIGTERM: it prints its summary and exits)."""
        self._stop.set()
        if self.process is None:
            return 0
        if self.process.poll() is None:
            self.process.terminate()
            try:
                self.process.wait(10)
            except subprocess.TimeoutExpired:
                self.process.kill()
                self.process.wait()
        return self.process.returncode

    def __enter__(self) -> "FirmwareSim":
        return self.start()

    def __exit__(self, *exc) -> None:
        self.stop()
        if self._stderr_thread is not None:
            self._stderr_thread.join(5)  # the harness has exited: its stderr is at EOF
        for stream in (self.process.stdout, self.process.stderr) if self.process else ():
            if stream:
                stream.close()


def _rows_text(rows: np.ndarray) -> bytes:
    return ("\n".join(" ".join(str(v) for v in r) for r in rows.tolist()) + "\n").encode()


def run(
    seconds: float | None = None, faults: Sequence[str] = (), seed: int = 1,
    speed_kmh: float = 30.0, road_class: str = "C", preset: str = "field-soft",
    link: str | None = None, out: str | None = None,
) -> int:
    """``tuktuk simulate --firmware``: the firmware in real time on a pty until Ctrl-C.

    The first line on stdout is the pty path (as ``tuktuk simulate`` prints it): open it like
    the HC-05, e.g. ``tuktuk record --port PATH``. ``link`` keeps a symlink to it; ``out``
    instead writes the UART bytes of ``seconds`` of simulated time to a file, as fast as
    simavr runs. Returns the exit code.
    """
    if out is not None:
        if seconds is None:
            raise InputError("--out needs --duration S (how much firmware output to write)")
        sim = FirmwareSim(seconds=seconds, realtime=False, pty=False, faults=faults, seed=seed,
                          speed_kmh=speed_kmh, road_class=road_class, preset=preset,
                          uart_out=out)
        with sim:
            code = sim.wait()
        print(f"simulate --firmware: {Path(out).stat().st_size} bytes of firmware output in "
              f"{out}", file=sys.stderr)
        return 0 if code == 0 else 1
    sim = FirmwareSim(seconds=seconds, realtime=True, faults=faults, seed=seed,
                      speed_kmh=speed_kmh, road_class=road_class, preset=preset)

    def _terminate(signum, frame):  # noqa: ARG001 - signal API
        raise KeyboardInterrupt  # unwinds into the with-block, which stops the harness

    previous = signal.signal(signal.SIGTERM, _terminate)
    try:
        return _run_pty(sim, link, speed_kmh)
    finally:
        signal.signal(signal.SIGTERM, previous)


def _run_pty(sim: "FirmwareSim", link: str | None, speed_kmh: float) -> int:
    with sim:
        assert sim.pty_path is not None
        if link:
            from tuktuk_tui.sim.virtual import point_link

            point_link(link, sim.pty_path)  # atomic: a reader never sees a missing link
        print(link or sim.pty_path, flush=True)
        print(f"simulate --firmware: {sim.elf.name} in simavr (16 MHz ATmega328P), two virtual "
              f"MPU-6050 fed by the virtual tuk-tuk at {speed_kmh:g} km/h; UART0 on "
              f"{sim.pty_path}", file=sys.stderr, flush=True)
        try:
            code = sim.wait()
        except KeyboardInterrupt:
            code = 0
        finally:
            if link and os.path.islink(link) and os.readlink(link) == sim.pty_path:
                os.unlink(link)
    return 0 if code in (0, -15) else 1


def run_from_args(args) -> int:
    """The ``--firmware`` branch of ``tuktuk simulate`` (its parsed options).

    Options that shape the stream itself (rate, range, byte faults) belong to the firmware
    here: the rate and range are compiled in (TT_RATE_HZ, TT_RANGE_G), and the faults are
    the sensor/bus faults of ``--firmware-fault``.
    """
    if getattr(args, "rate", FIRMWARE_RATE_HZ) != FIRMWARE_RATE_HZ or \
            getattr(args, "range_g", FIRMWARE_RANGE_G) != FIRMWARE_RANGE_G:
        raise InputError(
            f"with --firmware the rate and range are the firmware's ({FIRMWARE_RATE_HZ} Hz, "
            f"±{FIRMWARE_RANGE_G} g); rebuild with TT_DEFINES='-DTT_RATE_HZ=..' to change them"
        )
    for name in ("corrupt", "dropout", "link_loss", "start_micros"):
        if getattr(args, name, None):
            raise InputError(
                f"--{name.replace('_', '-')} is not available with --firmware; use "
                "--firmware-fault nack:0x69:T0:T1, glitch:0x69:T0:T1, sleep:0x69:T, stuck:T0:T1 "
                "or oflow:0x68:T0:T1"
            )
    if getattr(args, "start_seq", 0):
        raise InputError("--start-seq is not available with --firmware (the firmware starts at 0)")
    if args.speed < 0:
        raise InputError("--speed must be 0 or positive (km/h)")
    if args.duration is not None and args.duration <= 0:
        raise InputError("--duration must be positive (seconds)")
    out = getattr(args, "out", None)
    if out == "-":
        raise InputError("--out - (stdout) is not available with --firmware; give a file name")
    return run(args.duration, getattr(args, "firmware_fault", []) or [], args.seed, args.speed,
               getattr(args, "road", "C"), getattr(args, "preset", "field-soft"),
               getattr(args, "link", None), out)


def main(argv: Sequence[str] | None = None) -> int:
    """``python -m tuktuk_tui.sim.firmware``: the same as ``tuktuk simulate --firmware``."""
    import argparse

    parser = argparse.ArgumentParser(
        prog="python -m tuktuk_tui.sim.firmware",
        description="Run the UNO firmware in simavr with two virtual MPU-6050s; UART0 on a pty.",
    )
    parser.add_argument("--duration", type=float, default=None, help="seconds (default: until Ctrl-C)")
    parser.add_argument("--speed", type=float, default=30.0, help="driving speed, km/h")
    parser.add_argument("--seed", type=int, default=1)
    parser.add_argument("--fault", action="append", default=[],
                        help="nack:ADDR:T0:T1, glitch:ADDR:T0:T1, sleep:ADDR:T, stuck:T0:T1 or "
                        "oflow:ADDR:T0:T1 (seconds)")
    parser.add_argument("--link", metavar="PATH", help="keep a symlink PATH to the pty")
    parser.add_argument("--out", metavar="FILE", help="UART bytes to FILE (needs --duration)")
    args = parser.parse_args(argv)
    try:
        return run(args.duration, args.fault, args.seed, args.speed, link=args.link, out=args.out)
    except InputError as exc:
        print(f"tuktuk_tui.sim.firmware: {exc}", file=sys.stderr)
        return 2


if __name__ == "__main__":
    raise SystemExit(main())
