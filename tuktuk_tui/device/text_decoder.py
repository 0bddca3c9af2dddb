"""Text-line fallback: read what common MPU-6050 sketches print, so nobody is locked out.

:class:`TextLineDecoder` auto-detects the line formats common MPU-6050 sketches
print and plain CSV, and reports which one it found (:attr:`format`):

``mpu6050-labelled``   ``AcX = -1524 | AcY = 312 | AcZ = 16020 | Tmp = ... | GyX = ...``
``i2cdevlib-raw``      ``a/g:\\t-1524\\t312\\t16020\\t-310\\t125\\t-48``
``adafruit-plotter``   ``AccelX:-0.58,AccelY:0.12,AccelZ:9.61, GyroX:...`` (m/s²)
``address-prefixed``   ``104 : -1524,312,16020`` then ``105 : 820,-96,16210`` (0x68 seat, 0x69 diff)
``csv``                ``-1524,312,16020[,820,-96,16210]`` with or without a leading time column
``tuktuk-csv``         a tuktuk samples.csv (``seq,t_s,seat_x,...``)

Counts are scaled with ``range_g`` (±2 g by default); values that look like m/s² (floats
around 9.8 on one axis) are taken as m/s². Lines carry no device time in most formats: then
samples are spaced at the assumed ``rate_hz`` and :attr:`TextLineDecoder.timing` says so.
A one-sensor format fills the differential with NaN.

:class:`AutoDecoder` looks at the first bytes of a stream and picks the binary
:class:`~tuktuk_tui.device.decoder.FrameDecoder` or this text decoder.

Examples
--------
>>> dec = TextLineDecoder(rate_hz=100)
>>> block = dec.feed(b"a/g:\\t0\\t0\\t16384\\t1\\t2\\t3\\r\\na/g:\\t0\\t0\\t16384\\t1\\t2\\t3\\r\\n")
>>> dec.format, len(block), round(float(block.seat[1, 2]), 4), float(block.t[1])
('i2cdevlib-raw', 2, 9.8066, 0.01)
"""

from __future__ import annotations

import re

import numpy as np

from tuktuk_tui.device.decoder import DecoderStats, FrameDecoder, SampleBlock
from tuktuk_tui.device.protocol import (
    ADDRESS_DIFF,
    ADDRESS_SEAT,
    DEFAULT_RATE_HZ,
    FLAG_DIFF_OK,
    FLAG_SEAT_OK,
    G0,
    lsb_per_g,
)

__all__ = ["FORMATS", "TextLineDecoder", "AutoDecoder"]

_NUM = r"[-+]?(?:\d+\.?\d*|\.\d+)(?:[eE][-+]?\d+)?"
_RE_LABELLED = re.compile(
    rf"AcX\s*=\s*({_NUM})\s*\|\s*AcY\s*=\s*({_NUM})\s*\|\s*AcZ\s*=\s*({_NUM})", re.I)
_RE_I2CDEV = re.compile(rf"^\s*a/g:\s*({_NUM})\s+({_NUM})\s+({_NUM})", re.I)
_RE_ADAFRUIT = re.compile(
    rf"AccelX:\s*({_NUM})\s*,\s*AccelY:\s*({_NUM})\s*,\s*AccelZ:\s*({_NUM})", re.I)
_RE_ADDR = re.compile(rf"^\s*(\d+|0x[0-9a-fA-F]+)\s*:\s*({_NUM})\s*,\s*({_NUM})\s*,\s*({_NUM})\s*$")
_RE_SPLIT = re.compile(r"[,;\t ]+")

#: Every format name :class:`TextLineDecoder` can report.
FORMATS = ("mpu6050-labelled", "i2cdevlib-raw", "adafruit-plotter", "address-prefixed", "csv",
           "tuktuk-csv")


def _looks_like_counts(values: list[float]) -> bool:
    """Raw counts are integers and, for a sensor at rest, one axis is near ±16384/8192/...;
    m/s² values stay below ≈ 16 g = 157 m/s²."""
    return all(float(v).is_integer() for v in values) and max(abs(v) for v in values) > 200


