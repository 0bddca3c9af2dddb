"""Read accelerometer text files written by other tools (sessions: :mod:`.loader`).

Text files: comma, semicolon, tab or space separated; with or without a header line (and blank or
title lines before it); decimal commas; a trailing separator; CRLF; gzip, xz or bzip2. Time from a
column in s, ms, µs or ns (epoch times by their magnitude), a wall clock ``HH:MM:SS:mmm`` /
``HH:MM:SS.ffff`` (a decimal fraction whatever its digits), a per-row interval column (``dt`` in
ms), or a rate given with ``fs``. Units m/s², g or raw counts, detected from the gravity magnitude
and always checked against it. The headers of the apps people record with are recognised by name
(:mod:`.text_formats`: Physics Toolbox, phyphox, Sensor Logger, SensorLog, AndroSensor, Serial
Studio, enDAQ, the Arduino serial monitor), and the format is named in the result. A file whose
app removed gravity has no vertical: its companion with gravity is read, or it is refused.

Memory is bounded: the format is sniffed from the first 64 KB (:mod:`.text_stream`) and only the
columns used are converted, block by block (:mod:`.text_table`).

The result, :class:`ImportedRecording`, is still raw (gravity in, possibly irregular):
:func:`tuktuk_tui.recording.loader.open_recording` prepares it.

Every problem a user can fix raises :class:`tuktuk_tui.errors.InputError` with one line that says
what is wrong and what to do.
"""

from __future__ import annotations

import math
import re
from dataclasses import dataclass, field, replace
from pathlib import Path

import numpy as np

from tuktuk_tui.errors import InputError
from tuktuk_tui.recording.text_formats import (export_folder, is_serial_monitor, recognise,
                                               recognise_headerless, serial_monitor_line)
from tuktuk_tui.recording.text_stream import open_text
from tuktuk_tui.recording.text_table import (CLOCK, is_value, layout, pick_separator,
                                             read_columns, split)

__all__ = ["G0", "UNITS", "ImportedRecording", "check_gravity", "load_text"]

G0 = 9.80665
#: Accepted ``units`` values.
UNITS = ("m/s^2", "g", "counts")
_AXIS_NAME = re.compile(r"^(.*?)[\s_\-.]*(?:acc(?:el(?:eration)?)?)?[\s_\-.]*([xyz])(?:[\s_\-]*\(.*\))?$")


@dataclass(frozen=True)
class ImportedRecording:
    """Acceleration as read from a file, before any processing.

    channels : sensor name → (n, 3) m/s², gravity included (``"seat"``, ``"diff"`` for tuktuk
        sessions; ``"accelerometer"`` for a single-sensor file).
    t : (n,) s, or None when the rate came from ``fs`` (then rows are uniform at ``fs``).
    units : the file's units; units_source: how they were decided.
    time_source : how time was found ("t_s column", "clock column 'time'", "dt column (ms)", ...).
    full_scale : sensor range in m/s² if known (counts, session manifest, ``range_g``).
    columns : which file columns became which channel axes.
    notes : what the reader decided, in words.
    gravity : "included" (every file read keeps it: the vertical is measured from it).
    rate_hz : the file's own rate, from the median time step (None with ``fs``).
    """

    path: str
    source_format: str
    channels: dict = field(repr=False)
    t: np.ndarray | None = field(repr=False)
    fs: float | None
    units: str
    units_source: str
    time_source: str
    full_scale: float | None
    columns: dict
    separator: str | None
    decimal: str | None
    header: bool
    notes: tuple[str, ...] = ()
    metadata: dict = field(default_factory=dict)
    gravity: str = "included"
    rate_hz: float | None = None


