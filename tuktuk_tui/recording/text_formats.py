"""The apps and loggers whose files are recognised by their header, and what each header means.

Each :class:`Known` names the app, the time column and how to read it, the x, y, z columns (by
name, whatever their order in the file: Sensor Logger writes ``z, y, x``), the units and
whether the app left gravity in. Layouts, as each app documents or writes them:

- **Physics Toolbox Sensor Suite**: ``time;gFx;gFy;gFz;...;`` (g-force meter: g, gravity in;
  a wall clock ``HH:MM:SS:mmm`` or ``:ffff``, ``;`` with a trailing ``;``, decimal commas) and
  the linear accelerometer ``time;ax;ay;az;`` (m/s², gravity removed).
- **phyphox**: ``"Time (s)","Acceleration x (m/s^2)",...`` ("Acceleration with g") or
  ``"Linear Acceleration x (m/s^2)"`` (without g), comma, tab or semicolon separated.
- **Sensor Logger** (Android/iOS): ``time,seconds_elapsed,z,y,x``; ``time`` in ns since the
  epoch. ``TotalAcceleration.csv`` has gravity, ``Accelerometer.csv`` does not; an export
  folder holds both and ``Metadata.csv``.
- **SensorLog** (iOS): 80-odd columns, ``accelerometerTimestamp_sinceReboot(s)`` and
  ``accelerometerAccelerationX(G)``..., in G with Apple's sign (z = -1 g lying face up).
- **AndroSensor**: ``ACCELEROMETER X (m/s²)``... in m/s² with gravity; time from the
  ``Time since start in ms`` column (older versions: ``;`` separated, a line before the header)
  or ``TIME SINCE START (ms)`` (newer: ``, `` separated, Windows-1252 ``²``, text cells such as
  ``18 / 19`` satellites). The date column (``2019-09-07 09:13:29:506``) is not used.
- **Serial Studio** (one column per dataset): ``RX Date/Time`` (the host's receive time,
  ``yyyy/MM/dd/ HH:mm:ss::zzz`` with ``(Group) Dataset [units]`` columns in 1.x,
  ``yyyy/MM/dd HH:mm:ss::zzz`` with ``Group/Dataset`` columns later), or ``Elapsed (s)``
  (seconds from the first frame, ``Group/Dataset`` or ``Source/Group/Dataset`` columns, sparse
  rows: a dataset not sampled at that instant is an empty cell). UTF-8 with a BOM.
- **enDAQ** CSV export (idelib, which enDAQ's tools use): ``"Time", "X (40g)", "Y (40g)",
  "Z (40g)"`` (``, `` separated, names quoted), in g with the range in the name; ``Time`` in µs
  from the recording's start (idelib's native unit) or in s (enDAQ Lab's default), told apart
  by the step. An export with the mean removed has no gravity and is refused.
- **Arduino IDE serial monitor** with timestamps: ``HH:MM:SS.mmm -> <the sketch's line>``
  (see :func:`serial_monitor_line`).
"""

from __future__ import annotations

import re
from dataclasses import dataclass
from pathlib import Path

__all__ = ["Known", "SERIAL_MONITOR", "export_folder", "is_serial_monitor", "recognise",
           "recognise_headerless", "serial_monitor_line"]

#: ``HH:MM:SS.mmm -> payload``: a line copied from the Arduino IDE's serial monitor.
SERIAL_MONITOR = re.compile(r"^(\d{1,2}:\d{2}:\d{2}\.\d+)\s*->\s?(.*)$")


