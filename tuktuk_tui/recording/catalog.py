"""The catalog: every session's lap, segment and session numbers as one Parquet dataset.

:func:`build_catalog` walks a recordings folder and writes three tables, each a Hive-style
partitioned Parquet dataset (``<table>/vehicle=<vehicle>/date=<YYYY-MM-DD>/<session>.parquet``,
one file per session; the vehicle percent-encoded where a path needs it, as Hive and Spark
escape partition values): ``laps`` and ``segments`` (every metric of
:mod:`tuktuk_tui.recording.lap_metrics`, with speed, run, segment, session and setup label) and
``sessions`` (metadata, data quality, the identified suspension). The build is incremental:
a session whose content hash (SHA-256 of its manifest and sample files) is unchanged is not
evaluated again; a changed one is rewritten, a removed one deleted. ``_catalog.json`` in the
catalog folder keeps the hashes, and the files' sizes and modification times: files not
written since the last build are not read again (``rehash`` reads them anyway).

:func:`query_catalog` runs DuckDB SQL over the dataset with the views ``laps``, ``segments``
and ``sessions`` (partition columns ``vehicle`` VARCHAR and ``date`` DATE included). Any engine
that reads Hive-partitioned Parquet (Spark, Trino) reads the same folders.
"""

from __future__ import annotations

import hashlib
import json
import math
import os
import time
from concurrent.futures import ProcessPoolExecutor
from dataclasses import dataclass, field
from pathlib import Path

from tuktuk_tui.errors import InputError

__all__ = ["TABLES", "BuildResult", "build_catalog", "query_catalog", "catalog_filter",
           "content_hash", "partition_value"]

TABLES = ("laps", "segments", "sessions")
_STATE = "_catalog.json"
_VERSION = 1
#: Characters Hive and Spark escape in a partition value (plus '%' itself and controls).
_ESCAPE = set('"#%\'*/:=?\\{}[]^') | {chr(c) for c in range(32)} | {"\x7f"}


def partition_value(text: str) -> str:
    """A partition folder value: Hive's escaping (``%XX``) of the characters a path cannot hold.

    >>> partition_value("tuk-tuk 7/B")
    'tuk-tuk 7%2FB'
    """
    text = text or "unknown"
    return "".join(f"%{ord(ch):02X}" if ch in _ESCAPE else ch for ch in text)


def _content_files(folder: Path) -> list[str]:
    """The files a session's numbers depend on: the manifest and the samples."""
    return sorted(n for n in os.listdir(folder)
                  if n == "manifest.json" or (n.startswith("samples.csv")
                                              and not n.endswith(".tmp")))


def _stat_key(folder: Path) -> list:
    """(name, size, mtime_ns) of the content files: unchanged means not read again."""
    out = []
    for name in _content_files(folder):
        st = (folder / name).stat()
        out.append([name, st.st_size, st.st_mtime_ns])
    return out


def content_hash(folder: Path) -> str:
    """SHA-256 of a session's manifest and sample files (what its numbers depend on)."""
    h = hashlib.sha256()
    for name in _content_files(folder):
        h.update(name.encode() + b"\0")
        with open(folder / name, "rb") as fh:
            for chunk in iter(lambda: fh.read(1 << 20), b""):
                h.update(chunk)
    return h.hexdigest()


@dataclass
class BuildResult:
    """What a build did: session folder names per outcome, and the time it took."""

    added: list = field(default_factory=list)
    changed: list = field(default_factory=list)
    unchanged: list = field(default_factory=list)
    removed: list = field(default_factory=list)
    failed: list = field(default_factory=list)  # (folder, one-line reason)
    seconds: float = 0.0


def _rows(path: str) -> dict:
    """Catalog rows of one session (run in a worker process)."""
    from analysis.errors import AnalysisInputError
    from tuktuk_tui.recording.lap_metrics import lap_metrics

    try:
        m = lap_metrics(path)
    except (InputError, AnalysisInputError) as exc:
        return {"error": str(exc)}
    s = m.session
    sid = s["folder"]
    common = {"session_id": sid, "session": s["name"], "setup": s["setup"]}
    laps = [dict(common, **r) for r in m.laps]
    segments = [dict(common, **r) for r in m.segments]
    ident = {k: v for k, v in m.identification.items() if k != "error"}
    session = dict(common, path=s["path"], created=s["created"], rate_hz=s["rate_hz"],
                   range_g=s["range_g"], fs_hz=s["fs_hz"], duration_s=s["duration_s"],
                   n_laps=s["n_laps"], frames=s["frames"], lost_frames=s["lost_frames"],
                   gaps=s["gaps"], resampled=s["resampled"], warnings=list(s["warnings"]),
                   identification_error=m.identification.get("error"),
                   **{k: ident.get(k) for k in ("k_s", "k_s_std", "C_s", "C_s_std", "k_t",
                                                "k_t_std", "xi_s", "f_body_hz", "m_s")})
    return {"vehicle": s["vehicle"], "date": s["date"] or "0000-00-00",
            "tables": {"laps": laps, "segments": segments, "sessions": [session]}}


