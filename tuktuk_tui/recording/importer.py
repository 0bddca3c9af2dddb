"""Read accelerometer text files written by other tools (sessions: :mod:`.loader`).

Text files: comma, semicolon, tab or space separated; with or without a header line (and blank or
title lines before it); decimal commas; a trailing separator; CRLF. Time from a column in seconds
or milliseconds, a wall clock ``HH:MM:SS:mmm`` / ``HH:MM:SS.sss``, a per-row interval column
(``dt`` in ms, like the bus-phone files), or a rate given with ``fs``. Units m/s², g or raw counts,
detected from the gravity magnitude and always checked against it.

The result, :class:`ImportedRecording`, is still raw (gravity in, possibly irregular):
:func:`tuktuk_tui.recording.loader.open_recording` prepares it.

Every problem a user can fix raises :class:`tuktuk_tui.errors.InputError` with one line that says
what is wrong and what to do.
"""

from __future__ import annotations

import math
import re
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from tuktuk_tui.errors import InputError

__all__ = ["G0", "UNITS", "ImportedRecording", "check_gravity", "load_text"]

G0 = 9.80665
#: Accepted ``units`` values.
UNITS = ("m/s^2", "g", "counts")
_CLOCK = re.compile(r"^(\d{1,2}):(\d{2}):(\d{2})(?:([:.,])(\d+))?$")
_NUMBER = re.compile(r"^[+-]?(\d+([.,]\d*)?|[.,]\d+)([eE][+-]?\d+)?$")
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


def _read_lines(p: Path) -> list[str]:
    import stat

    try:
        mode = p.stat().st_mode
        if not stat.S_ISREG(mode):
            # A FIFO or a device would block the read (or never end): not a recording.
            raise InputError(f"{p}: not a regular file (a pipe or a device); save the data to "
                             "a file first")
        raw = p.read_bytes()
    except OSError as exc:
        raise InputError(f"{p}: cannot read ({exc.strerror}); check the path and permissions") from exc
    if p.suffix == ".gz":
        import gzip

        try:
            raw = gzip.decompress(raw)
        except OSError as exc:
            raise InputError(f"{p}: damaged gzip file ({exc})") from exc
    if raw[:2] in (b"\xff\xfe", b"\xfe\xff"):
        # UTF-16 with its byte-order mark (Windows "Unicode" text): not binary.
        return [ln.strip() for ln in raw.decode("utf-16").splitlines()]
    if b"\x00" in raw[:4096]:
        raise InputError(f"{p}: looks binary, not a text file of numbers; export it as CSV first")
    try:
        text = raw.decode("utf-8-sig")
    except UnicodeDecodeError:
        text = raw.decode("latin-1")
    return [ln.strip() for ln in text.splitlines()]


