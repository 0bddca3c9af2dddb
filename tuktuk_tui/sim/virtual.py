"""The virtual tuk-tuk's public names in one import, for callers that use several topics.

The models live by topic: :mod:`~tuktuk_tui.sim.rates` (sample rates the MPU-6050 and the line
allow), :mod:`~tuktuk_tui.sim.course` (the campus loop), :mod:`~tuktuk_tui.sim.vehicle` (quarter
car on an ISO 8608 road and the sensor model), :mod:`~tuktuk_tui.sim.faults` (dropout and
link-loss windows), :mod:`~tuktuk_tui.sim.stream` (the firmware's bytes),
:mod:`~tuktuk_tui.sim.pty` (real time on a pseudo-terminal) and :mod:`~tuktuk_tui.sim.demo`
(the shipped demo recording).
"""

from __future__ import annotations

from tuktuk_tui.sim.course import RouteFeature, campus_route
from tuktuk_tui.sim.demo import DEMO_PLAN, make_demo
from tuktuk_tui.sim.faults import Fault, parse_faults
from tuktuk_tui.sim.pty import check_link_path, point_link, run_pty
from tuktuk_tui.sim.rates import (DEFAULT_RATE_HZ, GYRO_RATE_HZ, LINE_MAX_FRAMES_S, SMPLRT_DIV_MAX,
                                  check_rate, mpu_rates, smplrt_div)
from tuktuk_tui.sim.stream import FirmwareStream, StreamCounters, write_stream
from tuktuk_tui.sim.vehicle import VirtualTukTuk, raw_counts

__all__ = [
    "RouteFeature", "campus_route", "GYRO_RATE_HZ", "SMPLRT_DIV_MAX", "LINE_MAX_FRAMES_S",
    "DEFAULT_RATE_HZ", "mpu_rates", "smplrt_div", "check_rate", "VirtualTukTuk", "raw_counts",
    "Fault", "parse_faults", "StreamCounters", "FirmwareStream", "write_stream", "run_pty",
    "check_link_path", "point_link", "make_demo", "DEMO_PLAN",
]