_TEXT = {"session_id", "session", "setup", "error", "segment", "path", "created",
         "identification_error"}
_INTEGER = {"lap", "run", "segment_index", "n_laps", "frames", "lost_frames", "gaps"}
_FLAG = {"body_at_band_edge", "wheel_at_band_edge", "resampled"}


def _arrow_type(name: str):
    """The column's type, fixed by name: every session's file has the same schema."""
    import pyarrow as pa

    if name in _TEXT:
        return pa.string()
    if name in _INTEGER:
        return pa.int64()
    if name in _FLAG:
        return pa.bool_()
    if name == "warnings":
        return pa.list_(pa.string())
    return pa.float64()


def _write_table(rows: list, target: Path) -> None:
    """One Parquet file, written to a temporary name and renamed (never half a file)."""
    import pyarrow as pa
    import pyarrow.parquet as pq

    clean = [{k: (None if isinstance(v, float) and not math.isfinite(v) else v)
              for k, v in r.items()} for r in rows]
    schema = pa.schema([(k, _arrow_type(k)) for k in clean[0]])
    table = pa.Table.from_pylist(clean, schema=schema)
    target.parent.mkdir(parents=True, exist_ok=True)
    tmp = target.with_name(target.name + ".tmp")
    pq.write_table(table, tmp)
    os.replace(tmp, target)


def _load_state(out: Path) -> dict:
    try:
        state = json.loads((out / _STATE).read_text(encoding="utf-8"))
    except FileNotFoundError:
        return {"version": _VERSION, "sessions": {}}
    except (OSError, ValueError) as exc:
        raise InputError(f"{out / _STATE} is unreadable ({exc}); remove the catalog folder and "
                         "build again") from exc
    if state.get("version") != _VERSION:
        return {"version": _VERSION, "sessions": {}}
    return state


def _save_state(out: Path, state: dict) -> None:
    tmp = out / (_STATE + ".tmp")
    tmp.write_text(json.dumps(state, indent=1, sort_keys=True), encoding="utf-8")
    os.replace(tmp, out / _STATE)


def _drop(out: Path, files: list) -> None:
    for rel in files:
        try:
            (out / rel).unlink()
        except FileNotFoundError:
            pass


def _make_catalog_folder(root: Path, out: Path) -> None:
    """Create the catalog folder, refusing the recordings folder itself or a session in it."""
    if out.resolve() == root.resolve() or (out / "manifest.json").exists():
        raise InputError(f"--out {out}: that is the recordings folder or a session; choose "
                         "another folder for the catalog")
    try:
        out.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise InputError(f"--out {out}: cannot create it ({exc.strerror})") from exc


