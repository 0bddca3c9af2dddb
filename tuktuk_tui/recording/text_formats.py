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
- **AndroSensor**: ``ACCELEROMETER X (m/s²)``... and ``Time since start in ms``.
- **Serial Studio**: ``RX Date/Time`` (``YYYY/MM/DD/ HH:MM:SS::ffffff``) then one column per
  dataset (``group/dataset``).
- **enDAQ** CSV export: ``Time`` in s and ``X (40g)``, ``Y (40g)``, ``Z (40g)`` in g (the
  range in the name).
- **Arduino IDE serial monitor** with timestamps: ``HH:MM:SS.mmm -> <the sketch's line>``
  (see :func:`serial_monitor_line`).
"""

from __future__ import annotations

import re
from dataclasses import dataclass
from pathlib import Path

__all__ = ["Known", "SERIAL_MONITOR", "export_folder", "is_serial_monitor", "recognise",
           "serial_monitor_line"]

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
    axes = _xyz(names, r"ACCELEROMETER {a} \(m/s²\)")
    t = _find(names, r"Time since start in ms")
    if axes and t is not None:
        return Known("AndroSensor", t, "ms", axes, "m/s^2", "included")
    return None


def _serial_studio(names):
    t = _find(names, r"RX Date/Time")
    if t is None:
        return None
    axes = _xyz(names, r"(?!.*(gyr|mag|rot|angle|orient)).*[/ _-]{a}")
    if axes:
        return Known("Serial Studio", t, "clock", axes, None, None,
                     note="time from RX Date/Time (the host's receive time)")
    return None


def _endaq(names):
    m = [re.fullmatch(r"\s*([XYZ])\s*\((\d+(?:\.\d+)?)\s*g\)\s*", n) for n in names]
    axes = tuple(next((i for i, x in enumerate(m) if x and x.group(1) == a), None) for a in "XYZ")
    t = _find(names, r"(Time|Timestamp|Time \(s\))")
    if all(i is not None for i in axes) and t is not None:
        rng = float(m[axes[0]].group(2))
        return Known("enDAQ CSV", t, "s", axes, "g", None, full_scale_g=rng,
                     note=f"range ±{rng:g} g from the column names")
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