def _pick_separator(lines: list[str]) -> str | None:
    sample = lines[:200]
    for sep in (";", "\t", ","):
        counts = [ln.count(sep) for ln in sample]
        if counts and min(counts[len(counts) // 2:]) > 0:
            return sep
    return None  # whitespace


def _split(line: str, sep: str | None) -> list[str]:
    parts = line.split(sep) if sep else line.split()
    return [s.strip().strip('"').strip("'").strip() for s in parts]


def _is_value(tok: str) -> bool:
    return bool(_NUMBER.match(tok) or _CLOCK.match(tok))


def _clock_seconds(tokens: list[str]) -> np.ndarray:
    out = np.empty(len(tokens))
    for i, tok in enumerate(tokens):
        m = _CLOCK.match(tok)
        if not m:
            raise InputError(f"time value {tok!r} on data row {i + 1} is not HH:MM:SS[:mmm]")
        h, mi, s, sep, frac = m.groups()
        sub = 0.0
        if frac:
            # The last field is the decimal fraction of the second whatever its digit count
            # and separator: Physics Toolbox writes HH:MM:SS:mmm (3 digits) or :ffff (4).
            sub = float("0." + frac)
        out[i] = int(h) * 3600 + int(mi) * 60 + int(s) + sub
    wrap = np.diff(out) < -12 * 3600  # past midnight
    if wrap.any():
        out[1:] += 86400.0 * np.cumsum(wrap)
    return out


def _column_floats(tokens: list[str], decimal: str, name: str) -> np.ndarray:
    if decimal == ",":
        tokens = [t.replace(",", ".") for t in tokens]
    try:
        return np.array([float(t) if t else math.nan for t in tokens])
    except ValueError:
        bad = next(t for t in tokens if t and not _NUMBER.match(t.replace(",", ".")))
        raise InputError(f"column {name!r} holds {bad!r}, not a number; fix the file or choose "
                         f"other columns") from None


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
                      "angle", "euler", "lin", "gravity", "grav", "orient"):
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


class _Table:
    """The cells of a delimited text file: separator, header, decimal mark, columns.

    The body is parsed by :func:`numpy.loadtxt` when it is regular (fast: 300k rows in well under
    a second); otherwise, or to find out exactly what is wrong, token by token.
    """

    def __init__(self, lines: list[str], p: Path):
        self.p = p
        self.sep = _pick_separator(lines)
        head = [_split(ln, self.sep) for ln in lines[:400]]
        self.trailing = all(r and r[-1] == "" for r in head[: min(len(head), 50)])
        if self.trailing:
            # Physics Toolbox ends each line with ';': drop that empty last field.
            head = [r[:-1] if r and r[-1] == "" else r for r in head]
        # Header: the last non-numeric line before the first all-numeric one (titles skipped).
        first = next((i for i, r in enumerate(head) if r and all(_is_value(t) or t == "" for t in r)
                      and any(t for t in r)), None)
        if first is None:
            raise InputError(f"{p}: no row of numbers found; is this an accelerometer text file?")
        self.header = first > 0
        data_head = head[first:]
        widths = [len(r) for r in data_head]
        self.width = max(set(widths), key=widths.count)
        names = head[first - 1] if self.header else [f"col{i + 1}" for i in range(self.width)]
        if len(names) != self.width:
            names = (names + [f"col{i + 1}" for i in range(self.width)])[: self.width]
        self.names = names
        self.decimal = "."
        if self.sep != ",":
            probe = [t for r in data_head[:200] for t in r]
            if any(re.match(r"^[+-]?\d+,\d+$", t) for t in probe):
                self.decimal = ","
        self.is_clock = [i < len(data_head[0]) and _CLOCK.match(data_head[0][i]) is not None
                         for i in range(self.width)]
        self.notes: list[str] = []
        self._body = lines[first:]
        self._floats: dict[int, np.ndarray] = {}
        self._tokens: list[tuple[str, ...]] | None = None
        self.parser = "numpy.loadtxt"
        numeric = [i for i in range(self.width) if not self.is_clock[i]]
        try:
            body = self._body if self.decimal == "." else [ln.replace(",", ".") for ln in self._body]
            arr = np.loadtxt(body, delimiter=self.sep, usecols=numeric, ndmin=2, dtype=float,
                             comments=None, quotechar='"')
            if arr.shape[0] != len(self._body):
                raise ValueError("row count")
            self._floats = {i: arr[:, k] for k, i in enumerate(numeric)}
            self.empty: list[str] = []
            self.n_rows = arr.shape[0]
        except ValueError:
            self.parser = "tokens"
            self._slow()

    def _slow(self) -> None:
        rows = [_split(ln, self.sep) for ln in self._body]
        if self.trailing:
            rows = [r[:-1] if r and r[-1] == "" else r for r in rows]
        bad = [i for i, r in enumerate(rows) if len(r) != self.width]
        if bad:
            if bad == [len(rows) - 1]:
                self.notes.append("the last row is incomplete and was dropped")
                rows = rows[:-1]
            else:
                raise InputError(f"{self.p}: data row {bad[0] + 1} has {len(rows[bad[0]])} fields, "
                                 f"the others {self.width}; the file is ragged (mixed "
                                 f"separators?)")
        self._tokens = list(zip(*rows)) if rows else [() for _ in range(self.width)]
        self.empty = [self.names[i] for i, c in enumerate(self._tokens) if all(t == "" for t in c)]
        self.n_rows = len(rows)

    def floats(self, i: int) -> np.ndarray:
        """Column ``i`` as float64 (empty cells are NaN)."""
        if i not in self._floats:
            self._floats[i] = _column_floats(list(self.tokens(i)), self.decimal, self.names[i])
        return self._floats[i]

    def tokens(self, i: int) -> list[str]:
        """Column ``i`` as the text of its cells."""
        if self._tokens is None:  # fast path: only the clock column is ever read as text
            return [(_split(ln, self.sep) + [""] * self.width)[i] for ln in self._body]
        return list(self._tokens[i])


def load_text(path, *, fs: float | None = None, units: str | None = None,
              range_g: float | None = None) -> ImportedRecording:
    """Read a delimited text file of acceleration (see the module docstring)."""
    p = Path(path)
    lines = [ln for ln in _read_lines(p) if ln and not ln.startswith("#")]
    if not lines:
        raise InputError(f"{p}: the file is empty; nothing to analyse")
    tab = _Table(lines, p)
    sep, decimal, names, header = tab.sep, tab.decimal, tab.names, tab.header
    notes = list(tab.notes)
    empty, n_rows = tab.empty, tab.n_rows
    if n_rows < 3:
        raise InputError(f"{p}: only {n_rows} data rows; too short to analyse")
    groups, time_idx, time_kind = _columns(tab, p, notes)
    channels, used = _channels(tab, groups, p)
    t, time_source = _time_axis(tab, time_idx, time_kind, fs, p, notes)
    first_key = next(iter(channels))
    hinted = _units_from_names(names) if header else None
    full_scale = range_g * G0 if range_g else None
    if units is None:
        units, units_source, rg = _detect_units(channels[first_key], hinted, range_g, p)
        if units == "counts" and full_scale is None:
            full_scale = rg * G0
    else:
        units_source = "--units"
        rg = range_g or 2.0
        if units == "counts" and full_scale is None:
            full_scale = rg * G0
    scale = {"m/s^2": 1.0, "g": G0, "counts": G0 / (32768.0 / (rg or 2.0))}[units]
    for k in channels:
        channels[k] = channels[k] * scale
    check_gravity(channels[first_key], units, units_source)
    return ImportedRecording(
        path=str(p), source_format="text", channels=channels, t=t, fs=fs, units=units,
        units_source=units_source, time_source=time_source, full_scale=full_scale,
        columns=used, separator={None: "whitespace", "\t": "tab"}.get(sep, sep), decimal=decimal,
        header=header, notes=tuple(notes),
        metadata={"rows": n_rows, "columns": names, "empty_columns": empty,
                  "parser": tab.parser},
    )


def _columns(tab: "_Table", p: Path, notes: list) -> tuple[list, int | None, str | None]:
    """Which columns are acceleration (``(prefix, [x, y, z])`` groups) and which is time."""
    width, names, header = tab.width, tab.names, tab.header
    empty, is_clock = tab.empty, tab.is_clock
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
        values = {i: tab.floats(i) for i in numeric}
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
    return groups, time_idx, time_kind


def _channels(tab: "_Table", groups: list, p: Path) -> tuple[dict, dict]:
    """The acceleration arrays of the groups (seat and diff, or the first triplet)."""
    names, empty = tab.names, tab.empty
    channels: dict[str, np.ndarray] = {}
    used: dict[str, list[str]] = {}
    sensor_names = [g[0] for g in groups]
    two = {"seat", "diff"} <= set(sensor_names)
    for prefix, idx in (groups if not two else [g for g in groups if g[0] in ("seat", "diff")]):
        for i in idx:
            if names[i] in empty:
                raise InputError(f"{p}: column {names[i]!r} is empty; the file has no values "
                                 f"for that axis")
        arr = np.column_stack([tab.floats(i) for i in idx])
        nan_rows = int(np.sum(~np.isfinite(arr).all(axis=1)))
        if nan_rows:
            raise InputError(f"{p}: {nan_rows} rows have empty or NaN acceleration values "
                             f"(columns {', '.join(names[i] for i in idx)}); fix or trim the file")
        key = prefix if prefix in ("seat", "diff") else ("accelerometer" if not channels
                                                       else prefix or f"sensor{len(channels) + 1}")
        channels[key] = arr
        used[key] = [names[i] for i in idx]
        if not two:
            break  # one sensor: the first triplet
    return channels, used


def _time_axis(tab: "_Table", time_idx, time_kind, fs, p: Path, notes: list):
    """``(t, time_source)``: the time of each row in s (None when the rate comes from fs)."""
    names = tab.names
    t = None
    time_source = ""
    if time_idx is not None:
        tname = names[time_idx]
        if time_kind == "clock":
            t = _clock_seconds(tab.tokens(time_idx))
            time_source = f"clock column {tname!r} (HH:MM:SS, decimal fraction of the second)"
        else:
            tv = tab.floats(time_idx)
            if not np.all(np.isfinite(tv)):
                raise InputError(f"{p}: the time column {tname!r} has empty or NaN values")
            if time_kind == "dt":
                t = np.cumsum(tv) / 1000.0
                time_source = f"dt column {tname!r} (ms since the previous row, cumulated)"
            else:
                step = float(np.median(np.diff(tv)))
                if time_kind == "ms" or (time_kind != "s" and step >= 0.5):
                    scale = 1e-6 if (time_kind != "ms" and step >= 500) else 1e-3
                    t = (tv - tv[0]) * scale
                    time_source = (f"time column {tname!r} in "
                                   f"{'µs' if scale == 1e-6 else 'ms'} (median step {step:g})")
                else:
                    t = tv - tv[0]
                    time_source = f"time column {tname!r} in s"
        if fs:
            notes.append(f"--fs {fs:g} given: the time column is resampled to it")
    elif fs:
        time_source = f"--fs {fs:g} Hz (no time column)"
    else:
        raise InputError(f"{p}: no time column found; give the sample rate with --fs HZ")
    if t is not None:
        _check_time_steps(t, names[time_idx], p)
    return t, time_source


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