def _axis_groups(names: list[str]) -> list[tuple[str, list[int]]]:
    """Triplets of header columns named <prefix>x/y/z, in file order."""
    found: dict[str, dict[str, int]] = {}
    order: list[str] = []
    for i, n in enumerate(names):
        key = n.lower().strip()
        m = _AXIS_NAME.match(key)
        if not m:
            continue
        prefix = m.group(1).strip(" _-.")
        if prefix in ("gyro", "gyr", "rot", "rotation", "mag", "magnet", "magnetic", "w", "omega",
                      "angle", "euler", "lin", "gravity", "grav", "orient") or re.search(
                          r"gyr|magn|rotat|orient|angle|euler|linear|gravity|heading", prefix):
            continue
        if prefix not in found:
            found[prefix] = {}
            order.append(prefix)
        found[prefix].setdefault(m.group(2), i)
    return [(pre, [found[pre][a] for a in "xyz"]) for pre in order if len(found[pre]) == 3]


def _time_hint(name: str) -> str | None:
    """From a header name: "dt" (interval column), "ms", "s" (unit stated) or "time" (unit not
    stated: decided from the step), or None (not a time column)."""
    n = name.lower().strip()
    if re.match(r"^(dt|delta|interval)([\s_(\[].*)?$", n):
        return "dt"
    if not re.match(r"^(time|t|timestamp|elapsed|millis|ms|seconds|secs?)([\s_(\[].*)?$", n):
        return None
    if re.search(r"(^|[\s_(\[])(ms|millis|milliseconds)\b|^millis", n):
        return "ms"
    if re.search(r"(^|[\s_(\[])(s|sec|secs|seconds)\b|^seconds|^secs?$", n) or n == "t_s":
        return "s"
    return "time"


def _units_from_names(names: list[str]) -> str | None:
    joined = " ".join(names).lower()
    if re.search(r"m/s\^?2|m/s²|ms\^-2|m s-2", joined):
        return "m/s^2"
    if re.search(r"\bgf[xyz]\b|\(g\)|\[g\]|_g\b|g-force|gforce", joined):
        return "g"
    return None


def _layout(lines: list, p: Path):
    """The file's layout and the app recognised from its header (or None)."""
    sep = pick_separator(lines)
    for i, ln in enumerate(lines[:50]):
        names = split(ln, sep)
        if names and names[-1] == "":
            names = names[:-1]
        if len(names) < 4 or all(is_value(t) or t == "" for t in names):
            continue
        nxt = split(lines[i + 1], sep) if i + 1 < len(lines) else []
        clocks = [CLOCK.match(t) for t in nxt]
        style = "colon" if any(m and m.group(4) == ":" for m in clocks) else None
        known = recognise(names, style)
        if known:
            return layout(lines, p, header_at=i, sep=sep), known
    return layout(lines, p, sep=sep), None


