"""The firmware's C protocol code (host build) against the Python side, byte for byte.

``firmware/build/tuktuk_vectors`` is ``firmware/protocol/tuktuk_protocol.c`` compiled with gcc,
the same source the sketch links. Its frames must equal ``firmware/protocol/vectors.json``
(expected bytes from ``tuktuk_tui.device.protocol``), the Python encoders must still produce those
bytes, and ``tuktuk_tui.device.decoder`` must decode the C frames back to their inputs.
"""

from __future__ import annotations

import json
import os
import random
import subprocess

import numpy as np
import pytest

from tuktuk_tui.device import protocol as P
from tuktuk_tui.device.decoder import FrameDecoder
from tuktuk_tui.device.sensor_frame import (
    SensorConfig,
    encode_sensor_frame,
    parse_sensor_payload,
)


def _run(tool, lines: list[str]) -> list[str]:
    proc = subprocess.run(
        [str(tool)], input="\n".join(lines) + "\n", capture_output=True, text=True, timeout=60
    )
    assert proc.returncode == 0, proc.stdout[-500:] + proc.stderr
    out = proc.stdout.splitlines()
    assert len(out) == len(lines)
    return out


@pytest.fixture(scope="module")
def vectors(firmware_dir) -> dict:
    return json.loads((firmware_dir / "protocol" / "vectors.json").read_text())


def _sample_line(v) -> str:
    return "sample {} {} {} {} {} {} {} {} {}".format(
        v["seq"], v["t_us"], *v["seat"], *v["diff"], v["flags"]
    )


def _config_line(v) -> str:
    return "config {} {} {} {} {} {} {} {} {} {} {} {}".format(
        v["seq"], v["t_us"], v["rate_hz"], v["range_g"], v["dlpf_cfg"], v["smplrt_div"],
        *v["fw"], v["whoami_seat"], v["whoami_diff"], v["tx_dropped_total"],
    )


#: Sensor-frame fields in wire order, as the host tool's "sensor" command takes them.
SENSOR_FIELDS = ("index", "addr", "whoami", "part", "range_g", "state", "smplrt_div", "config",
                 "accel_config", "accel_config2", "int_enable", "pwr_mgmt_1", "i2c_khz_10",
                 "duplicates", "saturated", "lost")


def _sensor_line(v) -> str:
    return "sensor " + " ".join(str(v[f]) for f in SENSOR_FIELDS)


def test_crc_check_value_of_the_spec(firmware_build):
    """CRC-16/MCRF4XX check("123456789") = 0x6F91 (its catalogue check value), from the C code."""
    assert _run(firmware_build.vectors_tool, ["crc " + b"123456789".hex()]) == ["6f91"]


def test_c_crc_and_cobs_match_the_vectors(firmware_build, vectors):
    crc = _run(firmware_build.vectors_tool, [f"crc {v['data']}" for v in vectors["crc"]])
    assert crc == [v["crc"] for v in vectors["crc"]]
    cobs = _run(firmware_build.vectors_tool, [f"cobs {v['data']}" for v in vectors["cobs"]])
    assert cobs == [v["encoded"] for v in vectors["cobs"]]


def test_c_frames_match_the_vectors_byte_for_byte(firmware_build, vectors):
    tool = firmware_build.vectors_tool
    assert _run(tool, [_sample_line(v) for v in vectors["sample"]]) == [
        v["wire"] for v in vectors["sample"]
    ]
    assert _run(tool, [_config_line(v) for v in vectors["config"]]) == [
        v["wire"] for v in vectors["config"]
    ]
    assert _run(tool, ["text " + v["text"].encode().hex() for v in vectors["text"]]) == [
        v["wire"] for v in vectors["text"]
    ]
    assert len(vectors["sensor"]) >= 10
    assert _run(tool, [_sensor_line(v) for v in vectors["sensor"]]) == [
        v["wire"] for v in vectors["sensor"]
    ]


def test_python_encoders_still_match_the_vectors(vectors):
    """If the Python side changes its bytes, this fails before the firmware and app disagree."""
    for v in vectors["sample"]:
        wire = P.encode_sample_frame(v["seq"], v["t_us"], v["seat"], v["diff"], v["flags"])
        assert wire.hex() == v["wire"]
    for v in vectors["config"]:
        wire = P.encode_config_frame(
            v["seq"], v["t_us"], v["rate_hz"], v["range_g"], v["dlpf_cfg"], v["smplrt_div"],
            tuple(v["fw"]), v["whoami_seat"], v["whoami_diff"], v["tx_dropped_total"],
        )
        assert wire.hex() == v["wire"]
    for v in vectors["text"]:
        assert P.encode_text_frame(v["text"]).hex() == v["wire"]
    for v in vectors["sensor"]:
        sensor = SensorConfig(*(v[f] for f in SENSOR_FIELDS))
        assert encode_sensor_frame(sensor).hex() == v["wire"]
        payload = P.cobs_decode(bytes.fromhex(v["wire"])[:-1])[: P.PAYLOAD_LEN]
        assert parse_sensor_payload(payload) == sensor
    for v in vectors["crc"]:
        assert f"{P.crc16_mcrf4xx(bytes.fromhex(v['data'])):04x}" == v["crc"]
    for v in vectors["cobs"]:
        assert P.cobs_encode(bytes.fromhex(v["data"])).hex() == v["encoded"]