@dataclass(frozen=True)
class Known:
    """What a recognised header means.

    time : index of the time column, or None; time_kind : "s", "ms", "ns" or "clock".
    axes : indices of the x, y, z columns. units : "g", "m/s^2", or None (decided from
    gravity). gravity : "included", "removed", or None (decided from the data).
    sign : -1 where the app writes acceleration with the opposite sign to a sensor's
    specific force (Apple's Core Motion: z = -1 g face up).
    sparse : rows without any acceleration value belong to other datasets and are skipped
    (Serial Studio's sparse export); a row with some axes empty is still refused.
    time_kind "s_or_us" : seconds or microseconds, decided from the median step; "us" : µs.
    receive_time : the time column is the host's receive time, not the sample time.
    """

    name: str
    time: int | None
    time_kind: str | None
    axes: tuple
    units: str | None
    gravity: str | None
    full_scale_g: float | None = None
    sign: float = 1.0
    note: str = ""
    sparse: bool = False
    receive_time: bool = False


def _find(names, pattern) -> int | None:
    rx = re.compile(pattern, re.IGNORECASE)
    return next((i for i, n in enumerate(names) if rx.fullmatch(n.strip())), None)


def _xyz(names, fmt: str) -> tuple | None:
    idx = tuple(_find(names, fmt.format(a=a)) for a in "xyz")
    return idx if all(i is not None for i in idx) else None


def _sensor_logger(names):
    axes = _xyz(names, "{a}")
    t = _find(names, r"seconds_elapsed")
    if axes and t is not None and _find(names, r"time") is not None:
        return Known("Sensor Logger", t, "s", axes, "m/s^2", None,
                     note="time from seconds_elapsed; columns z, y, x read by name")
    return None


def _sensorlog(names):
    axes = _xyz(names, r"accelerometerAcceleration{a}\(G\)")
    if not axes:
        return None
    t = _find(names, r"accelerometerTimestamp_sinceReboot\(s\)")
    return Known("SensorLog (iOS)", t, "s" if t is not None else None, axes, "g", "included",
                 sign=-1.0, note="Core Motion's sign turned to specific force (z = +1 g face "
                                 "up); time from accelerometerTimestamp_sinceReboot")


def _phyphox(names):
    t = _find(names, r"Time \(s\)")
    if t is None:
        return None
    axes = _xyz(names, r"Acceleration {a} \(m/s\^2\)")
    if axes:
        return Known("phyphox (acceleration with g)", t, "s", axes, "m/s^2", "included")
    axes = _xyz(names, r"Linear Acceleration {a} \(m/s\^2\)")
    if axes:
        return Known("phyphox (linear acceleration, without g)", t, "s", axes, "m/s^2",
                     "removed")
    return None


def _physics_toolbox(names, clock_style: str | None):
    t = _find(names, r"time")
    axes = _xyz(names, r"gF{a}")
    if axes and t is not None:
        return Known("Physics Toolbox (g-force meter)", t, None, axes, "g", "included")
    axes = _xyz(names, r"a{a}(\s*\(m/s\^?2\))?")
    if axes and t is not None and clock_style == "colon":
        return Known("Physics Toolbox (linear accelerometer)", t, None, axes, "m/s^2", None)
    return None


def _androsensor(names):
    axes = _xyz(names, r"ACCELEROMETER {a} \(m/s(²|\^?2|\ufffd)\)")
    t = _find(names, r"Time since start in ms|TIME SINCE START \(ms\)")
    if axes and t is not None:
        return Known("AndroSensor", t, "ms", axes, "m/s^2", "included")
    return None


#: ``Group/Dataset X`` (2.x on) or ``(Group) X [unit]`` (1.x); not a gyro, magnetometer, angle.
_SERIAL_STUDIO_AXIS = (r"(?!.*(gyr|mag|rot|angle|orient))(?P<g>.*)[/ _)-]\s*{a}"
                       r"(\s*\[(?P<u>[^\]]*)\])?")