def load_text(path, *, fs: float | None = None, units: str | None = None,
              range_g: float | None = None) -> ImportedRecording:
    """Read a delimited text file of acceleration (see the module docstring).

    ``path`` may also be an app's export folder (:func:`.text_formats.export_folder`).
    """
    p = Path(path)
    options = dict(fs=fs, units=units, range_g=range_g)
    notes: list[str] = []
    if p.is_dir():
        found = export_folder(p)
        if found is None:
            raise InputError(f"{p} is not a recording (no manifest.json, samples.csv or raw.bin, "
                             "and not an app's export folder)")
        p, why = found
        notes.append(why)
    source = open_text(p)
    transform = serial_monitor_line if is_serial_monitor(source.head) else None
    lines = [ln for ln in ((transform(x) for x in source.head) if transform else source.head)
             if ln and not ln.startswith("#")]
    if not lines:
        raise InputError(f"{p}: the file is empty; nothing to analyse")
    lay, known = _layout(lines, p)
    if known is None and not lay.header:
        known = recognise_headerless(p.name, lay.width, lay.sep)
    fmt = known.name if known else ("Arduino serial monitor" if transform else "text")
    if known and known.note:
        notes.append(known.note)
    groups, time_idx, time_kind = _columns(lay, known, p, notes)
    cols = [i for _, idx in groups for i in idx] + ([time_idx] if time_idx is not None else [])
    data, n_rows, empty, more, parser = read_columns(
        source, lay, cols, time_idx if time_kind == "clock" else None, p, transform)
    notes += more
    if known and known.sparse:
        n_rows = _skip_other_datasets(data, [i for _, idx in groups for i in idx], n_rows, notes)
    if n_rows < 3:
        raise InputError(f"{p}: only {n_rows} data rows; too short to analyse")
    channels, used = _channels(data, lay, groups, empty, p)
    t, time_source = _time_axis(data, lay.names, time_idx, time_kind, fs, p, notes)
    del data
    if t is not None and ((known and known.receive_time) or transform is not None):
        t, time_source = _batched_receive_time(t, lay.names[time_idx], fs, p, time_source)
        if t is None:  # the rows are uniform at fs: nothing is resampled
            notes[:] = [n for n in notes if not n.startswith(f"--fs {fs:g} given")]
    first_key = next(iter(channels))
    hinted = (known.units if known else None) or (_units_from_names(lay.names) if lay.header
                                                  else None)
    rg = range_g or (known.full_scale_g if known else None)
    full_scale = rg * G0 if rg else None
    if units is None:
        units, units_source, rg = _detect_units(channels[first_key], hinted, rg, p)
        if known and known.units:
            units_source = f"{known.name} writes {units}"
    else:
        units_source = "--units"
        rg = rg or 2.0
    if units == "counts" and full_scale is None:
        full_scale = rg * G0
    scale = {"m/s^2": 1.0, "g": G0, "counts": G0 / (32768.0 / (rg or 2.0))}[units]
    scale *= known.sign if known else 1.0
    for k in channels:
        channels[k] = channels[k] * scale
    mag = _mean_magnitude(channels[first_key])
    # Units given by the user that make 1 g look like 0.1 g are the user's units to check,
    # not an app that removed gravity.
    if (known and known.gravity == "removed") or (mag < 0.3 * G0 and units_source != "--units"):
        return _without_gravity(p, fmt, mag, _median_rate(t), options, notes)
    check_gravity(channels[first_key], units, units_source)
    return ImportedRecording(
        path=str(p), source_format=fmt, channels=channels, t=t, fs=fs, units=units,
        units_source=units_source, time_source=time_source, full_scale=full_scale,
        columns=used, separator={None: "whitespace", "\t": "tab"}.get(lay.sep, lay.sep),
        decimal=lay.decimal, header=lay.header, notes=tuple(notes),
        metadata={"rows": n_rows, "columns": lay.names, "empty_columns": empty,
                  "parser": parser, "compression": source.compression,
                  "encoding": source.encoding},
        gravity="included", rate_hz=_median_rate(t))


def _skip_other_datasets(data: dict, axes: list, n_rows: int, notes: list) -> int:
    """Drop the rows of a sparse export where no axis has a value (another dataset's instant)."""
    other = np.all([~np.isfinite(data[i]) for i in axes], axis=0)
    if not other.any():
        return n_rows
    keep = ~other
    for k in data:
        data[k] = data[k][keep]
    notes.append(f"{int(other.sum())} rows without acceleration (other datasets' instants in a "
                 "sparse export) skipped")
    return int(keep.sum())


def _batched_receive_time(t: np.ndarray, name: str, fs, p: Path, time_source: str):
    """A host's receive time is the sample time only if frames arrived one by one.

    Serial Studio's and the serial monitor's time columns are receive times. Frames that reach the host together (a USB-serial adapter hands them over every few ms)
    share one receive time, or times a few µs apart; the median step is then not the sample
    period, and resampling to it would analyse a 100 Hz stream at 62 Hz. A step below a tenth
    of the mean step on more than 5 % of the rows is such a batch. With ``fs`` the rows are
    taken as uniform at that rate instead.
    """
    if t.size < 3 or t[-1] <= t[0]:
        return t, time_source
    mean_step = (t[-1] - t[0]) / (t.size - 1)
    batched = float(np.mean(np.diff(t) < 0.1 * mean_step))
    if batched <= 0.05:
        return t, time_source
    if fs:
        return None, f"--fs {fs:g} Hz (the receive times in {name!r} come in batches)"
    raise InputError(f"{p}: {100 * batched:.0f} % of the rows follow the row before within a "
                     f"tenth of the mean step: {name!r} is the host's receive time of frames "
                     "that came in batches, not their sample time; give the device's rate "
                     "with --fs HZ")


