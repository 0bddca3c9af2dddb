"""Write a :class:`analysis.report.Report` as a bundle a researcher can publish.

One document model, several renderings:

- ``report.md`` with ``figures/*.png`` beside it, tables in Markdown (user text literal);
- ``report.html``: one self-contained file, the PNG figures embedded as base64;
- ``report.json``: everything, including the spectra arrays and every number's trace;
- ``tables/*.csv``: each table in full precision (text cells neutralised for spreadsheets);
- ``figures/*.png`` (300 dpi) and ``figures/*.svg`` (vector): matplotlib (Agg) figures;
- ``paper/`` with ``--paper``: LaTeX booktabs tables and a methods paragraph.

The bundle is rendered in memory, written into a fresh folder beside the target and renamed
into place, so it is whole or absent (a full disk leaves the previous bundle as it was).

The tables come from :mod:`tuktuk_tui.bundle.tables`, the Markdown and HTML from
:mod:`tuktuk_tui.bundle.document`, the figures from :mod:`tuktuk_tui.bundle.figures`.

Reproducibility: two runs on the same recording give byte-identical files except for ONE
field, ``provenance.generated_at`` in ``report.json`` (fixed by ``SOURCE_DATE_EPOCH`` when
set). PNGs are written without the ``Software`` text chunk, SVGs without a date and with a
fixed id salt, both with fixed sizes and fonts,
JSON with sorted keys, CSV with ``repr`` floats and ``\\n`` line ends.

Loading a recording goes through ``tuktuk_tui.recording.session.Session`` (the acquisition owner's
reader); :func:`recording_files` hashes the folder's files for the provenance.
"""

from __future__ import annotations

import dataclasses
import errno
import datetime as _dt
import hashlib
import json
import math
import os
from pathlib import Path
from typing import Any, Sequence

from tuktuk_tui.bundle.document import render_html, render_markdown
from tuktuk_tui.bundle.report_figures import render_figures
from tuktuk_tui.bundle.tables import report_tables, table_csv
from tuktuk_tui.errors import InputError

__all__ = [
    "FORMATS",
    "BUNDLE_ENTRIES",
    "BundleWriteError",
    "bundle_files",
    "report_to_dict",
    "write_bundle",
    "recording_files",
    "load_recording",
    "make_report",
    "generated_at_now",
    "refuse_links_out",
]

#: Output formats ``--format`` accepts. CSV tables are always written; PNG figures whenever
#: Markdown or HTML is (both show them).
FORMATS = ("md", "html", "json", "csv", "png")


# --------------------------------------------------------------------------- JSON


def _jsonable(obj: Any) -> Any:
    """Dataclasses → dicts, tuples → lists, NaN/inf → None (JSON has no NaN)."""
    if dataclasses.is_dataclass(obj) and not isinstance(obj, type):
        return {f.name: _jsonable(getattr(obj, f.name)) for f in dataclasses.fields(obj)}
    if isinstance(obj, (list, tuple)):
        return [_jsonable(x) for x in obj]
    if isinstance(obj, dict):
        return {str(k): _jsonable(v) for k, v in obj.items()}
    if isinstance(obj, bool) or obj is None or isinstance(obj, str):
        return obj
    if isinstance(obj, int):
        return int(obj)
    if isinstance(obj, float):
        return obj if math.isfinite(obj) else None
    try:  # numpy scalars
        as_float = float(obj)
    except (TypeError, ValueError):
        return str(obj)
    return as_float if math.isfinite(as_float) else None


def report_to_dict(report) -> dict:
    """The whole report as JSON-ready nested dicts (NaN becomes null)."""
    return {"schema": "tuktuk-report/1", "report": _jsonable(report)}



# --------------------------------------------------------------------------- bundle


#: What a bundle folder holds. A folder with anything else in it is not a bundle and is never
#: replaced (``--out ~`` must not cost anyone their home folder).
BUNDLE_ENTRIES = frozenset({"report.md", "report.html", "report.json", "tables", "figures", "paper"})


class BundleWriteError(Exception):
    """The bundle could not be written (disk full, no permission): nothing was changed.

    The command line shows it as one line with exit code 1 (the input was fine; the disk
    was not).
    """