def _serial_studio(names):
    t = _find(names, r"RX Date/Time")
    elapsed = t is None and bool(names) and names[0].strip() == "Elapsed (s)"
    if t is None and not elapsed:
        return None
    axes = _xyz(names, _SERIAL_STUDIO_AXIS)
    if not axes or (elapsed and not all("/" in names[i] for i in axes)):
        return None
    units = {re.fullmatch(_SERIAL_STUDIO_AXIS.format(a="[xyz]"), names[i].strip(),
                          re.IGNORECASE).group("u") for i in axes}
    unit = (units.pop() or "").strip().lower() if len(units) == 1 else ""
    unit = {"g": "g", "m/s²": "m/s^2", "m/s^2": "m/s^2", "m/s2": "m/s^2"}.get(unit)
    if elapsed:
        return Known("Serial Studio", 0, "s", axes, unit, None, sparse=True, receive_time=True,
                     note="time from Elapsed (s) (seconds from the first frame)")
    return Known("Serial Studio", t, "clock", axes, unit, None, receive_time=True,
                 note="time from RX Date/Time (the host's receive time)")


def _endaq(names):
    m = [re.fullmatch(r"\s*([XYZ])\s*\((\d+(?:\.\d+)?)\s*g\)\s*", n) for n in names]
    axes = tuple(next((i for i, x in enumerate(m) if x and x.group(1) == a), None) for a in "XYZ")
    t = _find(names, r"(Time|Timestamp|Time \(s\))")
    if all(i is not None for i in axes) and t is not None:
        rng = float(m[axes[0]].group(2))
        kind = "s" if "(s)" in names[t] else "s_or_us"
        return Known("enDAQ CSV", t, kind, axes, "g", None, full_scale_g=rng,
                     note=f"range ±{rng:g} g from the column names")
    return None


def recognise_headerless(file_name: str, width: int, sep: str | None) -> Known | None:
    """idelib's ``ide2csv`` without headers: ``<recording>_ChNN.csv``, ``, `` separated, time
    in µs from the recording's start then the channel's subchannels (X, Y, Z in g for an
    accelerometer channel), or None."""
    if re.search(r"_Ch\d{2,}\.(csv|txt)$", file_name) and width == 4 and sep == ",":
        return Known("enDAQ CSV (ide2csv, no header)", 0, "us", (1, 2, 3), "g", None,
                     note="time in µs and X, Y, Z in g by position, as ide2csv writes a "
                          "channel file (_ChNN)")
    return None


def recognise(names, clock_style: str | None = None) -> Known | None:
    """The app that writes this header, or None (a generic table).

    ``clock_style`` : "colon" when the first data row's clock has its fraction after a colon
    (``HH:MM:SS:mmm``, Physics Toolbox's signature).
    """
    names = [str(n) for n in names]
    for test in (_sensorlog, _sensor_logger, _phyphox, _androsensor, _serial_studio, _endaq):
        found = test(names)
        if found:
            return found
    return _physics_toolbox(names, clock_style)


def is_serial_monitor(head) -> bool:
    """Most of the first lines look like the Arduino serial monitor's timestamped output."""
    lines = [ln for ln in head if ln][:200]
    return bool(lines) and sum(bool(SERIAL_MONITOR.match(ln)) for ln in lines) > 0.8 * len(lines)


def serial_monitor_line(line: str) -> str:
    """``12:34:56.789 -> 0.1,0.2,9.8`` → ``12:34:56.789,0.1,0.2,9.8`` (the clock joins the
    sketch's own separator; an empty payload gives an empty line, which is skipped)."""
    m = SERIAL_MONITOR.match(line)
    if not m:
        return line
    clock, payload = m.group(1), m.group(2).strip()
    if not payload:
        return ""
    sep = next((s for s in (";", "\t", ",") if s in payload), " ")
    return f"{clock}{sep}{payload}"


def export_folder(p: Path) -> tuple[Path, str] | None:
    """The file to read in an app's export folder and why, or None if it is not one.

    A Sensor Logger folder (``Metadata.csv`` beside the sensor files): ``TotalAcceleration.csv``
    has gravity, which the vertical is measured from; ``Accelerometer.csv`` has it removed.
    """
    if not (p / "Metadata.csv").is_file():
        return None
    for name in ("TotalAcceleration.csv", "Accelerometer.csv"):
        if (p / name).is_file():
            return p / name, f"Sensor Logger export folder: {name} read"
    return None