def _median_rate(t) -> float | None:
    if t is None or t.size < 2:
        return None
    step = float(np.median(np.diff(t)))
    return 1.0 / step if step > 0 else None


def _without_gravity(p: Path, fmt: str, mag: float, rate, options: dict, notes: list):
    """A file whose app removed gravity has no vertical: read its companion, or refuse."""
    companion = p.with_name("TotalAcceleration.csv")
    if fmt == "Sensor Logger" and p.name != companion.name and companion.is_file():
        rec = load_text(companion, **options)
        note = (f"{p.name} has gravity removed by the app (mean acceleration {mag:.2f} m/s²): "
                f"its companion {companion.name}, with gravity, was read instead")
        return replace(rec, notes=tuple(dict.fromkeys((*notes, note, *rec.notes))))
    at = f" at {rate:.4g} Hz" if rate else ""
    if fmt.startswith("enDAQ"):
        raise InputError(f"{p}: {fmt}{at}: the mean was removed in the export (mean acceleration "
                         f"{mag:.2f} m/s², not 1 g), so there is no vertical to project on; "
                         "export again without mean removal")
    raise InputError(f"{p}: {fmt}{at}: gravity was removed by the app (mean acceleration "
                     f"{mag:.2f} m/s², not 1 g), so there is no vertical to project on; export "
                     "the acceleration with gravity (Sensor Logger: TotalAcceleration, phyphox: 'Acceleration "
                     "with g', Physics Toolbox: g-force meter)")


def _columns(lay, known, p: Path, notes: list) -> tuple[list, int | None, str | None]:
    """Which columns are acceleration (``(prefix, [x, y, z])`` groups) and which is time.

    A recognised app's header says it; otherwise names (``<prefix>x/y/z``), and for a file
    without a header the values of its first rows (:attr:`Layout.rows`).
    """
    width, names, header = lay.width, lay.names, lay.header
    empty, is_clock = lay.empty, lay.is_clock
    if known:
        kind = known.time_kind
        if known.time is not None and kind is None:
            kind = "clock" if lay.clock_of.get(known.time) else (_time_hint(names[known.time])
                                                                 or "time")
        if kind == "clock" and not lay.clock_of.get(known.time):
            raise InputError(f"{p}: the time column {names[known.time]!r} of this "
                             f"{known.name} file holds {lay.rows[0][known.time]!r}, not a clock")
        return [("accelerometer", list(known.axes))], known.time, kind
    groups = _axis_groups(names) if header else []
    time_idx: int | None = None
    time_kind: str | None = None
    if header:
        for i, n in enumerate(names):
            if any(i in g for _, g in groups):
                continue
            hint = _time_hint(n)
            if is_clock[i]:
                time_idx, time_kind = i, "clock"
                break
            if hint and time_idx is None:
                time_idx, time_kind = i, hint
    if not groups:
        numeric = [i for i in range(width) if not is_clock[i] and names[i] not in empty]
        clock = [i for i in range(width) if is_clock[i]]
        if clock:
            time_idx, time_kind = clock[0], "clock"
        values = {i: lay.head_floats(i) for i in numeric}
        if time_idx is None and len(numeric) >= 4:
            first = values[numeric[0]]
            last = values[numeric[-1]]
            if np.all(np.diff(first) >= 0) and first[-1] > first[0]:
                time_idx, time_kind = numeric[0], "auto"
            elif (len(numeric) == 4 and np.all(np.mod(last, 1) == 0) and np.all(last >= 0)
                  and np.median(last) > 0 and np.max(last) < 10 * max(np.median(last), 1)):
                time_idx, time_kind = numeric[-1], "dt"
        acc_cols = [i for i in numeric if i != time_idx]
        # A leading sequence-number column (seq, t, ...) of a headerless tuktuk CSV.
        if time_kind == "auto" and acc_cols and acc_cols[0] < time_idx:
            acc_cols = [i for i in acc_cols if i > time_idx]
        if len(acc_cols) < 3:
            raise InputError(f"{p}: found {len(acc_cols)} acceleration columns, need 3 (x, y, z)"
                             + (f"; empty columns: {', '.join(empty)}" if empty else ""))
        if len(acc_cols) >= 6 and not header:
            groups = [("seat", acc_cols[:3]), ("diff", acc_cols[3:6])]
        else:
            groups = [("accelerometer", acc_cols[:3])]
            if len(acc_cols) > 3:
                notes.append(f"{len(acc_cols) - 3} further numeric columns ignored "
                             f"(no header to say what they are)")
    two = {"seat", "diff"} <= {g[0] for g in groups}
    groups = [g for g in groups if g[0] in ("seat", "diff")] if two else groups[:1]
    return groups, time_idx, time_kind


