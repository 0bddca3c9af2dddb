"""Write ``vectors.json``: protocol test vectors shared by the C firmware and the Python side.

The inputs are edge cases (wrapping counters, extreme counts, zero bytes that COBS must
encode, every flag) plus seeded random cases; the expected wire bytes come from the Python
encoders of ``tuktuk_tui.device.protocol`` (the acquisition owner's implementation), so the C code is
checked against an independent implementation. ``tests/firmware/test_firmware_protocol.py``
checks the C host build, the Python encoders and the decoder against this file.

Run: ``.venv/bin/python firmware/protocol/make_vectors.py`` (rewrites the file).
"""

from __future__ import annotations

import json
import random
from pathlib import Path

from tuktuk_tui.device import protocol as P
from tuktuk_tui.device.sensor_frame import SensorConfig, encode_sensor_frame

__all__ = ["build_vectors", "main"]

_OUT = Path(__file__).with_name("vectors.json")
#: Sensor-frame fields in wire order (the host tool's "sensor" command takes them so).
_SENSOR_FIELDS = ("index", "addr", "whoami", "part", "range_g", "state", "smplrt_div", "config",
                  "accel_config", "accel_config2", "int_enable", "pwr_mgmt_1", "i2c_khz_10",
                  "duplicates", "saturated", "lost")


def _sensor_cases(rng: random.Random) -> list[SensorConfig]:
    """Sensor frames: a 6050 seat, a 6500 differential at 16 g with wrapped counters, a part
    that never answered, a clone left asleep, then seeded random ones."""
    sensors = [
        SensorConfig(0, 0x68, 0x68, P.PART_MPU6050, 4, 7, 0, 2, 0x08, 0, 1, 1, 10, 0, 0, 0),
        SensorConfig(1, 0x69, 0x70, P.PART_MPU6500, 16, 7, 0, 2, 0x18, 2, 1, 1, 10, 65535,
                       256, 1),
        SensorConfig(1, 0x69, 0x00, P.PART_MPU6050, 8, 0, 0, 0, 0, 0, 0, 0, 40, 0, 0, 0),
        SensorConfig(0, 0x68, 0x98, P.PART_MPU6050, 2, 5, 3, 2, 0x00, 0, 1, 0x40, 10, 9, 0, 3),
    ]
    for _ in range(8):
        sensors.append(SensorConfig(
            rng.randrange(2), rng.choice([0x68, 0x69]), rng.randrange(256), rng.randrange(2),
            rng.choice(P.RANGES_G), rng.randrange(8), *(rng.randrange(256) for _ in range(7)),
            *(rng.randrange(65536) for _ in range(3))))
    return sensors


def build_vectors(seed: int = 20261212) -> dict:
    """All vectors as a JSON-ready dict (deterministic for a seed)."""
    rng = random.Random(seed)
    samples = [
        (0, 0, (0, 0, 0), (0, 0, 0), 0),
        (1, 4000, (0, 0, 8192), (0, 0, 8192), 3),
        (65535, 0xFFFFFFFF, (-32768, 32767, -1), (256, -256, 1), 0x3F),
        (256, 256, (0x0100, 0x0001, 0x7F00), (-32768, 0, 32767), 0x10),
        (0x1234, 0x00010000, (-1524, 312, 16020), (820, -96, 16210), 0x21),
        (77, 1_000_000, (32767, 0, 8192), (-32768, 100, 2048), 0x83),  # saturated
        (78, 1_004_000, (1, 2, 3), (4, 5, 6), 0x43),                   # a duplicate sample
        (79, 1_008_000, (0, 0, 0), (0, 0, 0), 0xFF),                   # every flag
    ]
    for _ in range(40):
        samples.append(
            (
                rng.randrange(65536),
                rng.randrange(2**32),
                tuple(rng.randrange(-32768, 32768) for _ in range(3)),
                tuple(rng.choice([0, rng.randrange(-32768, 32768)]) for _ in range(3)),
                rng.randrange(64),
            )
        )
    configs = [
        (0, 51448, 250, 4, 2, 3, (1, 0, 0), 0x68, 0x68, 0),
        (65535, 0xFFFFFFFF, 333, 2, 0, 2, (1, 2, 3), 0x98, 0x00, 65535),
        (500, 2_000_000, 480, 16, 6, 1, (0, 0, 0), 0x00, 0x72, 256),
        (12, 1, 100, 8, 3, 9, (255, 255, 255), 0x68, 0x98, 1),
    ]
    texts = [
        "a",
        "tuktuk fw 1.0.0 rate 250 Hz range 4 g dlpf 2",
        "diff 0x69 WHO_AM_I 0x98: clone? continuing",
        "i2c timeout (bus stuck?): Wire reset",
        "x" * 64,
        "".join(chr(rng.randrange(32, 127)) for _ in range(37)),
        "tuktuk fw 1.1.0 250 Hz seat 4 g diff 16 g dlpf 2",
        "diff 0x69 stopped sampling (reset?): re-init",
    ]
    sensors = _sensor_cases(rng)  # drawn after the texts: the older vectors stay as they were
    crc_inputs = [b"123456789", b"", b"\x00", b"\xff" * 20, bytes(range(1, 40))]
    cobs_cases = [  # (input, expected): the worked examples of Cheshire & Baker's COBS paper
        (b"\x00", b"\x01\x01"),
        (b"\x00\x00", b"\x01\x01\x01"),
        (b"\x11\x22\x00\x33", b"\x03\x11\x22\x02\x33"),
        (b"\x11\x22\x33\x44", b"\x05\x11\x22\x33\x44"),
        (b"\x11\x00\x00\x00", b"\x02\x11\x01\x01\x01"),
    ]
    out: dict = {
        "about": "tuktuk wire-protocol vectors; expected bytes from tuktuk_tui.device.protocol "
        "(make_vectors.py). CRC-16/MCRF4XX check('123456789') = 0x6F91.",
        "crc": [{"data": d.hex(), "crc": f"{P.crc16_mcrf4xx(d):04x}"} for d in crc_inputs],
        "cobs": [{"data": d.hex(), "encoded": e.hex()} for d, e in cobs_cases],
        "sample": [],
        "config": [],
        "text": [],
        "sensor": [],
    }
    for seq, t_us, seat, diff, flags in samples:
        wire = P.encode_sample_frame(seq, t_us, seat, diff, flags)
        out["sample"].append(
            {"seq": seq, "t_us": t_us, "seat": list(seat), "diff": list(diff), "flags": flags,
             "wire": wire.hex()}
        )
    for seq, t_us, rate, rng_g, dlpf, div, fw, ws, wd, drop in configs:
        wire = P.encode_config_frame(seq, t_us, rate, rng_g, dlpf, div, fw, ws, wd, drop)
        out["config"].append(
            {"seq": seq, "t_us": t_us, "rate_hz": rate, "range_g": rng_g, "dlpf_cfg": dlpf,
             "smplrt_div": div, "fw": list(fw), "whoami_seat": ws, "whoami_diff": wd,
             "tx_dropped_total": drop, "wire": wire.hex()}
        )
    for sensor in sensors:
        entry = {f: getattr(sensor, f) for f in _SENSOR_FIELDS}
        entry["wire"] = encode_sensor_frame(sensor).hex()
        out["sensor"].append(entry)
    for text in texts:
        out["text"].append({"text": text, "wire": P.encode_text_frame(text).hex()})
    return out


def main() -> None:
    """Rewrite vectors.json beside this script."""
    _OUT.write_text(json.dumps(build_vectors(), indent=1) + "\n")
    print(f"wrote {_OUT}")


if __name__ == "__main__":
    main()
