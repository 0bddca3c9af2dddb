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

import errno
import datetime as _dt
import hashlib
import json
import os
from pathlib import Path
from typing import Sequence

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
    "make_report",
    "generated_at_now",
    "refuse_links_out",
]

#: Output formats ``--format`` accepts. CSV tables are always written; PNG figures whenever
#: Markdown or HTML is (both show them).
FORMATS = ("md", "html", "json", "csv", "png")


# --------------------------------------------------------------------------- JSON


def report_to_dict(report) -> dict:
    """The whole report as JSON-ready nested dicts (NaN becomes null)."""
    from tuktuk_tui.jsonout import to_jsonable

    return {"schema": "tuktuk-report/1", "report": to_jsonable(report)}



# --------------------------------------------------------------------------- bundle


#: What a bundle folder holds. A folder with anything else in it is not a bundle and is never
#: replaced (``--out ~`` must not cost anyone their home folder).
BUNDLE_ENTRIES = frozenset({"report.md", "report.html", "report.json", "tables", "figures", "paper"})


class BundleWriteError(Exception):
    """The bundle could not be written (disk full, no permission): nothing was changed.

    The command line shows it as one line with exit code 1 (the input was fine; the disk
    was not).
    """


def bundle_files(report, formats: Sequence[str], *, paper: bool = False,
                 road=None) -> dict[str, bytes]:
    """Every file of the bundle, relative path -> bytes, rendered in memory.

    ``road``: the recording's :class:`~tuktuk_tui.recording.road_events.RoadEvents` (shock
    table, time history per lap, shock counts in the comfort matrix), or None to leave them out.
    """
    from tuktuk_tui.bundle.road_tables import bundle_tables, road_json
    from tuktuk_tui.bundle.time_history_figures import time_history_figures

    files: dict[str, bytes] = {}
    tables = bundle_tables({t.name: t for t in report_tables(report)}, road)
    for t in tables.values():
        files[f"tables/{t.name}.csv"] = table_csv(t).encode("utf-8")
    figures = {}
    if {"md", "html", "png"} & set(formats) or paper:
        figures = render_figures(report, pdf=paper) | time_history_figures(road, pdf=paper)
        for name, fig in figures.items():
            files[f"figures/{name}.png"] = fig.png
            files[f"figures/{name}.svg"] = fig.svg
    if "md" in formats:
        files["report.md"] = render_markdown(report, tables, tuple(figures), road).encode("utf-8")
    if "html" in formats:
        files["report.html"] = render_html(report, tables, figures, road).encode("utf-8")
    if "json" in formats:
        data = report_to_dict(report)
        if road is not None:
            data["road_events"] = road_json(road)
        text = json.dumps(data, sort_keys=True, indent=1, ensure_ascii=False)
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
                 *, paper: bool = False, road=None) -> list[Path]:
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
    road : RoadEvents, optional
        Shocks and time histories (:func:`tuktuk_tui.recording.road_events.road_events`).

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
    files = bundle_files(report, formats, paper=paper, road=road)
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


def make_report(path: Path | str, settings=None, *, generated_at: str | None = None,
                calibrate_gravity: bool = False):
    """Load a recording folder and build its :class:`analysis.report.Report`.

    ``calibrate_gravity`` scales each sensor so that its static gravity is 1 g.
    """
    from analysis.report import build_report
    from tuktuk_tui import __version__

    from tuktuk_tui.recording.loader import report_data

    refuse_links_out(path)
    data = report_data(path, calibrate_gravity=calibrate_gravity)
    files = recording_files(path)
    return build_report(
        data,
        settings,
        files=files,
        tool_version=__version__,
        generated_at=generated_at if generated_at is not None else generated_at_now(),
    )