def _channels(data: dict, lay, groups: list, empty: list, p: Path) -> tuple[dict, dict]:
    """The acceleration arrays of the groups (seat and diff, or the first triplet)."""
    names = lay.names
    channels: dict[str, np.ndarray] = {}
    used: dict[str, list[str]] = {}
    for prefix, idx in groups:
        for i in idx:
            if names[i] in empty:
                raise InputError(f"{p}: column {names[i]!r} is empty; the file has no values "
                                 f"for that axis")
        arr = np.column_stack([data[i] for i in idx])
        nan_rows = int(np.sum(~np.isfinite(arr).all(axis=1)))
        if nan_rows:
            raise InputError(f"{p}: {nan_rows} rows have empty or NaN acceleration values "
                             f"(columns {', '.join(names[i] for i in idx)}); fix or trim the file")
        key = prefix if prefix in ("seat", "diff") else "accelerometer"
        channels[key] = arr
        used[key] = [names[i] for i in idx]
    return channels, used


#: Epoch times by magnitude of the first value (s since 1970 are about 1.7e9 today).
_EPOCH = ((1e17, 1e-9, "ns since the epoch"), (1e14, 1e-6, "µs since the epoch"),
          (1e11, 1e-3, "ms since the epoch"))


def _time_axis(data: dict, names, time_idx, time_kind, fs, p: Path, notes: list):
    """``(t, time_source)``: the time of each row in s (None when the rate comes from fs)."""
    t = None
    time_source = ""
    if time_idx is not None:
        tname = names[time_idx]
        tv = data[time_idx]
        if time_kind == "clock":
            t = tv
            time_source = f"clock column {tname!r} (HH:MM:SS, decimal fraction of the second)"
        else:
            if not np.all(np.isfinite(tv)):
                raise InputError(f"{p}: the time column {tname!r} has empty or NaN values")
            if time_kind == "dt":
                t = np.cumsum(tv) / 1000.0
                time_source = f"dt column {tname!r} (ms since the previous row, cumulated)"
            else:
                t, time_source = _scaled_time(tv, tname, time_kind)
        if fs:
            notes.append(f"--fs {fs:g} given: the time column is resampled to it")
    elif fs:
        time_source = f"--fs {fs:g} Hz (no time column)"
    else:
        raise InputError(f"{p}: no time column found; give the sample rate with --fs HZ")
    if t is not None:
        _check_time_steps(t, names[time_idx], p)
    return t, time_source


