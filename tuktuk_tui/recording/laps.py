"""The laps and segment marks of a session: marked live, edited afterwards, as time ranges.

Lap entries in the manifest follow the acquisition contract::

    {"id", "speed_kmh", "run", "distance_m", "t_start", "t_end", "segments": [{"name", "t"}]}

A segment starts at its mark and ends at the next mark or at the lap's end; times are device
seconds. :class:`LapEditing` holds the methods :class:`~tuktuk_tui.recording.session.Session`
offers for them: each change is saved at once, under the session's lock, so the live screen,
the recorder thread and the recordings screen may call them from any thread.
"""

from __future__ import annotations

import json

import numpy as np

from tuktuk_tui.errors import InputError
from tuktuk_tui.recording.folder import MANIFEST

__all__ = ["LapEditing", "RESUMED"]

#: Reason of the gap where a continued recording's new connection joins.
RESUMED = "resumed after the recorder stopped"


class LapEditing:
    """Lap, segment and gap methods of a session.

    The class using it provides ``_manifest`` (the manifest dict), ``_lock`` (a re-entrant
    lock), ``_save()`` (writes the manifest atomically), ``name`` and ``problems``.
    """

    def _lap(self, lap_id: int) -> dict:
        for lap in self._manifest["laps"]:
            if lap["id"] == lap_id:
                return lap
        lost = next((p for p in self.problems if p.startswith(MANIFEST)), None)
        if lost and not self._manifest["laps"]:
            # "laps: none" would send the user looking for a lap that was never recorded.
            raise InputError(f"no lap {lap_id} in {self.name}: {lost}; without --lap the whole "
                             "recording is used")
        raise InputError(f"no lap {lap_id} in {self.name}; laps: "
                         f"{', '.join(str(l['id']) for l in self._manifest['laps']) or 'none'}")

    def open_lap(self) -> dict | None:
        """The lap in progress (no ``t_end``), or ``None``."""
        with self._lock:
            for lap in reversed(self._manifest["laps"]):
                if lap.get("t_end") is None:
                    return json.loads(json.dumps(lap))
        return None

    def start_lap(self, speed_kmh: float, run: int, t: float, distance_m: float = 700.0) -> int:
        """Start a lap at device time ``t``; return its id. Refused while a lap is open."""
        if not (np.isfinite(speed_kmh) and speed_kmh > 0):
            raise InputError(f"lap speed {speed_kmh!r} km/h: give a positive speed")
        with self._lock:
            if self.open_lap() is not None:
                raise InputError("a lap is already running; end it first")
            laps = self._manifest["laps"]
            lap_id = max((lap["id"] for lap in laps), default=0) + 1
            laps.append({
                "id": lap_id, "speed_kmh": float(speed_kmh), "run": int(run),
                "distance_m": float(distance_m), "t_start": float(t), "t_end": None,
                "segments": [],
            })
            self._save()
            return lap_id

    def end_lap(self, t: float) -> dict:
        """End the open lap at device time ``t``; return a copy of it."""
        with self._lock:
            lap = self.open_lap()
            if lap is None:
                raise InputError("no lap is running")
            entry = self._lap(lap["id"])
            if t < entry["t_start"]:
                raise InputError(f"lap end {t:.3f} s is before its start {entry['t_start']:.3f} s")
            entry["t_end"] = float(t)
            self._save()
            return json.loads(json.dumps(entry))

    def mark_segment(self, name: str, t: float, note: str | None = None) -> None:
        """The open lap enters segment ``name`` at device time ``t`` (``note``: e.g. "marked
        during a gap", saved with the mark)."""
        name = str(name).strip()
        if not name:
            raise InputError("a segment needs a name")
        with self._lock:
            lap = self.open_lap()
            if lap is None:
                raise InputError("segments are marked inside a lap; start a lap first")
            entry = self._lap(lap["id"])
            if t < entry["t_start"]:
                raise InputError("a segment mark cannot come before its lap's start")
            entry["segments"].append({"name": name, "t": float(t),
                                      **({"note": str(note)} if note else {})})
            self._save()

    def undo_last_mark(self) -> dict | None:
        """Remove the open lap's last segment mark (or the last lap's); return it or ``None``."""
        with self._lock:
            laps = self._manifest["laps"]
            if not laps:
                return None
            lap = self._lap(self.open_lap()["id"]) if self.open_lap() else laps[-1]
            if not lap["segments"]:
                return None
            removed = lap["segments"].pop()
            self._save()
            return removed

    def relabel_lap(
        self,
        lap_id: int,
        *,
        speed_kmh: float | None = None,
        run: int | None = None,
        distance_m: float | None = None,
        t_start: float | None = None,
        t_end: float | None = None,
        segments: list[dict] | None = None,
    ) -> dict:
        """Edit a lap afterwards (speed, run, distance, bounds, segment list); saved at once."""
        with self._lock:
            lap = self._lap(lap_id)
            new = dict(lap)
            if speed_kmh is not None:
                if not speed_kmh > 0:
                    raise InputError("lap speed must be positive")
                new["speed_kmh"] = float(speed_kmh)
            if run is not None:
                new["run"] = int(run)
            if distance_m is not None:
                new["distance_m"] = float(distance_m)
            if t_start is not None:
                new["t_start"] = float(t_start)
            if t_end is not None:
                new["t_end"] = float(t_end)
            if segments is not None:
                new["segments"] = [{"name": str(s["name"]), "t": float(s["t"])} for s in segments]
                new["segments"].sort(key=lambda s: s["t"])
            if new["t_end"] is not None and new["t_end"] < new["t_start"]:
                raise InputError("a lap cannot end before it starts")
            lap.update(new)
            self._save()
            return json.loads(json.dumps(lap))

    def rename_segment(self, lap_id: int, index: int, name: str) -> None:
        """Rename segment mark ``index`` (0-based) of lap ``lap_id``."""
        with self._lock:
            lap = self._lap(lap_id)
            if not 0 <= index < len(lap["segments"]):
                raise InputError(f"lap {lap_id} has {len(lap['segments'])} segment marks")
            lap["segments"][index]["name"] = str(name).strip()
            self._save()

    def delete_lap(self, lap_id: int) -> None:
        """Remove a lap entry (the samples stay)."""
        with self._lock:
            lap = self._lap(lap_id)
            self._manifest["laps"].remove(lap)
            self._save()

    def add_gap(self, t_start: float, t_end: float, lost_frames: int, reason: str = "") -> None:
        """Record a gap in the data (link loss, silence, dropout) and save at once.

        The first gap of a continued recording, from its last sample on, is the new
        connection joining: its reason starts with :data:`RESUMED`.
        """
        with self._lock:
            after = getattr(self, "resumed_after", None)
            if after is not None and float(t_start) <= after[1] + 1e-6:
                reason = f"{RESUMED}: {reason}" if reason else RESUMED
                self.resumed_after = None
            self._manifest["gaps"].append({
                "t_start": float(t_start), "t_end": float(t_end),
                "lost_frames": int(lost_frames), "reason": reason,
            })
            self._save()

    def segment_ranges(self, lap_id: int) -> list[tuple[str, float, float]]:
        """``(name, t_start, t_end)`` of each segment of a lap (ends at the next mark/lap end)."""
        with self._lock:
            lap = self._lap(lap_id)
            marks = sorted(lap["segments"], key=lambda s: s["t"])
            end = lap["t_end"] if lap["t_end"] is not None else float("inf")
            return [(m["name"], m["t"], marks[i + 1]["t"] if i + 1 < len(marks) else end)
                    for i, m in enumerate(marks)]

    def selection_mask(self, t: np.ndarray, lap: int | None = None,
                       segment: str | None = None) -> np.ndarray:
        """Boolean mask of the samples at times ``t`` inside a lap and/or named segment."""
        ranges = self.ranges(lap=lap, segment=segment)
        mask = np.zeros(t.shape[0], bool)
        for _, _, t0, t1 in ranges:
            mask |= (t >= t0) & (t < t1)
        return mask

    def ranges(self, lap: int | None = None, segment: str | None = None
               ) -> list[tuple[int, str, float, float]]:
        """``(lap_id, segment_or_"", t_start, t_end)`` of the selected stretches."""
        with self._lock:
            laps = [self._lap(lap)] if lap is not None else list(self._manifest["laps"])
        out = []
        for entry in laps:
            if segment is None:
                end = entry["t_end"] if entry["t_end"] is not None else float("inf")
                out.append((entry["id"], "", entry["t_start"], end))
            else:
                for name, t0, t1 in self.segment_ranges(entry["id"]):
                    if name == segment:
                        out.append((entry["id"], name, t0, t1))
        if segment is not None and not out:
            names = sorted({s["name"] for l in laps for s in l["segments"]})
            raise InputError(f"no segment {segment!r} in {self.name}"
                             f"{' lap ' + str(lap) if lap is not None else ''}; segments: "
                             f"{', '.join(names) or 'none marked'}")
        return out
