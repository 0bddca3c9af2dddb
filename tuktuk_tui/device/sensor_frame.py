"""The sensor frame (type 0x04): one sensor's part, range and registers as read back.

The firmware sends one per sensor just before each config frame (at start and every 2 s):
which register map the part has (MPU-6050, or the MPU-6500 family that keeps its accelerometer
filter in ACCEL_CONFIG2), the full scale of its counts, the registers read back after they
were written, and running totals of duplicate, saturated and lost samples. Layout in
:mod:`tuktuk_tui.device.protocol`.

Examples
--------
>>> from tuktuk_tui.device.protocol import cobs_decode
>>> s = SensorConfig(1, 0x69, 0x70, PART_MPU6500, 16, 7, 0, 2, 0x18, 2, 1, 1, 10, 0, 0, 0)
>>> wire = encode_sensor_frame(s)
>>> len(wire), parse_sensor_payload(cobs_decode(wire[:-1])[:PAYLOAD_LEN]) == s
(24, True)
"""

from __future__ import annotations

import struct
from dataclasses import dataclass

from tuktuk_tui.device.protocol import (
    FRAME_SENSOR,
    PART_MPU6500,
    PAYLOAD_LEN,
    RANGES_G,
    SENSOR_DATA_RDY,
    SENSOR_OK,
    SENSOR_READBACK_OK,
    cobs_encode,
    crc16_mcrf4xx,
)

__all__ = ["SensorConfig", "encode_sensor_frame", "parse_sensor_payload"]

_SENSOR_STRUCT = struct.Struct("<BBBBBBBBBBBBBBHHH")
assert _SENSOR_STRUCT.size == PAYLOAD_LEN


@dataclass(frozen=True)
class SensorConfig:
    """One sensor as its sensor frame reports it: the part and its registers read back."""

    index: int
    addr: int
    whoami: int
    part: int
    range_g: int
    state: int
    smplrt_div: int
    config: int
    accel_config: int
    accel_config2: int
    int_enable: int
    pwr_mgmt_1: int
    i2c_khz_10: int
    duplicates: int
    saturated: int
    lost: int

    @property
    def name(self) -> str:
        """``"seat"`` or ``"diff"``."""
        return "seat" if self.index == 0 else "diff"

    def as_dict(self) -> dict:
        """Plain-JSON form for a manifest (registers as hex strings)."""
        return {
            "addr": f"0x{self.addr:02X}",
            "whoami": f"0x{self.whoami:02X}",
            "part": "MPU-6500 family" if self.part == PART_MPU6500 else "MPU-6050",
            "range_g": self.range_g,
            "ok": bool(self.state & SENSOR_OK),
            "readback_ok": bool(self.state & SENSOR_READBACK_OK),
            "duplicates_flagged": bool(self.state & SENSOR_DATA_RDY),
            "registers_read_back": {
                name: f"0x{getattr(self, name):02X}"
                for name in ("smplrt_div", "config", "accel_config", "accel_config2",
                             "int_enable", "pwr_mgmt_1")
            },
            "i2c_hz": self.i2c_khz_10 * 10_000,
            "duplicates": self.duplicates,
            "saturated": self.saturated,
            "lost": self.lost,
        }


def encode_sensor_frame(sensor: SensorConfig) -> bytes:
    """One sensor frame (24 bytes on the wire) exactly as the firmware sends it."""
    s = sensor
    payload = _SENSOR_STRUCT.pack(
        FRAME_SENSOR, s.index, s.addr, s.whoami, s.part, s.range_g, s.state, s.smplrt_div,
        s.config, s.accel_config, s.accel_config2, s.int_enable, s.pwr_mgmt_1, s.i2c_khz_10,
        s.duplicates & 0xFFFF, s.saturated & 0xFFFF, s.lost & 0xFFFF,
    )
    return cobs_encode(payload + struct.pack("<H", crc16_mcrf4xx(payload))) + b"\x00"


def parse_sensor_payload(payload: bytes) -> SensorConfig:
    """Parse a 20-byte sensor payload (type byte included); ``ValueError`` if it is not one."""
    if len(payload) != PAYLOAD_LEN or payload[0] != FRAME_SENSOR:
        raise ValueError("not a sensor payload")
    fields = _SENSOR_STRUCT.unpack(payload)[1:]
    sensor = SensorConfig(*fields)
    if sensor.index not in (0, 1) or sensor.range_g not in RANGES_G:
        raise ValueError(f"sensor frame announces sensor {sensor.index} at {sensor.range_g} g")
    return sensor