def bundle_files(report, formats: Sequence[str], *, paper: bool = False) -> dict[str, bytes]:
    """Every file of the bundle, relative path -> bytes, rendered in memory."""
    files: dict[str, bytes] = {}
    tables = {t.name: t for t in report_tables(report)}
    for t in tables.values():
        files[f"tables/{t.name}.csv"] = table_csv(t).encode("utf-8")
    figures = {}
    if {"md", "html", "png"} & set(formats) or paper:
        figures = render_figures(report, pdf=paper)
        for name, fig in figures.items():
            files[f"figures/{name}.png"] = fig.png
            files[f"figures/{name}.svg"] = fig.svg
    if "md" in formats:
        files["report.md"] = render_markdown(report, tables, tuple(figures)).encode("utf-8")
    if "html" in formats:
        files["report.html"] = render_html(report, tables, figures).encode("utf-8")
    if "json" in formats:
        text = json.dumps(report_to_dict(report), sort_keys=True, indent=1, ensure_ascii=False)
        files["report.json"] = (text + "\n").encode("utf-8")
    if paper:
        from tuktuk_tui.bundle.paper import paper_files

        files.update(paper_files(report, tables, figures))
    return files


def _target(out: Path) -> Path:
    """``out`` checked: not a link, not a file, empty or a bundle; its parent created."""
    if out.is_symlink():
        raise InputError(f"{out} is a symbolic link; give a real folder as --out (a bundle is "
                         "never written through a link)")
    if out.exists() and not out.is_dir():
        raise InputError(f"{out} is not a folder; choose another --out")
    if out.is_dir():
        foreign = sorted(p.name for p in out.iterdir() if p.name not in BUNDLE_ENTRIES)
        if foreign:
            raise InputError(f"{out} holds files that are not a report bundle ({', '.join(foreign[:3])}"
                             f"{' …' if len(foreign) > 3 else ''}); give a new or empty --out")
    try:
        out.parent.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise InputError(f"cannot create output folder {out.parent}: {exc.strerror}; choose "
                         "another --out") from exc
    return out


def _publish(out: Path, files: dict[str, bytes]) -> None:
    """Write ``files`` into a fresh folder beside ``out``, then rename it into place.

    A failure at any point (a full disk included) removes the fresh folder and leaves ``out``
    as it was: no partial bundle, and the previous bundle intact.
    """
    import secrets
    import shutil

    tmp = out.with_name(f".{out.name}.{secrets.token_hex(4)}.tmp")
    old = None
    try:
        tmp.mkdir()
        for rel, data in sorted(files.items()):
            path = tmp / rel
            path.parent.mkdir(parents=True, exist_ok=True)
            with open(path, "xb") as fh:  # never through a link: the folder is new
                fh.write(data)
        if out.exists():
            old = out.with_name(f".{out.name}.{secrets.token_hex(4)}.old")
            os.rename(out, old)
        os.rename(tmp, out)
    except OSError as exc:
        shutil.rmtree(tmp, ignore_errors=True)
        if old is not None and not out.exists():
            os.rename(old, out)
        if exc.errno in (errno.ENOSPC, errno.EDQUOT):
            raise BundleWriteError(f"disk full writing the report to {out}: nothing was written"
                                   f"{' and the previous bundle is intact' if out.exists() else ''}"
                                   "; free some space and run again") from exc
        raise BundleWriteError(f"cannot write the report to {out}: {exc.strerror or exc}; "
                               "nothing was written; choose another --out") from exc
    if old is not None:
        shutil.rmtree(old, ignore_errors=True)


def write_bundle(report, out_dir: Path | str, formats: Sequence[str] = ("md", "html", "json"),
                 *, paper: bool = False) -> list[Path]:
    """Write the report bundle as the folder ``out_dir``; return the paths written, sorted.

    The bundle is rendered in memory, written into a fresh folder beside ``out_dir`` and
    renamed into place: a bundle is whole or not there. An existing bundle at ``out_dir`` is
    replaced; a folder holding anything else is refused.

    Parameters
    ----------
    report : analysis.report.Report
    out_dir : path
        The bundle folder (its parent is created if missing).
    formats : sequence of str
        Any of :data:`FORMATS`. CSV tables are always written; PNG and SVG figures whenever
        ``md``, ``html`` or ``png`` is asked for.
    paper : bool
        Add ``paper/``: LaTeX (booktabs) tables, the methods paragraph, vector figures.

    Raises
    ------
    InputError
        An unknown format, or an ``out_dir`` that is a link, a file or not a bundle.
    BundleWriteError
        Writing failed (disk full, permissions); nothing was changed.
    """
    unknown = [f for f in formats if f not in FORMATS]
    if unknown or not formats:
        raise InputError(
            f"unknown report format {', '.join(unknown) or '(none)'}; choose from {', '.join(FORMATS)}"
        )
    out = _target(Path(out_dir))
    files = bundle_files(report, formats, paper=paper)
    _publish(out, files)
    return sorted(out / rel for rel in files)


