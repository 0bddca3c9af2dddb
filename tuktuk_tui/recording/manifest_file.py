"""manifest.json of a session folder: a new one, and reading and checking one from disk.

The manifest holds the vehicle, sensors and placement, device settings (rate, range,
firmware), test plan, laps with speed and run, segment marks, gaps, notes and link
statistics. A hand-edited or foreign manifest is checked on reading: lap entries that cannot
be used are left out with a problem (and kept under ``laps_left_out``), one that is damaged
or not a tuktuk manifest is replaced by a placeholder so that the samples are still read.

Examples
--------
>>> m = new_manifest("demo", vehicle="tuk-tuk", created="2026-01-05T10:00:00Z")
>>> m["format"], m["laps"], m["files"]
('tuktuk-session', [], {'raw': 'raw.bin', 'samples': 'samples.csv'})
>>> laps, problems, left_out = checked_laps([{"id": 1, "speed_kmh": 20, "t_start": 1.0,
...                                           "t_end": None}, {"id": "x"}])
>>> [lap["id"] for lap in laps], len(problems), left_out
([1], 1, [{'id': 'x'}])
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np

from tuktuk_tui.errors import InputError
from tuktuk_tui.recording.folder import FORMAT, FORMAT_VERSION, MANIFEST, RAW, SAMPLES

__all__ = ["MAX_LAPS", "MAX_MANIFEST_BYTES", "new_manifest", "placeholder_manifest",
           "read_manifest", "checked_laps"]

#: More laps than any field day holds: a manifest listing more is refused, not evaluated.
MAX_LAPS = 1000
#: A manifest is a few kilobytes; one larger than this is not a tuktuk manifest.
MAX_MANIFEST_BYTES = 8 * 1024 * 1024

_DEFAULT_SENSORS = {
    "seat": {"address": "0x68", "placement": "passenger seat", "mass": "sprung",
             "axes": "z up, x forward"},
    "diff": {"address": "0x69", "placement": "differential housing",
             "mass": "unsprung", "axes": "z up, x forward"},
}


def new_manifest(name: str, *, vehicle: str, created: str, sensors: dict | None = None,
                 test_plan: list | dict | None = None, notes: str = "",
                 device: dict | None = None, port: str = "") -> dict:
    """The manifest of a session that starts recording now (no laps, gaps or samples yet)."""
    return {
        "format": FORMAT,
        "version": FORMAT_VERSION,
        "name": name,
        "vehicle": vehicle,
        "created": created,
        "status": "recording",
        "port": port,
        "sensors": sensors if sensors is not None else json.loads(json.dumps(_DEFAULT_SENSORS)),
        "device": device or {},
        "test_plan": test_plan if test_plan is not None else [],
        "laps": [],
        "gaps": [],
        "notes": notes,
        "stats": {},
        "files": {"raw": RAW, "samples": SAMPLES},
        "t_first": None,
        "t_last": None,
        "frames": 0,
    }


def placeholder_manifest(name: str) -> dict:
    """The manifest a folder opens with when its own is missing or damaged (laps unknown)."""
    return {
        "format": FORMAT, "version": FORMAT_VERSION, "name": name,
        "vehicle": "unknown", "created": "", "status": "damaged", "sensors": {},
        "device": {}, "test_plan": [], "laps": [], "gaps": [], "notes": "",
        "stats": {}, "files": {"raw": RAW, "samples": SAMPLES},
        "t_first": None, "t_last": None, "frames": 0,
    }


def _manifest_text(path: Path) -> str:
    """The manifest's text: UTF-8 (with or without the BOM Windows editors add) or UTF-16."""
    if path.stat().st_size > MAX_MANIFEST_BYTES:
        raise InputError(f"{path}: {path.stat().st_size / 1e6:.0f} MB, too large to be a tuktuk "
                         "manifest (a few kB); check the file")
    raw = path.read_bytes()
    if raw[:2] in (b"\xff\xfe", b"\xfe\xff"):
        return raw.decode("utf-16")
    return raw.decode("utf-8-sig")


def read_manifest(path: Path, problems: list[str]) -> dict | None:
    """The manifest.json at ``path`` as a dict, or ``None`` when it is damaged or foreign.

    What is wrong is appended to ``problems``; a manifest too large or too deep to be a
    tuktuk manifest, or listing more than :data:`MAX_LAPS` laps, raises :class:`InputError`.
    """
    try:
        manifest = json.loads(_manifest_text(path))
        if not isinstance(manifest, dict) or manifest.get("format") != FORMAT:
            problems.append(f"{MANIFEST} is not a tuktuk session manifest")
            return None
    except RecursionError:
        raise InputError(f"{path}: nested too deep to be a tuktuk manifest; "
                         "restore it from a backup") from None
    except (ValueError, UnicodeDecodeError) as exc:
        problems.append(f"{MANIFEST} is damaged ({type(exc).__name__}); laps and labels "
                        "are lost, samples are read")
        return None
    if len(manifest.get("laps") or ()) > MAX_LAPS:
        raise InputError(f"{path}: {len(manifest['laps'])} laps, more than a "
                         f"field test holds (at most {MAX_LAPS}); check the file")
    for key, default in (("laps", []), ("gaps", []), ("device", {}), ("notes", "")):
        manifest.setdefault(key, default)
    manifest["laps"], bad, left_out = checked_laps(manifest["laps"])
    problems.extend(bad)
    if left_out:
        kept = manifest.get("laps_left_out")
        manifest["laps_left_out"] = (kept if isinstance(kept, list) else []) + left_out
    return manifest


def _is_time(value) -> bool:
    """A finite number (not a bool), as a lap's times and speed must be."""
    return (isinstance(value, (int, float)) and not isinstance(value, bool)
            and bool(np.isfinite(value)))


def checked_laps(laps) -> tuple[list, list[str], list]:
    """The well-formed lap entries of a manifest, one problem per entry left out, and the
    entries left out as they were.

    A hand-edited or foreign manifest with ``"laps": "x"``, a lap without ``t_start`` or a
    segment mark without a time cannot be evaluated; the entries that cannot be used are
    left out with a problem instead of ending analyze, export or tune in an internal error.
    They are kept (``laps_left_out``) so that a later save (a relabel in the app) does not
    delete what someone may still repair by hand.
    """
    if not isinstance(laps, list):
        return [], [f"{MANIFEST}: 'laps' is not a list ({type(laps).__name__}); no laps are "
                    "used (restore manifest.json from a backup)"], [laps]
    good, problems, left_out = [], [], []
    for entry in laps:
        ok = (isinstance(entry, dict) and isinstance(entry.get("id"), int)
              and not isinstance(entry.get("id"), bool) and _is_time(entry.get("t_start"))
              and (entry.get("t_end") is None or _is_time(entry.get("t_end")))
              and _is_time(entry.get("speed_kmh")) and isinstance(entry.get("run", 0), int)
              and isinstance(entry.get("segments", []), list)
              and all(isinstance(m, dict) and isinstance(m.get("name"), str)
                      and _is_time(m.get("t")) for m in entry.get("segments", [])))
        if ok:
            entry.setdefault("segments", [])
            entry.setdefault("run", 0)
            good.append(entry)
        else:
            left_out.append(entry)
            problems.append(f"{MANIFEST}: lap entry {str(entry)[:60]} is malformed (id, "
                            "speed_kmh, t_start, t_end and segment times must be numbers) and "
                            "is left out (kept in laps_left_out)")
    return good, problems, left_out
