"""The tuktuk wire protocol: frame layout, CRC-16/MCRF4XX, COBS framing, encoders.

Every frame on the wire is ``COBS(payload + crc16_le(payload)) + b"\\x00"``: COBS makes 0x00 a
delimiter no payload contains, so a reader re-locks on the next frame after any damage; the
fixed 24 bytes of a sample frame at 250 Hz use 52 % of the 115200-baud line. Fields are
little-endian.

Sample frame (type 0x01, 20-byte payload, 22 bytes with CRC, 24 on the wire)::

    [0] type u8 = 0x01   [1] seq u16   [3] t_us u32   [7] seat ax, ay, az i16
    [13] diff ax, ay, az i16   [19] flags u8   [20] crc u16

Config frame (type 0x02, 20-byte payload)::

    [0] 0x02  [1] seq u16 (seq of the next sample)  [3] t_us u32  [7] rate_hz u16
    [9] range_g u8  [10] dlpf_cfg u8  [11] smplrt_div u8  [12..14] fw major/minor/patch
    [15] protocol_version u8  [16] whoami_seat u8  [17] whoami_diff u8
    [18] tx_dropped_total u16   [20] crc u16

Text frame (type 0x03): ``[0] 0x03`` then 1..64 ASCII bytes, then the CRC.

Sensor frame (type 0x04, 20-byte payload; one per sensor, just before each config frame)::

    [0] 0x04  [1] index u8 (0 seat, 1 differential)  [2] addr u8  [3] whoami u8
    [4] part u8 (PART_*)  [5] range_g u8 (this sensor's full scale)  [6] state u8 (SENSOR_*)
    [7] smplrt_div [8] config [9] accel_config [10] accel_config2 [11] int_enable
    [12] pwr_mgmt_1 (registers as read back after writing)  [13] I2C clock / 10 kHz
    [14] duplicates u16  [16] saturated u16  [18] lost u16 (totals, wrapping)  [20] crc u16

A config frame's ``range_g`` is the seat's; the differential's may differ and is in its
sensor frame (parsed by :mod:`tuktuk_tui.device.sensor_frame`).

The CRC is CRC-16/MCRF4XX: polynomial 0x1021 reflected (0x8408), init 0xFFFF, no final xor,
the AVR ``_crc_ccitt_update``; ``crc16_mcrf4xx(b"123456789") == 0x6F91``. It is *not*
``binascii.crc_hqx`` (that is CRC-16/XMODEM).

Examples
--------
>>> hex(crc16_mcrf4xx(b"123456789"))
'0x6f91'
>>> frame = encode_sample_frame(7, 1000, (0, 0, 16384), (0, 0, 16384), FLAG_SEAT_OK | FLAG_DIFF_OK)
>>> len(frame), frame[-1]
(24, 0)
"""

from __future__ import annotations

import struct
from dataclasses import dataclass
from typing import Sequence

import numpy as np

__all__ = [
    "G0",
    "FRAME_SAMPLE",
    "FRAME_CONFIG",
    "FRAME_TEXT",
    "PROTOCOL_VERSION",
    "PAYLOAD_LEN",
    "FRAME_LEN",
    "ENCODED_LEN",
    "WIRE_LEN",
    "TEXT_MAX",
    "FLAG_SEAT_OK",
    "FLAG_DIFF_OK",
    "FLAG_SEAT_FIFO_OVERFLOW",
    "FLAG_DIFF_FIFO_OVERFLOW",
    "FLAG_TX_DROPPED",
    "FLAG_I2C_TIMEOUT",
    "FLAG_DUPLICATE",
    "FLAG_SATURATED",
    "FRAME_SENSOR",
    "PART_MPU6050",
    "PART_MPU6500",
    "SENSOR_OK",
    "SENSOR_READBACK_OK",
    "SENSOR_DATA_RDY",
    "RANGES_G",
    "WHOAMI_MPU6050",
    "ADDRESS_SEAT",
    "ADDRESS_DIFF",
    "BAUD_RATE",
    "LINE_RATE_BPS",
    "DEFAULT_RATE_HZ",
    "CRC_TABLE",
    "SAMPLE_DTYPE",
    "DeviceConfig",
    "crc16_mcrf4xx",
    "crc16_rows",
    "cobs_encode",
    "cobs_decode",
    "lsb_per_g",
    "counts_to_ms2",
    "ms2_to_counts",
    "encode_sample_frame",
    "encode_sample_frames",
    "encode_config_frame",
    "encode_text_frame",
    "parse_config_payload",
]