# --------------------------------------------------------------------------- recording


def recording_files(folder: Path | str, *, exclude: Sequence[Path] = ()):
    """sha256 of every regular file directly in a recording folder (sorted by name).

    Sub-folders (a report written inside the recording, for instance) are not part of the
    recording and are skipped, as are paths in ``exclude``.
    """
    from analysis.report import FileHash

    root = Path(folder)
    excluded = {Path(p).resolve() for p in exclude}
    out = []
    for path in sorted(root.iterdir(), key=lambda p: p.name):
        if not path.is_file() or path.resolve() in excluded or path.name.endswith(".tmp"):
            continue
        digest = hashlib.sha256()
        with path.open("rb") as fh:
            for chunk in iter(lambda: fh.read(1 << 20), b""):
                digest.update(chunk)
        out.append(FileHash(name=path.name, size_bytes=path.stat().st_size, sha256=digest.hexdigest()))
    return tuple(out)


def load_recording(path: Path | str):
    """Read a session folder into an :class:`analysis.report.RecordingData`.

    Goes through ``tuktuk_tui.recording.session.Session`` (samples.csv, or raw.bin re-decoded).
    Raises :class:`InputError` with one clear line for a missing folder, a folder that is
    not a recording, a missing or corrupt manifest (a report needs the laps), or no samples.
    Problems the session reader tolerates (a truncated last line) become report warnings.
    """
    import warnings

    import numpy as np

    from analysis.errors import AnalysisInputError
    from analysis.report import Gap, Lap, RecordingData, Segment
    from tuktuk_tui.recording import session as _session

    folder = Path(path)
    if not folder.exists():
        raise InputError(f"no recording at {folder}; give a session folder (one with manifest.json)")
    if not folder.is_dir():
        raise InputError(f"{folder} is a file, not a recording; give the session folder that holds it")
    with warnings.catch_warnings():
        # The session reader warns about what it tolerates; the report lists it instead.
        warnings.simplefilter("ignore", _session.SessionWarning)
        sess = _session.Session.open(folder)
        fatal = [p for p in sess.problems if _session.MANIFEST in p]
        if fatal:
            raise InputError(f"{folder}: {fatal[0].split(';')[0]}; a report needs the laps in a "
                             f"valid {_session.MANIFEST} (restore it from a backup, or re-record)")
        block = sess.samples()
    manifest = sess.manifest
    problems = list(dict.fromkeys(sess.problems))
    if len(block) < 2:
        raise InputError(f"{folder} holds {len(block)} samples; record for longer before a report")
    t_sorted = np.sort(block.t)
    span = float(t_sorted[-1] - t_sorted[0]) + float(np.median(np.diff(t_sorted)))
    if not span >= 1.0:
        # Nothing in a bundle could be evaluated (every table "not evaluated", exit 0 before).
        raise InputError(f"{folder} holds {len(block)} samples ({span:.3g} s); a report needs at "
                         "least 1 s (ISO 2631-1's 1 s running r.m.s.); record for longer")
    t, seat, diff = block.t, block.seat.astype(float), block.diff.astype(float)
    seq, flags = block.seq, block.flags
    order = np.argsort(t, kind="stable")
    keep = np.concatenate([[True], np.diff(t[order]) > 0])
    if not np.all(order == np.arange(t.size)) or not np.all(keep):
        dropped = int(np.count_nonzero(~keep))
        problems.append("samples sorted by time" + (
            f", {dropped} with repeated times dropped" if dropped else ""))
        order = order[keep]
        t, seat, diff, seq, flags = t[order], seat[order], diff[order], seq[order], flags[order]
    # A sensor whose ok flag (protocol bit0 seat, bit1 diff) is never set was not there.
    if flags.size and not np.any(flags & 0x01):
        seat[:] = np.nan
        problems.append("seat sensor flagged not ok in every sample: seat not recorded")
    diff_present = bool(flags.size == 0 or np.any(flags & 0x02))
    device = manifest.get("device") or {}
    t_last = float(t[-1])
    laps = []
    for entry in manifest.get("laps", []):
        try:
            lap_id = int(entry["id"])
            t0 = float(entry["t_start"])
            t1 = entry.get("t_end")
            if t1 is None:
                t1 = t_last
                problems.append(f"lap {lap_id} was never ended: it runs to the last sample")
            segs = tuple(Segment(str(n), float(a), float(b) if math.isfinite(b) else float(t1))
                         for n, a, b in sess.segment_ranges(lap_id))
            dist = entry.get("distance_m")
            laps.append(Lap(lap_id, float(entry.get("speed_kmh") or math.nan), int(entry.get("run") or 0),
                            None if dist is None else float(dist), t0, float(t1), segs))
        except (KeyError, TypeError, ValueError) as exc:
            raise InputError(f"{folder}: lap entry {entry!r:.80} in {_session.MANIFEST} is malformed "
                             f"({type(exc).__name__}); fix it with the app's lap editor") from exc
    gaps = []
    for g in manifest.get("gaps", []):
        try:
            gaps.append(Gap(float(g["t_start"]), float(g["t_end"]), int(g.get("lost_frames", 0))))
        except (KeyError, TypeError, ValueError):
            problems.append(f"a gap entry in {_session.MANIFEST} is malformed and was skipped")
    rate_hz = _manifest_number(device, "rate_hz", problems, "the rate is taken from the time stamps")
    range_g = _manifest_number(device, "range_g", problems, "clipping at the rail is not checked")
    meta = {k: manifest.get(k) for k in ("vehicle", "created", "notes", "status") if manifest.get(k)}
    if device.get("firmware"):
        meta["firmware"] = device["firmware"]
    try:
        return RecordingData.from_arrays(
            t, seat, diff if diff_present else None,
            fs=rate_hz,
            seq=seq, flags=flags, laps=laps, gaps=gaps, name=folder.resolve().name,
            range_g=range_g,
            metadata=meta, problems=problems,
        )
    except AnalysisInputError as exc:
        raise InputError(f"{folder}: {exc}") from exc