def test_random_frames_c_equals_python_and_the_decoder_reads_them_back(firmware_build):
    """3000 seeded random samples in one stream (consecutive seq, wrapping micros): the C bytes
    equal the Python encoders', and the decoder returns every input exactly."""
    rng = random.Random(7)
    n = 3000
    seq0, t0 = 65000, 2**32 - 3_000_000  # both counters wrap inside the stream
    counts = np.array(
        [[rng.choice([0, 256, -256, -32768, 32767, rng.randrange(-32768, 32768)])
          for _ in range(6)] for _ in range(n)], dtype=np.int16,
    )
    flags = np.array([rng.randrange(64) for _ in range(n)], dtype=np.uint8)
    t_us = [(t0 + 4000 * k + rng.randrange(8)) & 0xFFFFFFFF for k in range(n)]
    lines = [_config_line({
        "seq": seq0, "t_us": t0 - 100, "rate_hz": 250, "range_g": 8, "dlpf_cfg": 2,
        "smplrt_div": 3, "fw": [1, 0, 0], "whoami_seat": 0x68, "whoami_diff": 0x68,
        "tx_dropped_total": 0})]
    for k in range(n):
        lines.append("sample {} {} {} {} {} {} {} {} {}".format(
            (seq0 + k) & 0xFFFF, t_us[k], *counts[k].tolist(), int(flags[k])))
    out = _run(firmware_build.vectors_tool, lines)
    stream = b"".join(bytes.fromhex(h) for h in out)
    python = P.encode_config_frame(seq0, t0 - 100, 250, 8, 2, 3) + b"".join(
        P.encode_sample_frame(seq0 + k, t_us[k], counts[k, :3], counts[k, 3:], int(flags[k]))
        for k in range(n)
    )
    assert stream == python

    dec = FrameDecoder()
    blocks = [dec.feed(stream[i : i + 97]) for i in range(0, len(stream), 97)]
    block = type(blocks[0]).concat(blocks)
    assert len(block) == n
    assert dec.config is not None and dec.config.range_g == 8
    np.testing.assert_array_equal(block.counts, counts)
    np.testing.assert_array_equal(block.flags, flags)
    np.testing.assert_array_equal(np.diff(block.seq), np.ones(n - 1))
    # Scaling from the config frame: counts / (32768 / 8) * g0, exactly.
    np.testing.assert_allclose(block.seat, counts[:, :3] / 4096.0 * P.G0, rtol=0, atol=1e-12)
    np.testing.assert_allclose(np.diff(block.t), np.diff(np.array(t_us, dtype=np.int64)
                                                         + (np.array(t_us) < t0) * 2**32) * 1e-6,
                               atol=1e-9)
    assert dec.stats.crc_errors == dec.stats.length_errors == dec.stats.bytes_discarded == 0


def test_sensor_frames_give_the_differential_its_own_range(firmware_build):
    """C sensor frames before a config frame (as the firmware sends them): the decoder keeps
    them with the config, scales the seat by the config's range and the differential by its
    sensor frame's, counts the duplicate and saturated flags, and puts it all in as_dict()."""
    seat = {"index": 0, "addr": 0x68, "whoami": 0x68, "part": 0, "range_g": 4, "state": 7,
            "smplrt_div": 0, "config": 2, "accel_config": 0x08, "accel_config2": 0,
            "int_enable": 1, "pwr_mgmt_1": 1, "i2c_khz_10": 10, "duplicates": 2,
            "saturated": 1, "lost": 0}
    diff = dict(seat, index=1, addr=0x69, whoami=0x70, part=1, range_g=16, accel_config=0x18,
                accel_config2=2)
    lines = [_sensor_line(seat), _sensor_line(diff), _config_line({
        "seq": 0, "t_us": 1000, "rate_hz": 250, "range_g": 4, "dlpf_cfg": 2, "smplrt_div": 0,
        "fw": [1, 1, 0], "whoami_seat": 0x68, "whoami_diff": 0x70, "tx_dropped_total": 0})]
    counts = [(0, 0, 8192, 0, 0, 2048), (32767, 0, 8192, 0, 0, -32768), (1, 1, 1, 2, 2, 2)]
    flags = [3, 3 | P.FLAG_SATURATED, 3 | P.FLAG_DUPLICATE]
    for k, (c, f) in enumerate(zip(counts, flags)):
        lines.append("sample {} {} {} {} {} {} {} {} {}".format(k, 4000 * (k + 1), *c, f))
    stream = b"".join(bytes.fromhex(h) for h in _run(firmware_build.vectors_tool, lines))
    dec = FrameDecoder()
    block = dec.feed(stream)
    assert len(block) == 3 and dec.stats.sensor_frames == 2 and dec.stats.crc_errors == 0
    np.testing.assert_allclose(block.seat[0], [0, 0, P.G0], atol=1e-12)  # 8192 at ±4 g
    np.testing.assert_allclose(block.diff[0], [0, 0, P.G0], atol=1e-12)  # 2048 at ±16 g
    assert block.diff[1, 2] == -16 * P.G0
    assert dec.stats.saturated_samples == 1 and dec.stats.duplicate_samples == 1
    cfg = dec.config
    assert cfg.range_g == 4 and cfg.range_diff_g == 16
    manifest = cfg.as_dict()
    assert (manifest["range_seat_g"], manifest["range_diff_g"]) == (4, 16)
    assert manifest["sensors"]["diff"]["part"] == "MPU-6500 family"
    assert manifest["sensors"]["diff"]["registers_read_back"]["accel_config2"] == "0x02"
    assert manifest["sensors"]["seat"]["saturated"] == 1
    # Later bursts (the decoder's small path) keep the differential's range.
    later = dec.feed(P.encode_sample_frame(3, 16000, (0, 0, 8192), (0, 0, 2048), 3))
    np.testing.assert_allclose(later.diff[0], [0, 0, P.G0], atol=1e-12)
    np.testing.assert_allclose(later.seat[0], [0, 0, P.G0], atol=1e-12)