class TextLineDecoder:
    """Decoder of text lines from other sketches; see the module docstring for formats.

    Parameters
    ----------
    range_g : int
        Full scale of the sketch's ACCEL_CONFIG (the MPU-6050 default is ±2 g).
    rate_hz : float
        Sample spacing assumed when lines carry no time.
    """

    def __init__(self, range_g: int = 2, rate_hz: float = 100.0):
        self.stats = DecoderStats()
        self.format: str | None = None
        self.units: str | None = None  # "counts" or "m/s2"
        self.timing = f"assumed {rate_hz:g} Hz (no time in the lines)"
        self.config = None
        self._scale = G0 / lsb_per_g(range_g)
        self._rate_hz = float(rate_hz)
        self._partial = b""
        self._index = 0
        self._seat_pending: list[float] | None = None
        self._time_unit: float | None = None  # seconds per unit of a CSV time column
        self._first_time: float | None = None
        self._prev_time: float | None = None
        self._integer_time = True
        self._pending_rows = 0

    def describe(self) -> str:
        """One line: format, units and timing."""
        if self.format is None:
            return "text: no format detected yet"
        return f"text format {self.format} ({self.units or '?'}, time {self.timing})"

    def feed(self, data: bytes) -> SampleBlock:
        """Decode the complete lines in ``data`` (a partial last line waits for more)."""
        self.stats.bytes_in += len(data)
        self._pending_rows = 0  # rows of this feed so far, for the assumed-rate time
        buf = self._partial + bytes(data)
        lines = buf.split(b"\n")
        self._partial = lines.pop()
        if len(self._partial) > 4096:
            self.stats.bytes_discarded += len(self._partial)
            self._partial = b""
        rows: list[tuple[float, list[float], list[float]]] = []
        for raw in lines:
            line = raw.decode("ascii", "replace").strip()
            if not line:
                continue
            parsed = self._parse(line)
            if parsed is None:
                self.stats.length_errors += 1
                self.stats.bytes_discarded += len(raw) + 1
                continue
            rows.extend(parsed)
        if not rows:
            return SampleBlock.empty()
        n = len(rows)
        self.stats.frames += n
        t = np.array([r[0] for r in rows])
        seat = np.array([r[1] for r in rows], dtype=float)
        diff = np.array([r[2] for r in rows], dtype=float)
        seq = self._index + np.arange(n, dtype=np.int64)
        self._index += n
        flags = np.where(np.isnan(seat[:, 0]), 0, FLAG_SEAT_OK) | np.where(
            np.isnan(diff[:, 0]), 0, FLAG_DIFF_OK)
        return SampleBlock(seq, t, seat, diff, flags.astype(np.uint8))

    # -- parsing ----------------------------------------------------------------------------
    def _accel(self, values: list[float], units: str | None = None) -> list[float]:
        if units is None:
            if self.units is None:
                self.units = "counts" if _looks_like_counts(values) else "m/s2"
            units = self.units
        elif self.units is None:
            self.units = units
        if units == "counts":
            return [v * self._scale for v in values]
        return [float(v) for v in values]

    def _detect(self, fmt: str) -> None:
        if self.format is None:
            self.format = fmt

    def _parse(self, line: str):
        nan3 = [np.nan] * 3
        candidates = [self.format] if self.format else []
        candidates += [f for f in FORMATS if f != self.format]
        for fmt in candidates:
            rows = getattr(self, "_parse_" + fmt.replace("-", "_"))(line, nan3)
            if rows is not None:
                self._detect(fmt)
                return rows
        return None

    def _rows_with_time(self, seat, diff, t=None):
        # Time for rows without a time column: position in the stream / assumed rate.
        if t is None:
            t = (self._index + self._pending_rows) / self._rate_hz
        self._pending_rows += 1
        return [(t, seat, diff)]

    def _parse_one_sensor(self, regex: re.Pattern, units: str, line: str, nan3):
        """A line of one sensor's x, y, z in a known pattern (the seat; no differential)."""
        m = regex.search(line)
        if not m:
            return None
        return self._rows_with_time(self._accel([float(g) for g in m.groups()], units), nan3)

    def _parse_mpu6050_labelled(self, line, nan3):
        return self._parse_one_sensor(_RE_LABELLED, "counts", line, nan3)

    def _parse_i2cdevlib_raw(self, line, nan3):
        return self._parse_one_sensor(_RE_I2CDEV, "counts", line, nan3)

    def _parse_adafruit_plotter(self, line, nan3):
        return self._parse_one_sensor(_RE_ADAFRUIT, "m/s2", line, nan3)

    def _parse_address_prefixed(self, line, nan3):
        m = _RE_ADDR.match(line)
        if not m:
            return None
        addr = int(m.group(1), 0)
        values = self._accel([float(g) for g in m.groups()[1:]], "counts")
        if addr == ADDRESS_SEAT:
            rows = []
            if self._seat_pending is not None:  # a seat line without its differential line
                rows += self._rows_with_time(self._seat_pending, nan3)
            self._seat_pending = values
            return rows
        if addr == ADDRESS_DIFF:
            seat = self._seat_pending if self._seat_pending is not None else nan3
            self._seat_pending = None
            return self._rows_with_time(seat, values)
        return None

    def _parse_tuktuk_csv(self, line, nan3):
        if line.startswith("seq,t_s,"):
            return []
        if self.format != "tuktuk-csv":
            return None
        parts = line.split(",")
        if len(parts) != 9:
            return None
        try:
            v = [float(p) for p in parts]
        except ValueError:
            return None
        self.units = "m/s2"
        self.timing = "from the t_s column"
        return self._rows_with_time(v[2:5], v[5:8], v[1])

    def _parse_csv(self, line, nan3):
        parts = [p for p in _RE_SPLIT.split(line) if p]
        if len(parts) not in (3, 4, 6, 7):
            if self.format is None and parts and not _is_number(parts[0]):
                return []  # a header line ("t,ax,ay,az"): skip quietly
            return None
        try:
            v = [float(p) for p in parts]
        except ValueError:
            if self.format is None:
                return []  # header
            return None
        t = None
        if len(v) in (4, 7):
            t = self._csv_time(v[0], parts[0])
            v = v[1:]
        seat = self._accel(v[:3])
        diff = self._accel(v[3:6]) if len(v) == 6 else nan3
        return self._rows_with_time(seat, diff, t)

    def _csv_time(self, value: float, text: str) -> float:
        if self._first_time is None:
            self._first_time = value
            self._prev_time = value
            self._integer_time = "." not in text
            self.timing = "from the first column"
            return 0.0
        if self._time_unit is None:
            step = value - self._prev_time
            if not self._integer_time:
                self._time_unit = 1.0
            else:
                # micros() steps are ≥ 500 per sample below 2 kHz, millis() steps are ≤ 100.
                self._time_unit = 1e-6 if step >= 500 else 1e-3
            self.timing = {1.0: "s", 1e-3: "ms", 1e-6: "µs"}[self._time_unit] + \
                " from the first column"
        self._prev_time = value
        return (value - self._first_time) * self._time_unit