#: Standard gravity (m/s²), ISO 80000-3.
G0 = 9.80665

FRAME_SAMPLE = 0x01
FRAME_CONFIG = 0x02
FRAME_TEXT = 0x03
PROTOCOL_VERSION = 1

#: Payload length of sample and config frames (bytes, without CRC).
PAYLOAD_LEN = 20
#: Payload + CRC.
FRAME_LEN = PAYLOAD_LEN + 2
#: COBS-encoded length of a 22-byte frame: always one overhead byte (22 < 254).
ENCODED_LEN = FRAME_LEN + 1
#: On the wire, with the 0x00 delimiter.
WIRE_LEN = ENCODED_LEN + 1
#: Longest text in a text frame (bytes).
TEXT_MAX = 64

FLAG_SEAT_OK = 1 << 0
FLAG_DIFF_OK = 1 << 1
FLAG_SEAT_FIFO_OVERFLOW = 1 << 2
FLAG_DIFF_FIFO_OVERFLOW = 1 << 3
FLAG_TX_DROPPED = 1 << 4
FLAG_I2C_TIMEOUT = 1 << 5
#: A sensor's data registers were not updated since the previous read (INT_STATUS.DATA_RDY
#: clear): its values repeat the previous sample.
FLAG_DUPLICATE = 1 << 6
#: An axis of a sensor read its full-scale count (-32768 or 32767): clipped.
FLAG_SATURATED = 1 << 7

FRAME_SENSOR = 0x04
#: Register maps (sensor frame byte 4): where the accelerometer filter lives.
PART_MPU6050 = 0  # CONFIG 0x1A (RM-MPU-6000A 4.3)
PART_MPU6500 = 1  # ACCEL_CONFIG2 0x1D (WHO_AM_I 0x70 family, RM-MPU-6500 4.7)
#: Sensor frame state bits (byte 6).
SENSOR_OK = 1 << 0
SENSOR_READBACK_OK = 1 << 1
SENSOR_DATA_RDY = 1 << 2

#: Accelerometer full-scale settings (ACCEL_CONFIG 0x1C bits 4:3), RM-MPU-6000A 4.5.
RANGES_G = (2, 4, 8, 16)
WHOAMI_MPU6050 = 0x68
ADDRESS_SEAT = 0x68
ADDRESS_DIFF = 0x69
BAUD_RATE = 115200
#: 115200 baud 8N1 = 10 bits per byte.
LINE_RATE_BPS = BAUD_RATE // 10
#: The firmware's sample rate when nothing else is known (TT_RATE_HZ in the sketch; SMPLRT_DIV
#: 3 at the 1 kHz gyro rate). Every default rate on the host side is this one.
DEFAULT_RATE_HZ = 250

_SAMPLE_STRUCT = struct.Struct("<BHI6hB")
_CONFIG_STRUCT = struct.Struct("<BHIHBBBBBBBBBH")
assert _SAMPLE_STRUCT.size == PAYLOAD_LEN and _CONFIG_STRUCT.size == PAYLOAD_LEN

#: A numpy dtype matching the sample payload, for vectorised parsing.
SAMPLE_DTYPE = np.dtype(
    [("type", "u1"), ("seq", "<u2"), ("t_us", "<u4"), ("counts", "<i2", (6,)), ("flags", "u1")]
)
assert SAMPLE_DTYPE.itemsize == PAYLOAD_LEN


def _make_table() -> np.ndarray:
    table = np.zeros(256, dtype=np.uint16)
    for i in range(256):
        crc = i
        for _ in range(8):
            crc = (crc >> 1) ^ 0x8408 if crc & 1 else crc >> 1
        table[i] = crc
    return table


#: Byte-wise lookup table of the reflected polynomial 0x8408.
CRC_TABLE = _make_table()
_CRC_TABLE_LIST = CRC_TABLE.tolist()