def _scaled_time(tv: np.ndarray, tname: str, time_kind: str):
    """A time column in s, ms, µs or ns: from its name, its epoch magnitude or its step."""
    step = float(np.median(np.diff(tv)))
    if time_kind == "ns":
        return (tv - tv[0]) * 1e-9, f"time column {tname!r} in ns"
    if time_kind == "us":
        return (tv - tv[0]) * 1e-6, f"time column {tname!r} in µs"
    if time_kind == "s_or_us":
        # idelib's native time is µs; enDAQ Lab writes s. A step of 1 or more is µs
        # (1 MHz at most), below 1 it is s (above 1 Hz).
        us = step >= 1.0
        return ((tv - tv[0]) * (1e-6 if us else 1.0),
                f"time column {tname!r} in {'µs' if us else 's'} (median step {step:g})")
    if time_kind in ("time", "auto"):
        for floor, scale, what in _EPOCH:
            if abs(float(tv[0])) >= floor:
                return (tv - tv[0]) * scale, f"time column {tname!r} in {what}"
    if time_kind == "ms" or (time_kind != "s" and step >= 0.5):
        scale = 1e-6 if (time_kind != "ms" and step >= 500) else 1e-3
        return ((tv - tv[0]) * scale, f"time column {tname!r} in "
                f"{'µs' if scale == 1e-6 else 'ms'} (median step {step:g})")
    return tv - tv[0], f"time column {tname!r} in s"


def _check_time_steps(t: np.ndarray, name: str, p: Path) -> None:
    """Refuse a time column that steps back on many rows: it was read wrongly, not joined.

    A log that joins a few recordings steps back a few times (the preparation drops what
    overlaps, with a warning); a clock read in the wrong format steps back on a large share
    of the rows, and dropping them would evaluate a tenth of the file at a tenth of its rate.
    """
    back = int(np.count_nonzero(np.diff(t) < 0))
    if back > max(3, 0.01 * t.size):
        raise InputError(f"{p}: the time column {name!r} steps back on {back} of {t.size} rows "
                         f"({100 * back / t.size:.0f} %): its format was not understood; check "
                         "it, or leave it out and give the rate with --fs")


def _mean_magnitude(acc: np.ndarray) -> float:
    """|mean acceleration|; math.hypot does not overflow (and warn) on absurd values like 1e300."""
    return float(math.hypot(*(float(v) for v in acc.mean(axis=0))))


def _detect_units(acc: np.ndarray, hinted: str | None, range_g: float | None, p: Path):
    mag = _mean_magnitude(acc)
    if hinted:
        return hinted, f"column names say {hinted}", range_g
    if 0.7 * G0 <= mag <= 1.3 * G0:
        return "m/s^2", f"mean |a| = {mag:.3f} ≈ 1 g in m/s²", range_g
    if 0.7 <= mag <= 1.3:
        return "g", f"mean |a| = {mag:.3f} ≈ 1 g in g", range_g
    for rg in ((range_g,) if range_g else (2.0, 4.0, 8.0, 16.0)):
        lsb = 32768.0 / rg
        if 0.7 * lsb <= mag <= 1.3 * lsb:
            return "counts", f"mean |a| = {mag:.0f} ≈ 1 g in counts at ±{rg:g} g", rg
    raise InputError(f"{p}: cannot tell the units: the mean acceleration magnitude is {mag:.4g}, "
                     f"not 1 g in m/s², g or counts; give --units (and --range-g for counts)")


def check_gravity(acc: np.ndarray, units: str, how: str) -> None:
    """Refuse acceleration whose mean magnitude is not about 1 g (wrong units, or no gravity).

    ``units`` and ``how`` (how the units were decided) name the suspect in the message.
    """
    mag = _mean_magnitude(acc)
    if not (0.7 * G0 <= mag <= 1.3 * G0):
        raise InputError(
            f"units {units} ({how}) give a mean acceleration of {mag:.4g} m/s² = {mag / G0:.3g} g, "
            f"not about 1 g; check --units/--range-g (gravity must be in the data to find the "
            f"vertical)")