def build_catalog(recordings: str | Path, out: str | Path, *, jobs: int | None = None,
                  rehash: bool = False) -> BuildResult:
    """Write or update the catalog of every session folder under ``recordings``.

    Parameters
    ----------
    recordings : path
        Folder of session folders.
    out : path
        Catalog folder (created if missing).
    jobs : int, optional
        Worker processes evaluating new or changed sessions (default: the CPU count, at most 4).
    rehash : bool
        Hash every session's files, also those whose sizes and modification times are as
        catalogued (default: only those that changed on disk are read).
    """
    from tuktuk_tui.recording.listing import list_sessions

    start = time.perf_counter()
    root, out = Path(recordings), Path(out)
    if not root.is_dir():
        raise InputError(f"{root}: no such folder; give the folder that holds the recordings")
    _make_catalog_folder(root, out)
    state = _load_state(out)
    known = state["sessions"]
    result = BuildResult()
    todo = []
    present = set()
    for info in list_sessions(root):
        sid = info.path.name
        present.add(sid)
        entry = known.get(sid)
        stat = _stat_key(info.path)
        intact = entry is not None and all((out / f).exists() for f in entry.get("files", []))
        # Same names, sizes and modification times as when catalogued: the files were not
        # written since, so they are not read again (``rehash`` reads them all anyway).
        if intact and not rehash and entry.get("stat") == stat:
            result.unchanged.append(sid)
            continue
        digest = content_hash(info.path)
        if intact and entry.get("hash") == digest:
            entry["stat"] = stat
            result.unchanged.append(sid)
            continue
        todo.append((sid, info.path, digest, entry is not None, stat))
    for sid in sorted(set(known) - present):
        _drop(out, known.pop(sid).get("files", []))
        result.removed.append(sid)
    jobs = jobs or min(4, os.cpu_count() or 1)
    paths = [str(t[1]) for t in todo]
    if jobs > 1 and len(todo) > 1:
        with ProcessPoolExecutor(max_workers=jobs) as pool:
            outcomes = list(pool.map(_rows, paths))
    else:
        outcomes = [_rows(p) for p in paths]
    for (sid, _path, digest, was_known, stat), rows in zip(todo, outcomes):
        if was_known:
            _drop(out, known.get(sid, {}).get("files", []))
        if "error" in rows:
            known[sid] = {"hash": digest, "stat": stat, "files": [], "error": rows["error"]}
            result.failed.append((sid, rows["error"]))
            continue
        part = f"vehicle={partition_value(rows['vehicle'])}/date={rows['date']}"
        files = []
        for table in TABLES:
            if not rows["tables"][table]:
                continue  # a session without laps has no lap rows (its session row says so)
            rel = f"{table}/{part}/{partition_value(sid)}.parquet"
            _write_table(rows["tables"][table], out / rel)
            files.append(rel)
        known[sid] = {"hash": digest, "stat": stat, "files": files}
        (result.changed if was_known else result.added).append(sid)
    _save_state(out, state)
    result.seconds = time.perf_counter() - start
    return result


def catalog_filter(catalog: str | Path, *, vehicle: str | None = None, date: str | None = None,
                   setup: str | None = None) -> set[str]:
    """Session folder names whose vehicle, date (YYYY-MM-DD) and setup label match.

    Each given value is matched case-insensitively as a substring (``vehicle="tuk 7"``), passed
    to DuckDB as a parameter (a label is data, never SQL). This is the recordings list's
    filter.
    """
    where, params = [], []
    for column, value in (("vehicle", vehicle), ("CAST(date AS VARCHAR)", date),
                          ("setup", setup)):
        if value:
            where.append(f"{column} ILIKE ?")
            params.append("%" + value.replace("\\", "\\\\").replace("%", "\\%")
                          .replace("_", "\\_") + "%")
    sql = "SELECT session_id FROM sessions"
    if where:
        sql += " WHERE " + " AND ".join(w + " ESCAPE '\\'" for w in where)
    _, rows = query_catalog(catalog, sql, params)
    return {r[0] for r in rows}


def query_catalog(catalog: str | Path, sql: str, params: list | None = None):
    """Run ``sql`` (with ``?`` ``params``) over the catalog's views; return (columns, rows)."""
    import duckdb

    base = Path(catalog)
    if not (base / _STATE).is_file():
        raise InputError(f"{base}: not a catalog (no {_STATE}); build one with "
                         "`tuktuk catalog build RECORDINGS_DIR --out DIR`")
    con = duckdb.connect(":memory:")
    try:
        for table in TABLES:
            files = list((base / table).glob("*/*/*.parquet"))
            if not files:
                continue
            pattern = str(base / table / "*" / "*" / "*.parquet").replace("'", "''")
            con.execute(f"CREATE VIEW {table} AS SELECT * FROM read_parquet('{pattern}', "
                        "hive_partitioning = true, union_by_name = true, "
                        "hive_types = {'vehicle': VARCHAR, 'date': DATE})")
        try:
            cur = con.execute(sql, params or [])
        except duckdb.Error as exc:
            first = str(exc).strip().splitlines()[0] if str(exc).strip() else type(exc).__name__
            raise InputError(f"SQL: {first}; the views are {', '.join(TABLES)}") from exc
        if cur.description is None:
            return [], []
        return [d[0] for d in cur.description], cur.fetchall()
    finally:
        con.close()