def crc16_mcrf4xx(data: bytes | bytearray | memoryview, crc: int = 0xFFFF) -> int:
    """CRC-16/MCRF4XX of ``data`` (poly 0x8408 reflected, init 0xFFFF, no xorout).

    Parameters
    ----------
    data : bytes-like
        The bytes to check.
    crc : int
        Running value, to continue a CRC over several pieces.

    Examples
    --------
    >>> crc16_mcrf4xx(b"123456789") == 0x6F91
    True
    """
    table = _CRC_TABLE_LIST
    for byte in bytes(data):
        crc = (crc >> 8) ^ table[(crc ^ byte) & 0xFF]
    return crc


_CRC_TABLE16: np.ndarray | None = None


def _table16() -> np.ndarray:
    """CRC of two bytes at once: for a 16-bit reflected CRC, feeding the little-endian word
    w gives crc' = T16[crc ^ w], T16[x] = the register after two zero bytes from x."""
    global _CRC_TABLE16
    if _CRC_TABLE16 is None:
        x = np.arange(65536, dtype=np.uint32)
        for _ in range(2):
            x = (x >> 8) ^ CRC_TABLE[x & 0xFF].astype(np.uint32)
        _CRC_TABLE16 = x.astype(np.uint16)
    return _CRC_TABLE16