def test_c_text_frames_decode_as_text(firmware_build):
    texts = ["seat 0x68 configured", "x" * 64, "i2c timeout (bus stuck?): Wire reset"]
    out = _run(firmware_build.vectors_tool, ["text " + t.encode().hex() for t in texts])
    dec = FrameDecoder()
    # A leading 0x00, as the firmware sends at boot: the decoder treats the bytes before the
    # first delimiter it sees as the tail of a frame it joined in the middle of.
    block = dec.feed(b"\x00" + b"".join(bytes.fromhex(h) for h in out))
    assert list(block.texts) == texts
    # Too long: the C builder clips to 64 bytes; empty becomes "?".
    clipped = _run(firmware_build.vectors_tool, ["text " + ("y" * 70).encode().hex()])[0]
    assert bytes.fromhex(clipped) == P.encode_text_frame("y" * 64)
    empty = _run(firmware_build.vectors_tool, ["text "])[0]
    assert bytes.fromhex(empty) == P.encode_text_frame("?")


def test_bad_input_lines_make_the_tool_fail(firmware_build):
    proc = subprocess.run(
        [str(firmware_build.vectors_tool)], input="sample 1 2\ncrc zz\n", capture_output=True,
        text=True, timeout=30,
    )
    assert proc.returncode == 1
    assert proc.stdout.splitlines() == ["error sample", "error hex"]


def test_protocol_code_is_clean_under_sanitizers(firmware_build, firmware_dir, tmp_path):
    """The shared C code, built with ASan/UBSan and -Werror, on edge and random inputs:
    no out-of-bounds access, no undefined behaviour, the same bytes as the normal build."""
    exe = tmp_path / "tuktuk_vectors_san"
    proc = subprocess.run(
        ["gcc", "-std=c99", "-O1", "-g", "-Wall", "-Wextra", "-Werror", "-fsanitize=address,undefined",
         "-fno-sanitize-recover=all", f"-I{firmware_dir / 'protocol'}",
         str(firmware_dir / "host" / "tuktuk_vectors.c"),
         str(firmware_dir / "protocol" / "tuktuk_protocol.c"), "-o", str(exe)],
        capture_output=True, text=True, timeout=120,
    )
    if proc.returncode != 0 and "sanitize" in proc.stderr and "cannot find" in proc.stderr:
        message = "gcc without the sanitizer runtime (libasan/libubsan)"
        if os.environ.get("CI", "").lower() in {"1", "true", "yes"}:
            pytest.fail(message)  # CI installs gcc with it: a silent skip would hide the check
        pytest.skip(message)
    assert proc.returncode == 0, proc.stderr
    rng = random.Random(99)
    lines = ["crc ", "cobs ", "text ", "text " + "ab" * 100, "cobs " + "00" * 253,
             "cobs " + "ff" * 253, "sample 65535 4294967295 -32768 32767 0 -1 256 -256 255"]
    for _ in range(500):
        n = rng.randrange(0, 254)
        lines.append("cobs " + bytes(rng.choice([0, rng.randrange(256)]) for _ in range(n)).hex())
        lines.append("crc " + bytes(rng.randrange(256) for _ in range(n)).hex())
    sanitized = _run(exe, lines)
    assert sanitized == _run(firmware_build.vectors_tool, lines)
    # COBS of 253 zero bytes: 254 code bytes of 0x01, no zero anywhere.
    assert sanitized[4] == "01" * 254
    for line, out in zip(lines, sanitized):
        if line.startswith("cobs "):
            data = bytes.fromhex(line[5:])
            assert bytes.fromhex(out) == P.cobs_encode(data)