def _manifest_number(device: dict, key: str, problems: list, consequence: str) -> float | None:
    """A positive number from the manifest's device entry, or None with a problem noted."""
    value = device.get(key)
    if value is None or value == "":
        return None
    try:
        number = float(value)
    except (TypeError, ValueError):
        number = math.nan
    if not (math.isfinite(number) and number > 0):
        problems.append(f"device {key} {value!r} in manifest.json is not a positive number: "
                        f"ignored, {consequence}")
        return None
    return number


def refuse_links_out(folder: Path | str) -> None:
    """Raise :class:`InputError` when an entry of the recording links outside it.

    A report reads and hashes only the recording's own files: a ``samples.csv`` that is a
    link to ``/home/someone/other.csv`` would put another file's numbers and hash in it.
    """
    root = Path(folder)
    if not root.is_dir():
        return  # the loader says what is wrong with it
    inside = root.resolve()
    links = sorted(p.name for p in root.iterdir() if p.is_symlink()
                   and inside not in p.resolve().parents)
    if links:
        raise InputError(f"{root}: {', '.join(links)} links outside the recording; a report reads "
                         "only the recording's own files (copy the file into the folder)")


def generated_at_now() -> str:
    """The report's one timestamp: now in UTC, or ``SOURCE_DATE_EPOCH`` when set."""
    epoch = os.environ.get("SOURCE_DATE_EPOCH")
    if epoch is not None:
        try:
            moment = _dt.datetime.fromtimestamp(int(epoch), tz=_dt.timezone.utc)
        except (ValueError, OverflowError, OSError) as exc:
            raise InputError(f"SOURCE_DATE_EPOCH={epoch!r} is not a Unix time; unset it") from exc
    else:
        moment = _dt.datetime.now(tz=_dt.timezone.utc)
    return moment.replace(microsecond=0).isoformat().replace("+00:00", "Z")


def make_report(path: Path | str, settings=None, *, generated_at: str | None = None):
    """Load a recording folder and build its :class:`analysis.report.Report`."""
    from analysis.report import build_report
    from tuktuk_tui import __version__

    refuse_links_out(path)
    data = load_recording(path)
    files = recording_files(path)
    return build_report(
        data,
        settings,
        files=files,
        tool_version=__version__,
        generated_at=generated_at if generated_at is not None else generated_at_now(),
    )
