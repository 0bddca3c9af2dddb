"""The virtual tuk-tuk: a quarter car on an ISO 8608 road, sensed like two MPU-6050, framed
like the firmware.

It sits where the hardware sits (DESIGN.md): :class:`VirtualTukTuk` drives the models of
``analysis`` — the ``field-soft`` field-consistent preset by default (k_s ≈ 18.2 kN/m,
k_t ≈ 104.3 kN/m, m_s = 350 kg, m_u = 35 kg, ξs = 0.35: the undamped frequencies are the
measured 1.058 / 9.428 Hz, spec/paper.md section 2) — over a random road of ISO 8608 class C
laid along a 700 m campus loop (so every lap sees the same road, as on the real route),
with curves (lateral v²/R), uphill turns (a gravity component on x) and the straights
between them. The sensor model adds what an MPU-6050 adds (acquisition.md): bias within the
zero-g tolerance, ±1 % gain error, 400 µg/√Hz noise over the 94 Hz DLPF band, quantisation
to the full-scale range and saturation at int16.

:class:`FirmwareStream` turns the samples into exactly the firmware's bytes (a text hello,
a config frame at start and every 2 s of device time, one sample frame per period; seq
counts every sample, micros at the read) and injects faults: byte corruption, dropouts
(frames lost on the radio) and link losses. :func:`run_pty` streams it in real time on a
pseudo-terminal; :func:`write_stream` writes it to a file as fast as possible;
:func:`make_demo` builds the shipped demo recording.

Examples
--------
>>> tuk = VirtualTukTuk(speed_kmh=30, seed=1)
>>> counts, flags = tuk.counts(250)
>>> counts.shape, counts.dtype.name, int(flags[0])
((250, 6), 'int16', 3)
>>> 7000 < float(counts[:, 2].mean()) < 9400   # seat z reads +1 g at ±4 g (8192 LSB/g)
True
"""

from __future__ import annotations

import lzma
import os
import re
import sys
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Sequence

import numpy as np

from tuktuk_tui.errors import InputError
from tuktuk_tui.device.protocol import (
    BAUD_RATE,
    FLAG_DIFF_OK,
    FLAG_SEAT_OK,
    FLAG_TX_DROPPED,
    G0,
    LINE_RATE_BPS,
    RANGES_G,
    WIRE_LEN,
    encode_config_frame,
    encode_sample_frames,
    encode_text_frame,
    lsb_per_g,
)

__all__ = [
    "RouteFeature",
    "campus_route",
    "GYRO_RATE_HZ",
    "SMPLRT_DIV_MAX",
    "LINE_MAX_FRAMES_S",
    "mpu_rates",
    "smplrt_div",
    "check_rate",
    "VirtualTukTuk",
    "raw_counts",
    "Fault",
    "parse_faults",
    "StreamCounters",
    "FirmwareStream",
    "write_stream",
    "run_pty",
    "check_link_path",
    "point_link",
    "make_demo",
    "DEMO_PLAN",
]

#: The firmware's defaults (firmware/tuktuk/tuktuk.ino): 250 Hz, ±4 g, DLPF 2 (94 Hz), fw 1.0.0.
DEFAULT_RATE_HZ = 250
DEFAULT_RANGE_G = 4
DEFAULT_DLPF_CFG = 2
FW_VERSION = (1, 0, 0)
_DLPF_BANDWIDTH_HZ = {0: 260, 1: 184, 2: 94, 3: 44, 4: 21, 5: 10, 6: 5}
#: MPU-6050 accelerometer noise density, PS-MPU-6000A 6.2.
NOISE_DENSITY_G = 400e-6
_CONFIG_PERIOD_US = 2_000_000
_BOOT_US = 1_873_000  # micros() when the sample clock starts (setup + 50 ms MPU start-up)
_ROUTE_DX_M = 0.05  # road profile resolution; ISO 8608's band ends at 2.83 cycle/m

#: The MPU-6050's sample rate is GYRO_RATE_HZ / (1 + SMPLRT_DIV) (RM-MPU-6000A 4.2, register
#: 0x19); the gyro output rate is 1 kHz with the DLPF on, and the firmware always turns it on
#: (TT_DLPF_CFG 2: 94 Hz; 8 kHz would need DLPF_CFG 0 or 7).
GYRO_RATE_HZ = 1000
#: SMPLRT_DIV is one byte: the slowest rate is 1000/256 = 3.9 Hz, the slowest whole-Hz one 4 Hz.
SMPLRT_DIV_MAX = 255
#: Sample frames per second the 115200-baud 8N1 line carries: 11,520 B/s / 24 B = 480
#: (acquisition.md, "A wire format that fits").
LINE_MAX_FRAMES_S = LINE_RATE_BPS // WIRE_LEN


