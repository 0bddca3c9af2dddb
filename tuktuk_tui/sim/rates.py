"""Sample rates and settings of the firmware the virtual tuk-tuk imitates.

The MPU-6050 makes a rate of GYRO_RATE_HZ / (1 + SMPLRT_DIV) (RM-MPU-6000A 4.2, register
0x19); the 115200-baud line carries at most 480 sample frames per second. :func:`check_rate`
refuses any rate that is not both, in one line.

Examples
--------
>>> smplrt_div(DEFAULT_RATE_HZ)
3
"""

from __future__ import annotations

import numpy as np

from tuktuk_tui.device.protocol import BAUD_RATE, DEFAULT_RATE_HZ, LINE_RATE_BPS, WIRE_LEN
from tuktuk_tui.errors import InputError

__all__ = ["DEFAULT_RATE_HZ", "DEFAULT_RANGE_G", "DEFAULT_DLPF_CFG", "FW_VERSION",
           "DLPF_BANDWIDTH_HZ", "GYRO_RATE_HZ", "SMPLRT_DIV_MAX", "LINE_MAX_FRAMES_S",
           "mpu_rates", "smplrt_div", "check_rate"]

#: The firmware's defaults (the sketch's TT_ settings): ±4 g, DLPF 2 (94 Hz), fw 1.0.0; the
#: rate is :data:`tuktuk_tui.device.protocol.DEFAULT_RATE_HZ`.
DEFAULT_RANGE_G = 4
DEFAULT_DLPF_CFG = 2
FW_VERSION = (1, 0, 0)
#: Accelerometer bandwidth (Hz) of each DLPF_CFG setting, RM-MPU-6000A 4.3.
DLPF_BANDWIDTH_HZ = {0: 260, 1: 184, 2: 94, 3: 44, 4: 21, 5: 10, 6: 5}

#: The MPU-6050's sample rate is GYRO_RATE_HZ / (1 + SMPLRT_DIV) (RM-MPU-6000A 4.2, register
#: 0x19); the gyro output rate is 1 kHz with the DLPF on, and the firmware always turns it on
#: (TT_DLPF_CFG 2: 94 Hz; 8 kHz would need DLPF_CFG 0 or 7).
GYRO_RATE_HZ = 1000
#: SMPLRT_DIV is one byte: the slowest rate is 1000/256 = 3.9 Hz, the slowest whole-Hz one 4 Hz.
SMPLRT_DIV_MAX = 255
#: Sample frames per second the 115200-baud 8N1 line carries: 11,520 B/s / 24 B = 480.
LINE_MAX_FRAMES_S = LINE_RATE_BPS // WIRE_LEN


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
