"""Run the virtual tuk-tuk: a quarter car on an ISO 8608 road, sensed like two MPU-6050,
framed exactly like the firmware, streamed in real time on a pseudo-terminal.

The first line on stdout is the port to open (a /dev/pts/N path, or --link PATH), e.g.
'tuktuk record --port /dev/pts/5' or the app's connect screen. With --out FILE the byte
stream is written to a file as fast as possible instead ('-' = stdout). Faults:
--corrupt RATE (byte errors), --dropout and --link-loss DUR[@START][/PERIOD] in seconds
(e.g. 2@10: 2 s from t = 10 s; 1/30: 1 s every 30 s). A summary (frames generated, sent,
dropped by cause) goes to stderr at the end.

--rate takes only rates the real device produces: the MPU-6050's 1 kHz/(1 + SMPLRT_DIV) in
whole Hz that the 115200-baud line carries (4 ... 250 Hz); any other rate is refused in one
line naming the nearest achievable ones (exit code 2), never rounded.
"""

from __future__ import annotations

import argparse

from tuktuk_tui.device.protocol import DEFAULT_RATE_HZ

__all__ = ["add_arguments", "run"]


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """Options of ``tuktuk simulate``."""
    parser.add_argument("--speed", type=float, default=30.0, metavar="KMH",
                        help="driving speed in km/h (default 30)")
    parser.add_argument("--plan", action="store_true",
                        help="drive the paper's test plan on the 700 m loop: laps at 20, 20, "
                             "30, 30, 40, 40 km/h (126/84/63 s), repeated; overrides --speed")
    parser.add_argument("--road", default="C", metavar="CLASS",
                        help="ISO 8608 road class A..H (default C)")
    parser.add_argument("--seed", type=int, default=0, help="seed of road, sensors, noise")
    parser.add_argument("--rate", type=float, default=DEFAULT_RATE_HZ, metavar="HZ",
                        help="sample rate, one the MPU-6050 makes (1 kHz/(1+SMPLRT_DIV)) and "
                             "the 115200-baud line carries: "
                             f"{', '.join(map(str, _achievable_rates()))} "
                             f"(default {DEFAULT_RATE_HZ}, the firmware's)")
    parser.add_argument("--range", type=int, default=4, choices=(2, 4, 8, 16), dest="range_g",
                        metavar="G", help="accelerometer full scale ±G (default 4)")
    parser.add_argument("--preset", default="field-soft",
                        help="quarter-car preset of analysis.parameters (default field-soft: "
                             "k_s 18.2 kN/m, k_t 104.3 kN/m, the measured 1.06/9.43 Hz)")
    parser.add_argument("--duration", type=float, default=None, metavar="S",
                        help="stop after S seconds (default: run until Ctrl-C)")
    parser.add_argument("--out", metavar="FILE",
                        help="write the byte stream to FILE as fast as possible ('-' = stdout)")
    parser.add_argument("--corrupt", type=float, default=0.0, metavar="RATE",
                        help="byte error rate: bit flips, drops, insertions (e.g. 1e-3)")
    parser.add_argument("--dropout", action="append", default=[], metavar="SPEC",
                        help="frames lost on the radio: DUR[@START][/PERIOD] s (repeatable)")
    parser.add_argument("--link-loss", action="append", default=[], metavar="SPEC",
                        help="the port vanishes and returns: DUR[@START][/PERIOD] s (repeatable)")
    parser.add_argument("--link", metavar="PATH",
                        help="keep a symlink PATH pointing at the current pty (stable across "
                             "link losses, like /dev/rfcomm0)")
    parser.add_argument("--start-micros", type=int, default=None, metavar="US",
                        help="micros() of the first sample (e.g. 4294000000 to test wrapping)")
    parser.add_argument("--start-seq", type=int, default=0, metavar="N",
                        help="seq of the first sample (e.g. 65000 to test wrapping)")
    parser.add_argument("--json", action="store_true",
                        help="the end summary as one JSON line on stderr")
    parser.add_argument("--control-stdin", action="store_true",
                        help="read 'speed KMH' lines on stdin and drive at that speed from the "
                             "next chunk on (the app sends each lap's speed); acknowledged on "
                             "stdout as 'speed KMH km/h'")
    parser.add_argument("--sensor-fault", action="append", default=[], metavar="SENSOR:FAULT",
                        help="rig fault for 'tuktuk check': seat|diff:upside-down or "
                             "seat|diff:clone[=0x98] (repeatable)")
    parser.add_argument("--firmware", action="store_true",
                        help="run the real UNO firmware in simavr, its two virtual MPU-6050 fed "
                             "by this model (needs gcc-avr, arduino-core-avr, "
                             "libsimavr-dev); see tuktuk_tui/sim/firmware.py")
    parser.add_argument("--firmware-fault", action="append", default=[], metavar="SPEC",
                        help="with --firmware: nack:0x69:T0:T1, stuck:T0:T1 or oflow:0x68:T0:T1 "
                             "(simulated seconds, T1 may be inf; repeatable)")


def _achievable_rates() -> tuple[int, ...]:
    """The rates --rate accepts (tuktuk_tui.sim.rates.mpu_rates up to the line's 480 frames/s)."""
    from tuktuk_tui.sim.rates import LINE_MAX_FRAMES_S, mpu_rates

    return mpu_rates(LINE_MAX_FRAMES_S)


