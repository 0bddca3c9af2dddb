"""The virtual tuk-tuk: a quarter car on an ISO 8608 road, sensed like two MPU-6050.

:class:`VirtualTukTuk` drives the models of ``analysis``: the ``field-soft``
field-consistent preset by default (k_s ≈ 18.2 kN/m, k_t ≈ 104.3 kN/m, m_s = 350 kg,
m_u = 35 kg, ξs = 0.35: the undamped frequencies are the measured 1.058 / 9.428 Hz of the
paper's section 2) over a random road of ISO 8608 class C laid along a 700 m campus loop (so
every lap sees the same road, as on the real route), with curves (lateral v²/R), uphill turns
(a gravity component on x) and the straights between them. The road goes down to 0.05 m
wavelengths (ISO 8608's n^-2 law to 20 cycle/m) and the tyre follows it through its contact
patch: the profile averaged over :data:`TYRE_PATCH_M` (:func:`analysis.road.contact_patch_filter`),
so the wheel input falls off above about 0.6/L cycle/m as a tyre's does, not at a band edge.
The sensor model adds what an
MPU-6050 adds: bias within the zero-g tolerance, ±1 % gain error, 400 µg/√Hz noise over the
94 Hz DLPF band, quantisation to the full-scale range and saturation at int16.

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

from typing import Sequence

import numpy as np

from tuktuk_tui.device.protocol import (DEFAULT_RATE_HZ, FLAG_DIFF_OK, FLAG_SEAT_OK, G0, RANGES_G,
                                        lsb_per_g)
from tuktuk_tui.errors import InputError
from tuktuk_tui.sim.course import RouteFeature, campus_route, ramped
from tuktuk_tui.sim.rates import (DEFAULT_DLPF_CFG, DEFAULT_RANGE_G, DLPF_BANDWIDTH_HZ,
                                  GYRO_RATE_HZ, check_rate)

__all__ = ["VirtualTukTuk", "raw_counts", "NOISE_DENSITY_G", "TYRE_PATCH_M", "ROUTE_DX_M"]

#: MPU-6050 accelerometer noise density, PS-MPU-6000A 6.2.
NOISE_DENSITY_G = 400e-6
#: Road profile spacing along the loop, m: 5 samples per 0.05 m wavelength, fine enough that
#: the linear interpolation between them loses < 4 % of the amplitude up to 10 cycle/m.
ROUTE_DX_M = 0.01
#: Tyre contact patch length, m. About 0.1 m for a tuk-tuk's 4.00-8 tyre: the contact area is
#: about the wheel load over the inflation pressure (3.8 kN over about 3.5 bar ≈ 0.011 m²,
#: the mean contact pressure ≈ the inflation pressure) on a tread about 0.1 m wide.
TYRE_PATCH_M = 0.10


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
    patch_length_m : float
        Tyre contact patch length over which the road is enveloped, m (0 = point contact).
    """

    def __init__(self, speed_kmh: float = 30.0, road_class: str = "C", seed: int = 0,
                 rate_hz: int = DEFAULT_RATE_HZ, range_g: int = DEFAULT_RANGE_G,
                 preset: str = "field-soft", route_length_m: float = 700.0,
                 dlpf_cfg: int = DEFAULT_DLPF_CFG, route: Sequence[RouteFeature] | None = None,
                 patch_length_m: float = TYRE_PATCH_M):
        from analysis.parameters import quarter_car_preset
        from analysis.quarter_car import simulate
        from analysis.road import N_MAX_SHORT, contact_patch_filter, iso8608_profile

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
        # (Gz(f) = Gd(f/v)/v with v = 1), sampled every ROUTE_DX_M; it wraps without a step.
        road = iso8608_profile(road_class, 3.6, self.route_length_m, 1.0 / ROUTE_DX_M,
                               seed=self.seed, n_max=N_MAX_SHORT)
        self.patch_length_m = float(patch_length_m)
        #: The road surface along the loop (m, every ROUTE_DX_M) and what the tyre follows of
        #: it: the surface averaged over the contact patch.
        self.road_surface = road.z
        self.wheel_input = contact_patch_filter(road.z, ROUTE_DX_M, self.patch_length_m)
        self._road = np.append(self.wheel_input, self.wheel_input[0])
        self._road_x = np.arange(self._road.size) * ROUTE_DX_M
        self._curv = ramped(self.route, "curvature")
        self._grade = ramped(self.route, "grade")
        rng = np.random.default_rng([self.seed, 8608])
        # Sensor errors within the MPU-6050's tolerances (PS-MPU-6000A 6.2: zero-g x/y
        # ±50 mg, z ±80 mg, sensitivity ±3 %), drawn at a third of the limits: a typical
        # part, not a worst one.
        tol = np.array([0.050, 0.050, 0.080] * 2) * G0
        self.bias = rng.uniform(-1, 1, 6) * tol / 3
        self.gain = 1 + rng.uniform(-0.01, 0.01, 6)
        self._noise_rng = np.random.default_rng([self.seed, 6050])
        bandwidth = min(DLPF_BANDWIDTH_HZ.get(self.dlpf_cfg, 94), self.rate_hz / 2)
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
    MPU-6050 registers.
    """
    return VirtualTukTuk(speed_kmh, road_class, seed, rate_hz, range_g, preset).counts(n)