# -- the sample rate ----------------------------------------------------------------------------
def mpu_rates(max_hz: float = GYRO_RATE_HZ) -> tuple[int, ...]:
    """The whole-Hz sample rates an MPU-6050 makes exactly, up to ``max_hz``, ascending.

    Whole Hz because the config frame carries the rate as a u16 in Hz; 1 kHz/(1 + SMPLRT_DIV)
    is whole for the divisors of 1000 that fit the 8-bit divider.

    Examples
    --------
    >>> mpu_rates(LINE_MAX_FRAMES_S)
    (4, 5, 8, 10, 20, 25, 40, 50, 100, 125, 200, 250)
    """
    return tuple(sorted(GYRO_RATE_HZ // (1 + div) for div in range(SMPLRT_DIV_MAX + 1)
                        if GYRO_RATE_HZ % (1 + div) == 0 and GYRO_RATE_HZ // (1 + div) <= max_hz))


def smplrt_div(rate_hz: int) -> int:
    """The SMPLRT_DIV register value of an achievable rate (250 Hz → 3, 4 Hz → 249)."""
    return GYRO_RATE_HZ // int(rate_hz) - 1


def check_rate(rate_hz: float, *, max_hz: float = LINE_MAX_FRAMES_S, what: str = "--rate") -> int:
    """``rate_hz`` as an int when the MPU-6050 makes it exactly and it is at most ``max_hz``.

    The default ``max_hz`` is what the 115200-baud line carries (480 frames/s), so 500 and
    1000 Hz, which the sensor makes, are refused for a stream; the sensor model alone passes
    ``GYRO_RATE_HZ``. A rate is refused, never rounded: a pipeline test at a rate no device
    produces would test nothing real, and a silently changed rate breaks the caller's sums.

    Raises
    ------
    InputError
        One line: what is wrong with the rate and the nearest achievable rates (with their
        SMPLRT_DIV), e.g. ``--rate 251 Hz is not a rate the MPU-6050 makes ...; nearest
        achievable: 250 Hz (SMPLRT_DIV=3)``.
    """
    rates = mpu_rates(max_hz)
    try:
        value = float(rate_hz)
    except (TypeError, ValueError):
        value = float("nan")
    if value.is_integer() and int(value) in rates:
        return int(value)
    shown = f"{int(value)}" if value.is_integer() else f"{rate_hz}"

    def name(rate: int) -> str:
        return f"{rate} Hz (SMPLRT_DIV={smplrt_div(rate)})"

    line_limit = (f"the {BAUD_RATE}-baud line carries ({LINE_MAX_FRAMES_S} frames/s of "
                  f"{WIRE_LEN} bytes)")
    if not np.isfinite(value):
        raise InputError(f"{what} {shown}: give a whole number of Hz, one of "
                         f"{', '.join(map(str, rates))}")
    if value > max_hz:
        problem = (f"is more than {line_limit}" if max_hz == LINE_MAX_FRAMES_S
                   else f"is more than the MPU-6050 makes ({max_hz:g} Hz at most)")
    elif value < rates[0]:
        problem = ("is below the MPU-6050's slowest whole-Hz rate (1 kHz/(1+SMPLRT_DIV), an "
                   "8-bit divider)")
    else:
        problem = "is not a rate the MPU-6050 makes (1 kHz/(1+SMPLRT_DIV), DLPF on)"
    nearest = [name(r) for r in (max((r for r in rates if r < value), default=None),
                                 min((r for r in rates if r > value), default=None))
               if r is not None]
    faster = [r for r in mpu_rates() if r > rates[-1]]
    note = (f"; {faster[0]} Hz, the next, is more than {line_limit}"
            if rates[-1] < value <= max_hz and faster else "")
    raise InputError(f"{what} {shown} Hz {problem}; nearest achievable: "
                     f"{' or '.join(nearest)}{note}")


# -- the route ---------------------------------------------------------------------------------
@dataclass(frozen=True)
class RouteFeature:
    """One stretch of the loop: where it starts, how long, its curvature and grade."""

    name: str
    start_m: float
    length_m: float
    curvature: float  # 1/m, positive = left
    grade: float  # rise over run, positive = uphill


def campus_route(length_m: float = 700.0, segments: Sequence[str] | None = None
                 ) -> tuple[RouteFeature, ...]:
    """The paper's campus loop laid out along ``length_m`` (section III.C).

    Segment names come from :data:`tuktuk_tui.fieldtest.route.CAMPUS_LOOP` (4 left curves, 1 right
    curve, 3 uphill turns, straights between them). The geometry is assumed, since the paper
    gives none: curves 25 m long (left R = 40 m, right R = 35 m), uphill turns 40 m at 6 %
    grade turning left at R = 50 m, the straights share the rest.
    """
    if segments is None:
        from tuktuk_tui.fieldtest.route import CAMPUS_LOOP

        segments = CAMPUS_LOOP
    shape = {"left curve": (25.0, 1 / 40, 0.0), "right curve": (25.0, -1 / 35, 0.0),
             "uphill turn": (40.0, 1 / 50, 0.06)}
    specs = []
    for name in segments:
        kind = next((k for k in shape if name.startswith(k)), "straight")
        specs.append((name, *shape.get(kind, (None, 0.0, 0.0))))
    fixed = sum(s[1] for s in specs if s[1] is not None)
    n_free = sum(1 for s in specs if s[1] is None)
    free = (length_m - fixed) / max(1, n_free)
    if free <= 5:
        raise InputError(f"a {length_m:g} m route is too short for its {len(specs)} segments")
    out, x = [], 0.0
    for name, length, curvature, grade in specs:
        length = free if length is None else length
        out.append(RouteFeature(name, x, length, curvature, grade))
        x += length
    return tuple(out)


def _ramped(route: Sequence[RouteFeature], attr: str, ramp_m: float = 5.0
            ) -> tuple[np.ndarray, np.ndarray]:
    """Piecewise-linear table of a route property with ``ramp_m`` transitions (clothoids)."""
    xs, ys = [], []
    for f in route:
        v = getattr(f, attr)
        half = min(ramp_m / 2, f.length_m / 4)
        xs += [f.start_m + half, f.start_m + f.length_m - half]
        ys += [v, v]
    return np.array(xs), np.array(ys)


# -- the vehicle and its sensors ----------------------------------------------------------------
class VirtualTukTuk:
    """A tuk-tuk driving the loop, sensed by two MPU-6050 (seat = sprung, differential = unsprung).

    Parameters
    ----------
    speed_kmh : float
        Driving speed (settable between calls; 0 = standing).
    road_class : str
        ISO 8608 class "A".."H" of the loop's surface.
    seed : int
        One seed for the road, the sensor errors and the noise: same seed, same bytes.
    rate_hz : int
        Sample rate, one the MPU-6050 makes: 1 kHz/(1 + SMPLRT_DIV), whole Hz
        (:func:`mpu_rates`); :class:`FirmwareStream` also needs it to fit the line.
    range_g : int
        Accelerometer full scale, 2/4/8/16 (both sensors).
    preset : str
        Quarter-car preset of :mod:`analysis.parameters`.
    route_length_m : float
        Loop length; the road profile repeats every loop.
    """

    def __init__(self, speed_kmh: float = 30.0, road_class: str = "C", seed: int = 0,
                 rate_hz: int = DEFAULT_RATE_HZ, range_g: int = DEFAULT_RANGE_G,
                 preset: str = "field-soft", route_length_m: float = 700.0,
                 dlpf_cfg: int = DEFAULT_DLPF_CFG, route: Sequence[RouteFeature] | None = None):
        from analysis.parameters import quarter_car_preset
        from analysis.quarter_car import simulate
        from analysis.road import iso8608_profile

        # Imported here, not at the first sample: a pty streamer must not go quiet for the
        # second scipy takes to import after it has announced its port.
        self._simulate = simulate

        if range_g not in RANGES_G:
            raise InputError(f"range {range_g} g: choose one of {', '.join(map(str, RANGES_G))}")
        # The sensor alone may run at 500 or 1000 Hz (firmware_sim.feed_chunks can feed a
        # firmware built for 500 Hz, which overloads the line); the line's limit is
        # FirmwareStream's.
        rate_hz = check_rate(rate_hz, max_hz=GYRO_RATE_HZ, what="rate")
        if not (np.isfinite(speed_kmh) and speed_kmh >= 0):
            raise InputError("speed must be 0 or positive (km/h)")
        self.rate_hz = rate_hz
        self.range_g = int(range_g)
        self.dlpf_cfg = int(dlpf_cfg)
        #: Rig faults for 'tuktuk check' (sim/sensor_faults.py): sensors turned over, and the
        #: WHO_AM_I each one reads (0x68 genuine).
        self.upside_down: frozenset[str] = frozenset()
        self.whoami = {"seat": 0x68, "diff": 0x68}
        self.speed_kmh = float(speed_kmh)
        self.road_class = road_class
        self.seed = int(seed)
        self.params = quarter_car_preset(preset)
        self.route = tuple(route) if route is not None else campus_route(route_length_m)
        self.route_length_m = float(route_length_m)
        # The loop's road in space: a profile "in time" at 1 m/s is a profile in metres
        # (Gz(f) = Gd(f/v)/v with v = 1), sampled every 5 cm; it wraps without a step.
        road = iso8608_profile(road_class, 3.6, self.route_length_m, 1.0 / _ROUTE_DX_M,
                               seed=self.seed)
        self._road = np.append(road.z, road.z[0])
        self._road_x = np.arange(self._road.size) * _ROUTE_DX_M
        self._curv = _ramped(self.route, "curvature")
        self._grade = _ramped(self.route, "grade")
        rng = np.random.default_rng([self.seed, 8608])
        # Sensor errors within acquisition.md's tolerances (zero-g x/y ±50 mg, z ±80 mg,
        # sensitivity ±3 %), drawn at a third of the limits: a typical part, not a worst one.
        tol = np.array([0.050, 0.050, 0.080] * 2) * G0
        self.bias = rng.uniform(-1, 1, 6) * tol / 3
        self.gain = 1 + rng.uniform(-0.01, 0.01, 6)
        self._noise_rng = np.random.default_rng([self.seed, 6050])
        bandwidth = min(_DLPF_BANDWIDTH_HZ.get(self.dlpf_cfg, 94), self.rate_hz / 2)
        self.noise_sigma = NOISE_DENSITY_G * G0 * np.sqrt(bandwidth)
        self.position_m = 0.0
        self.samples = 0
        z0 = float(self._road[0])
        self._state = np.array([z0, 0.0, z0, 0.0])  # static equilibrium on the road
        self._z_last = z0
        self._late_s = np.zeros(7)
        self._late_u = np.zeros(3)

    #: Speeds (km/h) per lap of the loop, repeated; ``None`` keeps ``speed_kmh``.
    speed_plan: tuple[float, ...] | None = None

    def lap_index(self) -> int:
        """Laps of the loop completed so far."""
        return int(self.position_m // self.route_length_m)

    def feature_at(self, position_m: float) -> RouteFeature:
        """The route stretch at a distance travelled (wrapping each loop)."""
        x = position_m % self.route_length_m
        for f in self.route:
            if f.start_m <= x < f.start_m + f.length_m:
                return f
        return self.route[-1]

    def accelerations(self, n: int) -> tuple[np.ndarray, np.ndarray]:
        """True accelerations (specific force, gravity included) of the next ``n`` samples.

        Returns ``seat`` and ``diff`` (n, 3) in m/s², z up (+1 g at rest), x forward, y left.
        """
        simulate = self._simulate
        if self.speed_plan:
            # The paper's test plan on the loop: each lap at its speed (changes between chunks).
            self.speed_kmh = float(self.speed_plan[self.lap_index() % len(self.speed_plan)])
        dt = 1.0 / self.rate_hz
        v = self.speed_kmh / 3.6
        x = self.position_m + v * dt * np.arange(1, n + 1)
        xw = x % self.route_length_m
        z = np.interp(xw, self._road_x, self._road)
        if v > 0:
            # One sample of overlap: the previous chunk's last input starts this chunk, so the
            # state carried over belongs to that sample (no repeated instant at the seam).
            r = simulate(self.params, np.r_[self._z_last, z], self.rate_hz, self._state)
            a_s, a_u = r.body_acceleration[1:], r.wheel_acceleration[1:]
            self._state = r.final_state
        else:
            a_s = a_u = np.zeros(n)
        self._z_last = float(z[-1])
        self.position_m = float(x[-1]) if n else self.position_m
        self.samples += n
        curvature = np.interp(xw, *self._curv, period=self.route_length_m)
        grade = np.interp(xw, *self._grade, period=self.route_length_m)
        theta = np.arctan(grade)
        lateral = curvature * v * v
        seat = np.empty((n, 3))
        diff = np.empty((n, 3))
        # Vertical: dynamic acceleration plus the gravity the sensor feels (z up). x/y carry
        # the route (slope, curves) and a small share of the vertical motion (mounting,
        # pitch coupling): synthetic, for realistic-looking traces only.
        seat[:, 2] = G0 * np.cos(theta) + a_s
        diff[:, 2] = G0 * np.cos(theta) + a_u
        seat[:, 0] = G0 * np.sin(theta) + 0.12 * a_s
        diff[:, 0] = G0 * np.sin(theta) + 0.08 * a_u
        # Lateral share: the vertical motion a few samples late (carried across chunks).
        a_s_late = np.r_[self._late_s, a_s][: n]
        a_u_late = np.r_[self._late_u, a_u][: n]
        self._late_s = np.r_[self._late_s, a_s][-7:]
        self._late_u = np.r_[self._late_u, a_u][-3:]
        seat[:, 1] = lateral + 0.06 * a_s_late
        diff[:, 1] = lateral + 0.05 * a_u_late
        return seat, diff

    def counts(self, n: int) -> tuple[np.ndarray, np.ndarray]:
        """Raw counts ``(n, 6)`` int16 (seat xyz, diff xyz) and flags ``(n,)`` uint8.

        What the firmware reads from the two MPU-6050: bias, gain error, noise, quantisation
        to ``range_g`` and saturation at the int16 limits.
        """
        seat, diff = self.accelerations(n)
        for name, acc in (("seat", seat), ("diff", diff)):
            if name in self.upside_down:  # turned over about x: y and z change sign
                acc[:, 1:] *= -1
        true = np.hstack([seat, diff])
        measured = true * self.gain + self.bias + self._noise_rng.normal(
            0.0, self.noise_sigma, true.shape)
        counts = np.rint(measured * (lsb_per_g(self.range_g) / G0))
        counts = np.clip(counts, -32768, 32767).astype(np.int16)
        flags = np.full(n, FLAG_SEAT_OK | FLAG_DIFF_OK, np.uint8)
        return counts, flags


def raw_counts(n: int, *, speed_kmh: float = 30.0, road_class: str = "C", seed: int = 0,
               rate_hz: int = DEFAULT_RATE_HZ, range_g: int = DEFAULT_RANGE_G,
               preset: str = "field-soft") -> tuple[np.ndarray, np.ndarray]:
    """``n`` samples of a fresh virtual tuk-tuk as raw counts (n, 6) int16 and flags (n,).

    The same data the pty simulator frames, for the firmware simulator to feed its virtual
    MPU-6050 registers (issue 3, firmware owner).
    """
    return VirtualTukTuk(speed_kmh, road_class, seed, rate_hz, range_g, preset).counts(n)


# -- faults --------------------------------------------------------------------------------------
@dataclass(frozen=True)
class Fault:
    """A window of trouble: ``duration_s`` from ``start_s`` (stream time), every ``period_s``."""

    duration_s: float
    start_s: float
    period_s: float | None = None

    def active(self, t: np.ndarray) -> np.ndarray:
        """Mask of stream times inside the window(s)."""
        # Whole microseconds, so that window edges do not depend on float rounding.
        t = np.rint(np.asarray(t, dtype=float) * 1e6).astype(np.int64)
        start, dur = round(self.start_s * 1e6), round(self.duration_s * 1e6)
        since = t - start
        if self.period_s:
            return (since >= 0) & (np.mod(since, round(self.period_s * 1e6)) < dur)
        return (since >= 0) & (since < dur)


_FAULT_RE = re.compile(r"^\s*([\d.]+)\s*(?:@\s*([\d.]+))?\s*(?:/\s*([\d.]+))?\s*$")


def parse_faults(specs: Sequence[str] | None, what: str) -> tuple[Fault, ...]:
    """Parse ``DUR[@START][/PERIOD]`` strings (seconds): ``2@10`` = 2 s from t = 10 s once;
    ``1/30`` = 1 s every 30 s (first at 30 s); ``2@5/20`` = 2 s at 5, 25, 45 s ..."""
    out = []
    for spec in specs or ():
        m = _FAULT_RE.match(str(spec))
        if not m:
            raise InputError(f"{what} {spec!r}: write DUR[@START][/PERIOD] in seconds, "
                             "e.g. 2@10 or 1/30")
        dur, start, period = float(m.group(1)), m.group(2), m.group(3)
        period_s = float(period) if period else None
        start_s = float(start) if start else (period_s if period_s else 5.0)
        if dur <= 0 or (period_s is not None and period_s <= dur):
            raise InputError(f"{what} {spec!r}: the duration must be positive and shorter than "
                             "the period")
        out.append(Fault(dur, start_s, period_s))
    return tuple(out)


# -- the byte stream ----------------------------------------------------------------------------
@dataclass
class StreamCounters:
    """What the stream did, for exact checks: every sample generated is sent or counted lost."""

    generated: int = 0
    sent: int = 0
    dropped_dropout: int = 0
    dropped_link: int = 0
    dropped_tx: int = 0
    dropped_unread: int = 0
    configs: int = 0
    texts: int = 0
    corrupted_bytes: int = 0
    first_seq: int = 0
    last_seq: int = -1
    #: ``[first_seq, last_seq, cause]`` of every run of frames not sent (merged runs).
    dropped_ranges: list = field(default_factory=list)

    def as_dict(self) -> dict:
        """Plain dict (the summary line)."""
        d = dict(self.__dict__)
        d["dropped_ranges"] = [list(r) for r in self.dropped_ranges]
        return d

    def _add_ranges(self, seq: np.ndarray, mask: np.ndarray, cause: str) -> None:
        if not mask.any():
            return
        idx = np.flatnonzero(mask)
        breaks = np.flatnonzero(np.diff(idx) > 1)
        starts = np.r_[idx[0], idx[breaks + 1]]
        ends = np.r_[idx[breaks], idx[-1]]
        for a, b in zip(seq[starts].tolist(), seq[ends].tolist()):
            last = self.dropped_ranges[-1] if self.dropped_ranges else None
            if last is not None and last[2] == cause and last[1] == a - 1:
                last[1] = b
            else:
                self.dropped_ranges.append([a, b, cause])


class FirmwareStream:
    """Exactly the firmware's byte stream for a :class:`VirtualTukTuk`, with fault injection.

    Parameters
    ----------
    model : VirtualTukTuk
    corrupt : float
        Probability per byte of a bit flip, a dropped byte or an inserted byte (equal shares).
    dropouts : sequence of Fault
        Frames lost on the radio (the firmware keeps counting seq).
    link_losses : sequence of Fault
        The link goes away (the pty runner closes the port) and returns.
    start_us, start_seq : int
        micros() and seq of the first sample (to exercise wrapping).
    """

    def __init__(self, model: VirtualTukTuk, *, corrupt: float = 0.0,
                 dropouts: Sequence[Fault] = (), link_losses: Sequence[Fault] = (),
                 start_us: int = _BOOT_US, start_seq: int = 0, seed: int | None = None,
                 hello: bool = True):
        if not 0 <= corrupt < 0.5:
            raise InputError(f"--corrupt {corrupt}: give a byte error rate in [0, 0.5)")
        check_rate(model.rate_hz, what="rate")  # the 115200-baud line: 480 frames/s at most
        self.model = model
        self.corrupt = float(corrupt)
        self.dropouts = tuple(dropouts)
        self.link_losses = tuple(link_losses)
        self.period_us = 1e6 / model.rate_hz
        self.start_us = int(start_us)
        self.seq = int(start_seq)
        self.counters = StreamCounters(first_seq=int(start_seq), last_seq=int(start_seq) - 1)
        self._rng = np.random.default_rng([model.seed, 115200])
        self._next_config_us = self.start_us
        self._hello = hello
        self._tx_dropped_pending = False
        self._k = 0  # samples generated

    def stream_time(self, k: int | None = None) -> float:
        """Seconds since the first sample of sample number ``k`` (default: the next one)."""
        return (self._k if k is None else k) / self.model.rate_hz

    def link_down(self, t: float | None = None) -> bool:
        """Whether a link-loss window covers stream time ``t`` (default now)."""
        t = self.stream_time() if t is None else t
        return any(bool(f.active(np.array([t]))[0]) for f in self.link_losses)

    def next_bytes(self, n: int, tx_blocked: bool = False, unread: bool = False) -> bytes:
        """The bytes of the next ``n`` sample periods (configs interleaved, faults applied).

        ``tx_blocked``: the serial TX buffer is full: the firmware drops these frames, counts
        them, and flags the next frame it sends. ``unread``: nobody reads the port (no
        Bluetooth connection): the HC-05 discards them, the firmware does not know.
        """
        c = self.counters
        out = bytearray()
        if self._hello:
            self._hello = False
            text = (f"tuktuk fw {'.'.join(map(str, FW_VERSION))} rate {self.model.rate_hz} Hz "
                    f"range {self.model.range_g} g dlpf {self.model.dlpf_cfg}")
            out += encode_text_frame(text)
            c.texts += 1
        if n <= 0:
            return bytes(out)
        counts, flags = self.model.counts(n)
        k = self._k + np.arange(n)
        t_us = self.start_us + np.rint(k * self.period_us).astype(np.int64)
        seq = self.seq + np.arange(n)
        t_rel = k / self.model.rate_hz
        lost_dropout = np.zeros(n, bool)
        for f in self.dropouts:
            lost_dropout |= f.active(t_rel)
        lost_link = np.zeros(n, bool)
        for f in self.link_losses:
            lost_link |= f.active(t_rel)
        lost_link &= ~lost_dropout
        lost_tx = np.full(n, bool(tx_blocked)) & ~lost_dropout & ~lost_link
        lost_unread = np.full(n, bool(unread)) & ~lost_dropout & ~lost_link & ~lost_tx
        sent = ~(lost_dropout | lost_link | lost_tx | lost_unread)
        # TX drops are known to the firmware: flag the first frame sent after them.
        if self._tx_dropped_pending or lost_tx.any():
            pending = self._tx_dropped_pending
            for i in range(n):
                if lost_tx[i]:
                    pending = True
                elif sent[i] and pending:
                    flags[i] |= FLAG_TX_DROPPED
                    pending = False
            self._tx_dropped_pending = pending
        c.dropped_tx += int(lost_tx.sum())
        c.dropped_dropout += int(lost_dropout.sum())
        c.dropped_link += int(lost_link.sum())
        c.dropped_unread += int(lost_unread.sum())
        for mask, cause in ((lost_dropout, "dropout"), (lost_link, "link"), (lost_tx, "tx"),
                            (lost_unread, "unread")):
            c._add_ranges(seq, mask, cause)
        # Config frames go out before the first sample at or after each 2 s mark.
        idx = np.flatnonzero(sent)
        pieces = []
        start = 0
        while True:
            due = np.flatnonzero(t_us[idx[start:]] >= self._next_config_us) if idx.size else []
            if len(due) == 0:
                break
            j = start + int(due[0])
            pieces.append(idx[start:j])
            i = int(idx[j])
            pieces.append(("config", int(seq[i]), int(t_us[i]) - 150))
            self._next_config_us += _CONFIG_PERIOD_US
            while self._next_config_us <= int(t_us[i]):
                self._next_config_us += _CONFIG_PERIOD_US
            start = j
        pieces.append(idx[start:])
        for piece in pieces:
            if isinstance(piece, tuple):
                out += encode_config_frame(
                    piece[1], piece[2], self.model.rate_hz, self.model.range_g,
                    self.model.dlpf_cfg, smplrt_div(self.model.rate_hz), FW_VERSION,
                    tx_dropped_total=c.dropped_tx, whoami_seat=self.model.whoami["seat"],
                    whoami_diff=self.model.whoami["diff"])
                c.configs += 1
            elif len(piece):
                out += encode_sample_frames(seq[piece], t_us[piece], counts[piece], flags[piece])
        c.generated += n
        c.sent += int(sent.sum())
        c.last_seq = int(seq[-1])
        self.seq += n
        self._k += n
        data = bytes(out)
        if self.corrupt > 0 and data:
            data = self._corrupt(data)
        return data

    def _corrupt(self, data: bytes) -> bytes:
        hits = np.flatnonzero(self._rng.random(len(data)) < self.corrupt)
        if hits.size == 0:
            return data
        self.counters.corrupted_bytes += int(hits.size)
        out = bytearray()
        prev = 0
        ops = self._rng.integers(0, 3, hits.size)
        bits = self._rng.integers(0, 8, hits.size)
        extra = self._rng.integers(0, 256, hits.size)
        for i, op, bit, byte in zip(hits.tolist(), ops.tolist(), bits.tolist(), extra.tolist()):
            out += data[prev:i]
            if op == 0:
                out.append(data[i] ^ (1 << bit))
            elif op == 2:
                out.append(data[i])
                out.append(byte)
            prev = i + 1
        out += data[prev:]
        return bytes(out)


def write_stream(out: str | Path, duration_s: float, stream: FirmwareStream,
                 chunk_s: float = 10.0) -> StreamCounters:
    """Write ``duration_s`` of the stream to a file (``-`` = stdout) as fast as possible.

    Link-loss windows lose their frames like dropouts do (there is no port to close).
    """
    rate = stream.model.rate_hz
    total = int(round(duration_s * rate))
    chunk = max(1, int(chunk_s * rate))
    target = sys.stdout.buffer if str(out) == "-" else None
    try:
        fh = target or open(out, "wb")
    except OSError as exc:
        raise InputError(f"cannot write {out}: {exc.strerror}") from exc
    try:
        done = 0
        while done < total:
            n = min(chunk, total - done)
            fh.write(stream.next_bytes(n))
            done += n
        fh.flush()
    finally:
        if target is None:
            fh.close()
    return stream.counters


# -- real time on a pseudo-terminal -------------------------------------------------------------
def check_link_path(link: str) -> None:
    """Refuse a ``--link`` path that is not a symlink already or cannot be made.

    The link is replaced while the simulator runs; an existing regular file or folder there
    would be lost, so it is never overwritten.
    """
    path = Path(link)
    if os.path.lexists(path) and not path.is_symlink():
        raise InputError(f"--link {link} exists and is not a symlink; give a new path "
                         "(e.g. /tmp/ttyTUKTUK) — it is never overwritten")
    if not path.parent.is_dir():
        raise InputError(f"--link {link}: folder {path.parent} does not exist")


def point_link(link: str, target: str) -> None:
    """Make the symlink ``link`` point at ``target`` atomically (temp link, rename).

    A reader never sees the link missing or half-made (like a stale /dev/rfcomm0 node, it
    may point at a pty that just closed). Raises :class:`InputError` when it cannot.
    """
    check_link_path(link)
    tmp = f"{link}.{os.getpid()}.tmp"
    try:
        if os.path.lexists(tmp):
            os.unlink(tmp)
        os.symlink(target, tmp)
        os.replace(tmp, link)
    except OSError as exc:
        raise InputError(f"cannot make the link {link}: {exc.strerror or exc}") from exc


class _Pty:
    """A pty pair in raw mode; the master is non-blocking (a full buffer = the HC-05 is not
    being read, and the firmware then drops frames instead of waiting)."""

    def __init__(self, link: str | None):
        import tty

        self.master, self.slave = os.openpty()
        tty.setraw(self.slave)  # no echo, no CR/LF mapping, no signals from 0x03 bytes
        os.set_blocking(self.master, False)
        self.path = os.ttyname(self.slave)
        self.link = link
        if link:
            point_link(link, self.path)

    @property
    def name(self) -> str:
        """The path a reader opens: the symlink if there is one, else the slave."""
        return self.link or self.path

    def queued(self) -> int:
        """Bytes written but not yet read on the slave side (FIONREAD)."""
        import fcntl
        import struct
        import termios

        try:
            return struct.unpack("i", fcntl.ioctl(self.slave, termios.FIONREAD, b"\0" * 4))[0]
        except OSError:
            return 0

    def write(self, data: bytes) -> int:
        """Write what fits now; return the bytes written (0 when the buffer is full)."""
        try:
            return os.write(self.master, data)
        except BlockingIOError:
            return 0
        except OSError:
            return 0

    def close(self) -> None:
        """Remove the link and close both ends (the reader sees the port vanish)."""
        if self.link and os.path.lexists(self.link):
            os.unlink(self.link)
        for fd in (self.master, self.slave):
            try:
                os.close(fd)
            except OSError:
                pass


def run_pty(stream: FirmwareStream, duration_s: float | None = None, *, link: str | None = None,
            tick_s: float = 0.02, tx_buffer: int = 4096, unread_limit: int = 2048,
            print_fn=print,
            stop_check=None) -> StreamCounters:
    """Stream in real time on a new pseudo-terminal until ``duration_s`` (``None`` = forever).

    Prints the pty path (or ``link``, a symlink kept pointing at the current pty) as the
    first line. During a link-loss window the pty is closed (the reader gets an error, as
    when an rfcomm device vanishes) and a new one is opened when the window ends.
    """
    rate = stream.model.rate_hz
    pty = _Pty(link)
    print_fn(pty.name)
    pending = b""
    start = time.monotonic()
    generated = 0
    stopped = False
    try:
        while True:
            now = time.monotonic() - start
            if duration_s is not None and now >= duration_s:
                due = int(round(duration_s * rate)) - generated
            else:
                due = int(now * rate) - generated
            if due > 0:
                down = stream.link_down()
                if down and pty is not None:
                    pty.close()
                    pty, pending = None, b""
                    print_fn("link lost")
                elif not down and pty is None:
                    pty = _Pty(link)
                    print_fn(f"link back {pty.name}")
                # More than ``unread_limit`` bytes waiting means no one reads the port (as an
                # HC-05 without a connection): drop instead of piling up a stale backlog.
                unread = pty is not None and pty.queued() > unread_limit
                data = stream.next_bytes(due, tx_blocked=len(pending) > tx_buffer, unread=unread)
                generated += due
                if pty is not None:
                    pending += data
            if pty is not None and pending:
                written = pty.write(pending)
                pending = pending[written:]
            if duration_s is not None and generated >= int(round(duration_s * rate)):
                break
            if stop_check is not None and stop_check():
                stopped = True
                break
            time.sleep(tick_s)
        # Let the last bytes drain to a reader (bounded; not when asked to stop).
        deadline = time.monotonic() + (0.0 if stopped else 1.0)
        while pty is not None and pending and time.monotonic() < deadline:
            pending = pending[pty.write(pending):]
            time.sleep(0.01)
        # Wait (bounded) until the reader has taken what is in the kernel's buffer. Bytes pass
        # through the tty flip buffer asynchronously, so "empty" must hold for a while.
        drain_deadline = time.monotonic() + (0.0 if stopped else 1.5)
        empty_since = None
        while pty is not None and time.monotonic() < drain_deadline:
            if pty.queued():
                empty_since = None
            elif empty_since is None:
                empty_since = time.monotonic()
            elif time.monotonic() - empty_since > 0.15:
                break
            time.sleep(0.01)
    finally:
        if pty is not None:
            pty.close()
    return stream.counters


# -- the demo recording -------------------------------------------------------------------------
#: The paper's test plan (section III.C): 20, 30, 40 km/h × 2 runs of 700 m.
DEMO_PLAN = ((20.0, 1), (20.0, 2), (30.0, 1), (30.0, 2), (40.0, 1), (40.0, 2))


def make_demo(folder: str | Path, seed: int = 2026, rate_hz: int = DEFAULT_RATE_HZ,
              road_class: str = "C", compress: bool = True, idle_s: float = 3.0) -> Path:
    """Build the demo recording: the paper's full test plan driven by the virtual tuk-tuk.

    Six laps of 700 m back to back (126, 84, 84... s: 700 m / speed), preceded and followed
    by ``idle_s`` standing; every segment of the campus loop marked at the moment the
    vehicle enters it (plus a human's 0.2–0.6 s reaction, seeded). The folder holds
    ``manifest.json``, ``raw.bin.xz`` (the firmware's bytes) and ``samples.csv.xz``; with
    ``compress=False`` plain ``raw.bin`` and ``samples.csv``. Same seed, same bytes.
    """
    from tuktuk_tui.device.decoder import FrameDecoder, SampleBlock
    from tuktuk_tui.recording.session import CSV_HEADER, RAW, SAMPLES, Session, write_samples_csv

    folder = Path(folder)
    ours = {RAW, SAMPLES, "manifest.json", "README.md"} | {
        base + ext for base in (RAW, SAMPLES) for ext in (".gz", ".xz")}
    if folder.exists():
        others = set(os.listdir(folder)) - ours
        if others:
            raise InputError(f"{folder} holds other files ({', '.join(sorted(others))}); "
                             "remove them or choose another folder")
        for name in os.listdir(folder):
            os.unlink(folder / name)
        folder.rmdir()
    tuk = VirtualTukTuk(0.0, road_class, seed, rate_hz)
    stream = FirmwareStream(tuk)
    rng = np.random.default_rng([seed, 2631])
    chunks = [stream.next_bytes(int(idle_s * rate_hz))]
    laps = []
    for speed, run in DEMO_PLAN:
        tuk.speed_kmh = speed
        t_start_k = stream._k
        lap_s = 700.0 / (speed / 3.6)
        n = int(round(lap_s * rate_hz))
        chunks.append(stream.next_bytes(n))
        laps.append((speed, run, t_start_k, t_start_k + n))
    tuk.speed_kmh = 0.0
    chunks.append(stream.next_bytes(int(idle_s * rate_hz)))
    raw = b"".join(chunks)
    decoder = FrameDecoder()
    block: SampleBlock = decoder.feed(raw)
    t_of = lambda k: (stream.start_us + k * stream.period_us) / 1e6  # noqa: E731
    session = Session.create(
        folder.parent, "demo-paper-plan", vehicle="tuk-tuk (virtual)", folder=folder.name,
        created="2026-01-05T09:00:00Z", port="virtual",
        device=decoder.config.as_dict() if decoder.config else {},
        notes=("Made by the virtual tuk-tuk (python -m tuktuk_tui.sim.virtual --make-demo DIR "
               f"--seed {seed}): quarter car preset {tuk.params.name}, ISO 8608 class "
               f"{road_class} road on a 700 m campus loop, MPU-6050 noise/bias/quantisation. "
               "Not measured data."),
        test_plan=[{"speed_kmh": s, "run": r, "distance_m": 700.0} for s, r in DEMO_PLAN],
        record=False,
    )
    for speed, run, k0, k1 in laps:
        lap_id = session.start_lap(speed, run, t_of(k0), distance_m=700.0)
        v = speed / 3.6
        for feature in tuk.route:
            t_mark = t_of(k0) + feature.start_m / v + (rng.uniform(0.2, 0.6) if feature.start_m
                                                       else 0.0)
            session.mark_segment(feature.name, round(t_mark, 3))
        session.end_lap(t_of(k1))
        del lap_id
    # xz (stdlib lzma) keeps both files of the full 250 Hz plan under 5 MB (about 4.1 MB;
    # gzip makes 6 MB, plain files 12.9 MB). The session reads .xz transparently.
    opener = (lambda p: lzma.open(p, "wb", preset=9)) if compress else (lambda p: open(p, "wb"))
    suffix = ".xz" if compress else ""
    with opener(session.path / (RAW + suffix)) as fh:
        fh.write(raw)
    import io

    text = io.StringIO()
    text.write(CSV_HEADER + "\n")
    write_samples_csv(text, block)
    with opener(session.path / (SAMPLES + suffix)) as fh:
        fh.write(text.getvalue().encode())
    (session.path / "README.md").write_text(_DEMO_README.format(seed=seed, rate=rate_hz,
                                                                road=road_class,
                                                                preset=tuk.params.name))
    session.update(
        status="closed", files={"raw": RAW + suffix, "samples": SAMPLES + suffix},
        t_first=float(block.t[0]), t_last=float(block.t[-1]), frames=len(block),
        stats=decoder.stats.as_dict(), generator={
            "tool": "tuktuk_tui.sim.virtual.make_demo", "seed": seed, "rate_hz": rate_hz,
            "road_class": road_class, "preset": tuk.params.name, "idle_s": idle_s,
            "route": [{"name": f.name, "start_m": round(f.start_m, 3),
                       "length_m": round(f.length_m, 3)} for f in tuk.route],
        })
    return session.path


_DEMO_README = """# demo-paper-plan: the paper's test plan, driven by the virtual tuk-tuk

Not measured data. Six laps of the 700 m campus loop (paper section III.C): 20, 30 and
40 km/h, two runs each (126, 84 and 63 s), back to back, with 3 s standing before and after;
each lap's 16 segments (4 left curves, 1 right curve, 3 uphill turns, straights) marked as
the vehicle enters them, plus a 0.2-0.6 s human reaction.

Model: quarter car preset `{preset}` (analysis.parameters), ISO 8608 class {road} road on the
loop, two MPU-6050 at {rate} Hz, ±4 g (bias, gain error, 400 ug/sqrt(Hz) noise, quantisation),
framed exactly as the firmware frames it.

Files: `manifest.json` (laps, segments, device settings), `raw.bin.xz` (the byte stream) and
`samples.csv.xz` (decoded, m/s²). xz keeps the full 250 Hz plan at about 4.1 MB (plain: 12.9
MB; gzip: 6 MB); tuktuk reads the compressed files transparently, and
`tuktuk export recordings/demo-paper-plan --out demo.csv` writes a plain CSV.

Regenerate (byte for byte): `python -m tuktuk_tui.sim.virtual --make-demo recordings/demo-paper-plan --seed {seed}`
"""


def _main(argv: Sequence[str] | None = None) -> int:
    import argparse

    parser = argparse.ArgumentParser(prog="python -m tuktuk_tui.sim.virtual",
                                     description="Regenerate the demo recording.")
    parser.add_argument("--make-demo", metavar="DIR", required=True,
                        help="folder to (re)create, e.g. recordings/demo-paper-plan")
    parser.add_argument("--seed", type=int, default=2026)
    parser.add_argument("--plain", action="store_true", help="uncompressed raw.bin/samples.csv")
    args = parser.parse_args(argv)
    path = make_demo(args.make_demo, seed=args.seed, compress=not args.plain)
    size = sum(f.stat().st_size for f in path.iterdir())
    print(f"{path}: {size / 1e6:.2f} MB")
    return 0


if __name__ == "__main__":  # pragma: no cover
    sys.exit(_main())