def crc16_rows(rows: np.ndarray) -> np.ndarray:
    """CRC-16/MCRF4XX of every row of a ``(n, L)`` uint8 array, vectorised over rows.

    Two bytes per step through a 65536-entry table, for all rows at once: L/2 numpy
    operations instead of n*L Python steps. A handful of rows go through the scalar loop,
    which is faster than numpy's per-call overhead.
    """
    rows = np.asarray(rows, dtype=np.uint8)
    n, length = rows.shape
    if n <= 16:
        return np.array([crc16_mcrf4xx(r.tobytes()) for r in rows], dtype=np.uint16)
    table16 = _table16()
    crc = np.full(n, 0xFFFF, dtype=np.uint16)
    even = length - length % 2
    if even:
        words = np.ascontiguousarray(rows[:, :even]).view("<u2")
        for j in range(even // 2):
            crc = table16[crc ^ words[:, j]]
    if length % 2:
        crc = (crc >> 8) ^ CRC_TABLE[(crc ^ rows[:, -1]) & 0xFF]
    return crc


def cobs_encode(data: bytes | bytearray) -> bytes:
    """COBS-encode ``data`` (without the trailing 0x00 delimiter).

    Examples
    --------
    >>> cobs_encode(b"\\x11\\x00\\x22")
    b'\\x02\\x11\\x02"'
    """
    out = bytearray()
    block = bytearray()
    for byte in bytes(data):
        if byte == 0:
            out.append(len(block) + 1)
            out += block
            block.clear()
        else:
            block.append(byte)
            if len(block) == 254:
                out.append(255)
                out += block
                block.clear()
    out.append(len(block) + 1)
    out += block
    return bytes(out)


def cobs_decode(data: bytes | bytearray) -> bytes:
    """Decode one COBS block (without its 0x00 delimiter); raise ``ValueError`` if malformed.

    Examples
    --------
    >>> cobs_decode(cobs_encode(b"\\x00\\x01\\x00"))
    b'\\x00\\x01\\x00'
    """
    data = bytes(data)
    out = bytearray()
    i = 0
    n = len(data)
    while i < n:
        code = data[i]
        if code == 0:
            raise ValueError("COBS block contains a zero byte")
        end = i + code
        if end > n:
            raise ValueError("COBS code points past the end of the block")
        chunk = data[i + 1 : end]
        if 0 in chunk:
            raise ValueError("COBS block contains a zero byte")
        out += chunk
        i = end
        if code != 255 and i < n:
            out.append(0)
    return bytes(out)


def lsb_per_g(range_g: int) -> float:
    """Counts per g at a full-scale range: 32768 / range_g (16384 at ±2 g)."""
    if range_g not in RANGES_G:
        raise ValueError(f"range_g must be one of {RANGES_G}, not {range_g}")
    return 32768.0 / range_g


def counts_to_ms2(counts: np.ndarray, range_g: int) -> np.ndarray:
    """Raw accelerometer counts to m/s²: counts / (32768 / range_g) * g0."""
    return np.asarray(counts, dtype=np.float64) * (G0 / lsb_per_g(range_g))


def ms2_to_counts(accel: np.ndarray, range_g: int) -> np.ndarray:
    """m/s² to raw int16 counts, rounded and clipped to the int16 range (sensor saturation)."""
    counts = np.rint(np.asarray(accel, dtype=np.float64) * (lsb_per_g(range_g) / G0))
    return np.clip(counts, -32768, 32767).astype(np.int16)


def _frame(payload: bytes) -> bytes:
    crc = crc16_mcrf4xx(payload)
    return cobs_encode(payload + struct.pack("<H", crc)) + b"\x00"


def encode_sample_frame(
    seq: int,
    t_us: int,
    seat: Sequence[int],
    diff: Sequence[int],
    flags: int = FLAG_SEAT_OK | FLAG_DIFF_OK,
) -> bytes:
    """One sample frame exactly as the firmware sends it (24 bytes, delimiter included).

    ``seq`` and ``t_us`` are wrapped to u16/u32 here, as on the device; ``seat`` and ``diff``
    are raw int16 counts (x, y, z).
    """
    payload = _SAMPLE_STRUCT.pack(
        FRAME_SAMPLE, seq & 0xFFFF, t_us & 0xFFFFFFFF, *(int(v) for v in seat),
        *(int(v) for v in diff), flags & 0xFF,
    )
    return _frame(payload)


def encode_sample_frames(
    seq: np.ndarray, t_us: np.ndarray, counts: np.ndarray, flags: np.ndarray | int
) -> bytes:
    """Many sample frames at once (vectorised): the byte stream of ``n`` samples.

    Parameters
    ----------
    seq, t_us : (n,) int arrays
        Sequence numbers and micros; wrapped to u16/u32 like the device's counters.
    counts : (n, 6) int16
        seat x, y, z then differential x, y, z raw counts.
    flags : (n,) uint8 or int

    Returns
    -------
    bytes
        ``n * 24`` bytes, identical to ``b"".join(encode_sample_frame(...))``.
    """
    seq = np.asarray(seq, dtype=np.int64)
    n = seq.shape[0]
    rec = np.zeros(n, dtype=SAMPLE_DTYPE)
    rec["type"] = FRAME_SAMPLE
    rec["seq"] = (seq & 0xFFFF).astype(np.uint16)
    rec["t_us"] = (np.asarray(t_us, dtype=np.int64) & 0xFFFFFFFF).astype(np.uint32)
    rec["counts"] = np.asarray(counts, dtype=np.int16).reshape(n, 6)
    rec["flags"] = np.broadcast_to(np.asarray(flags, dtype=np.uint8), (n,))
    payload = rec.view(np.uint8).reshape(n, PAYLOAD_LEN)
    crc = crc16_rows(payload)
    raw = np.empty((n, FRAME_LEN), dtype=np.uint8)
    raw[:, :PAYLOAD_LEN] = payload
    raw[:, PAYLOAD_LEN] = (crc & 0xFF).astype(np.uint8)
    raw[:, PAYLOAD_LEN + 1] = (crc >> 8).astype(np.uint8)
    return _cobs_encode_rows(raw).tobytes()


def _cobs_encode_rows(raw: np.ndarray) -> np.ndarray:
    """COBS-encode fixed 22-byte rows into 24-byte wire rows (with delimiter), vectorised.

    Each byte of the output at position i+1 is the input byte, except where the input is 0:
    there it becomes the distance to the next zero (or to the end). The leading code byte is
    the distance from the start to the first zero.
    """
    n, length = raw.shape
    out = np.zeros((n, length + 2), dtype=np.uint8)
    out[:, 1 : length + 1] = raw
    # Walk from the end: next_zero[i] = index (in the extended frame, 1-based positions) of the
    # next zero at or after input position i; the virtual zero sits at position length.
    nxt = np.full(n, length + 1, dtype=np.int16)  # position (in out) of the next code/end
    for i in range(length - 1, -1, -1):
        zero = raw[:, i] == 0
        pos = i + 1  # position of this byte in out
        out[zero, pos] = (nxt[zero] - pos).astype(np.uint8)
        nxt[zero] = pos
    out[:, 0] = nxt.astype(np.uint8)
    return out


def encode_config_frame(
    seq: int,
    t_us: int,
    rate_hz: int = DEFAULT_RATE_HZ,
    range_g: int = 2,
    dlpf_cfg: int = 2,
    smplrt_div: int = 3,
    fw_version: tuple[int, int, int] = (1, 0, 0),
    whoami_seat: int = WHOAMI_MPU6050,
    whoami_diff: int = WHOAMI_MPU6050,
    tx_dropped_total: int = 0,
    protocol_version: int = PROTOCOL_VERSION,
) -> bytes:
    """One config frame (24 bytes on the wire): rate, range, DLPF, firmware, WHO_AM_I."""
    payload = _CONFIG_STRUCT.pack(
        FRAME_CONFIG, seq & 0xFFFF, t_us & 0xFFFFFFFF, rate_hz & 0xFFFF, range_g, dlpf_cfg,
        smplrt_div, *fw_version, protocol_version, whoami_seat, whoami_diff,
        tx_dropped_total & 0xFFFF,
    )
    return _frame(payload)


def encode_text_frame(text: str | bytes) -> bytes:
    """A text frame (device messages such as "seat WHO_AM_I 0x98"), 1..64 ASCII bytes."""
    body = text.encode("ascii", "replace") if isinstance(text, str) else bytes(text)
    if not 1 <= len(body) <= TEXT_MAX:
        raise ValueError(f"text frame holds 1..{TEXT_MAX} bytes, not {len(body)}")
    return _frame(bytes([FRAME_TEXT]) + body)


@dataclass(frozen=True)
class DeviceConfig:
    """The device's settings as announced by a config frame (every 2 s of device time)."""

    seq: int
    t_us: int
    rate_hz: int
    range_g: int
    dlpf_cfg: int
    smplrt_div: int
    fw_version: tuple[int, int, int]
    protocol_version: int
    whoami_seat: int
    whoami_diff: int
    tx_dropped_total: int
    #: The latest sensor frames (seat, differential) when the firmware sends them
    #: (:class:`tuktuk_tui.device.sensor_frame.SensorConfig`).
    sensors: tuple = ()

    @property
    def range_diff_g(self) -> int:
        """The differential's full scale: its sensor frame's, else the config frame's."""
        for sensor in self.sensors:
            if sensor.index == 1:
                return sensor.range_g
        return self.range_g

    @property
    def firmware(self) -> str:
        """Firmware version as ``"major.minor.patch"``."""
        return ".".join(str(v) for v in self.fw_version)

    def as_dict(self) -> dict:
        """Plain-JSON form for a manifest."""
        return {
            "rate_hz": self.rate_hz,
            "range_g": self.range_g,
            "dlpf_cfg": self.dlpf_cfg,
            "smplrt_div": self.smplrt_div,
            "firmware": self.firmware,
            "protocol_version": self.protocol_version,
            "whoami_seat": f"0x{self.whoami_seat:02X}",
            "whoami_diff": f"0x{self.whoami_diff:02X}",
            "tx_dropped_total": self.tx_dropped_total,
            **({"range_seat_g": self.range_g, "range_diff_g": self.range_diff_g,
                "sensors": {s.name: s.as_dict() for s in self.sensors}} if self.sensors else {}),
        }


def parse_config_payload(payload: bytes) -> DeviceConfig:
    """Parse a 20-byte config payload (type byte included); ``ValueError`` if it is not one."""
    if len(payload) != PAYLOAD_LEN or payload[0] != FRAME_CONFIG:
        raise ValueError("not a config payload")
    (_, seq, t_us, rate, rng, dlpf, div, ma, mi, pa, proto, ws, wd, drop) = _CONFIG_STRUCT.unpack(
        payload
    )
    if rng not in RANGES_G:
        raise ValueError(f"config frame announces range {rng} g, not one of {RANGES_G}")
    return DeviceConfig(seq, t_us, rate, rng, dlpf, div, (ma, mi, pa), proto, ws, wd, drop)