def run(args: argparse.Namespace) -> int:
    """Build the model and stream it."""
    import json
    import signal
    import sys

    from tuktuk_tui.errors import InputError
    from tuktuk_tui.sim.faults import parse_faults
    from tuktuk_tui.sim.pty import run_pty
    from tuktuk_tui.sim.stream import FirmwareStream, write_stream
    from tuktuk_tui.sim.vehicle import VirtualTukTuk

    _check_args(args)
    if args.firmware:  # the real firmware on simavr: tuktuk_tui/sim/firmware.py
        from tuktuk_tui.sim.firmware import run_from_args

        return run_from_args(args)

    model = VirtualTukTuk(args.speed, args.road, args.seed, args.rate, args.range_g, args.preset)
    if args.sensor_fault:
        from tuktuk_tui.sim.sensor_faults import apply_sensor_faults

        apply_sensor_faults(model, args.sensor_fault)
    if args.plan:
        from tuktuk_tui.sim.demo import DEMO_PLAN

        model.speed_plan = tuple(speed for speed, _ in DEMO_PLAN)
    kwargs = {}
    if args.start_micros is not None:
        kwargs["start_us"] = args.start_micros
    stream = FirmwareStream(
        model, corrupt=args.corrupt, dropouts=parse_faults(args.dropout, "--dropout"),
        link_losses=parse_faults(args.link_loss, "--link-loss"), start_seq=args.start_seq,
        **kwargs)
    if args.out:
        if args.duration is None:
            raise InputError("--out needs --duration S (how much stream to write)")
        counters = write_stream(args.out, args.duration, stream)
    else:
        stopping = []

        def _stop(signum, frame):  # noqa: ARG001 - signal API
            stopping.append(signum)

        signal.signal(signal.SIGTERM, _stop)
        signal.signal(signal.SIGINT, _stop)
        if args.control_stdin:
            _follow_speed_commands(model)
        counters = run_pty(stream, args.duration, link=args.link,
                           print_fn=lambda line: print(line, flush=True),
                           stop_check=lambda: bool(stopping))
    summary = counters.as_dict()
    if args.json:
        print(json.dumps(summary), file=sys.stderr)
    else:
        causes = ("dropout", "link", "tx", "unread")
        dropped = sum(summary[f"dropped_{c}"] for c in causes)
        detail = ", ".join(f"{c} {summary[f'dropped_{c}']}" for c in causes)
        print(f"simulate: {summary['generated']} samples generated, {summary['sent']} sent, "
              f"{dropped} dropped ({detail}; unread = nobody was reading the port), "
              f"{summary['corrupted_bytes']} bytes corrupted", file=sys.stderr)
    return 0


def _check_args(args: argparse.Namespace) -> None:
    """Refuse impossible options in one line (InputError), for the model and the firmware alike."""
    import math

    from tuktuk_tui.errors import InputError
    from tuktuk_tui.sim.pty import check_link_path
    from tuktuk_tui.sim.rates import check_rate

    # Checked for both branches; NaN and inf pass a plain "< 0" test. The rate first, so that
    # --firmware refuses an impossible rate with the same line as the virtual tuk-tuk.
    args.rate = check_rate(args.rate)  # 250.0 is 250; 250.5 is refused
    if not (math.isfinite(args.speed) and args.speed >= 0):
        raise InputError("--speed must be 0 or positive (km/h)")
    if args.duration is not None and not (math.isfinite(args.duration) and args.duration > 0):
        raise InputError("--duration must be positive (seconds); leave it out to run until "
                         "Ctrl-C")
    if not 0 <= args.start_seq <= 0xFFFF:
        raise InputError(f"--start-seq {args.start_seq}: the firmware's seq is a u16 (0..65535)")
    if args.start_micros is not None and not 0 <= args.start_micros <= 0xFFFFFFFF:
        raise InputError(f"--start-micros {args.start_micros}: micros() is a u32 "
                         "(0..4294967295)")
    if args.link:
        check_link_path(args.link)
    if args.firmware and args.sensor_fault:
        raise InputError("--sensor-fault is for the virtual tuk-tuk; the firmware simulator "
                         "takes --firmware-fault")


def _follow_speed_commands(model) -> None:
    """A daemon thread: each ``speed KMH`` line on stdin sets ``model.speed_kmh`` (read by the
    next chunk: position and vehicle state carry on, so the change is seamless); a test plan
    (--plan) gives way to the commands. Bad lines are answered on stdout and ignored."""
    import math
    import sys
    import threading

    def follow() -> None:
        for line in sys.stdin:
            words = line.split()
            if not words:
                continue
            try:
                speed = float(words[1]) if words[0] == "speed" and len(words) == 2 else math.nan
            except ValueError:
                speed = math.nan
            if not (math.isfinite(speed) and 0 <= speed <= 200):
                print(f"ignored {line.strip()!r}: write 'speed KMH' (0..200)", flush=True)
                continue
            model.speed_plan = None
            model.speed_kmh = speed
            print(f"speed {speed:g} km/h", flush=True)

    threading.Thread(target=follow, name="simulate-control", daemon=True).start()