def _is_number(text: str) -> bool:
    try:
        float(text)
    except ValueError:
        return False
    return True


class AutoDecoder:
    """Binary protocol or text lines, decided from the first bytes of the stream.

    Bytes are held until either a valid binary frame decodes (binary) or at least
    ``min_lines`` text lines parse in one known format (text); then everything is replayed
    into the chosen decoder. :attr:`mode` is ``"detecting"``, ``"binary"`` or ``"text"``.
    """

    def __init__(self, range_g: int = 2, rate_hz: float = DEFAULT_RATE_HZ, min_lines: int = 3,
                 max_probe: int = 8192):
        self._binary = FrameDecoder(range_g=range_g, rate_hz=rate_hz, wait_for_config=True)
        self._text = TextLineDecoder(range_g=range_g, rate_hz=rate_hz)
        self._probe = b""
        self._min_lines = min_lines
        self._max_probe = max_probe
        self.mode = "detecting"

    @property
    def active(self):
        """The decoder in use (binary while detecting)."""
        return self._text if self.mode == "text" else self._binary

    @property
    def stats(self) -> DecoderStats:
        """Statistics of the decoder in use."""
        return self.active.stats

    @property
    def config(self):
        """Latest config frame (binary mode only)."""
        return self._binary.config

    @property
    def format(self) -> str:
        """``"tuktuk-binary"``, a text format name, or ``"detecting"``."""
        if self.mode == "binary":
            return "tuktuk-binary"
        if self.mode == "text":
            return self._text.format or "text"
        return "detecting"

    def note_outage(self, seconds: float) -> None:
        """Forward the host's outage estimate (:meth:`FrameDecoder.note_outage`).

        Text sketches carry no sequence numbers, so only the binary decoder uses it.
        """
        self._binary.note_outage(seconds)

    def continue_after(self, seq: int, t_s: float, outage_s: float) -> None:
        """Go on from a recording's last sample (:meth:`FrameDecoder.continue_after`).

        Binary streams only: a text sketch's time column is the device's own.
        """
        self._binary.continue_after(seq, t_s, outage_s)

    def frames_decoded(self) -> int:
        """Sample frames decoded so far, held ones included (:meth:`FrameDecoder.frames_decoded`);
        a text sketch holds none."""
        return self._binary.frames_decoded() if self.mode == "binary" else self.stats.frames

    def flush(self) -> SampleBlock:
        """Release samples the binary decoder holds until its first config frame."""
        return self._binary.flush() if self.mode == "binary" else SampleBlock.empty()

    def feed(self, data: bytes) -> SampleBlock:
        """Decode ``data`` with the chosen decoder (after detection)."""
        if self.mode == "binary":
            return self._binary.feed(data)
        if self.mode == "text":
            return self._text.feed(data)
        self._probe += bytes(data)
        probe_bin = FrameDecoder()
        block = probe_bin.feed(self._probe)
        if probe_bin.stats.frames + probe_bin.stats.config_frames > 0:
            self.mode = "binary"
            data, self._probe = self._probe, b""
            return self._binary.feed(data)
        probe_text = TextLineDecoder()
        text_block = probe_text.feed(self._probe)
        if len(text_block) >= self._min_lines:
            self.mode = "text"
            data, self._probe = self._probe, b""
            return self._text.feed(data)
        if len(self._probe) > self._max_probe:
            # Neither: stay binary (it counts the garbage) so the statistics show the problem.
            self.mode = "binary"
            data, self._probe = self._probe, b""
            return self._binary.feed(data)
        del block
        return SampleBlock.empty()
