"""A save never deletes what a damaged manifest still held.

A malformed lap entry is left out when the recording is read (analyze must not crash on it)
but kept in ``laps_left_out``, so the next save (a relabel in the app) writes it back; an
unreadable manifest.json is kept as ``manifest.json.damaged`` before the first save.
"""

from __future__ import annotations

import json
import warnings

import numpy as np

from tuktuk_tui.recording.session import Session, SessionWarning

FS = 250.0


def _recording(new_session, root):
    n = int(10 * FS)
    t = np.arange(n) / FS
    acc = np.column_stack([np.zeros(n), np.zeros(n), np.full(n, 9.81)])
    s = new_session(root, "qa-kept", t, acc)
    s.start_lap(20, 1, t=1.0)
    s.end_lap(t=8.0)
    s.close()
    return s.path


def test_a_relabel_keeps_malformed_lap_entries(tmp_path, new_session):
    folder = _recording(new_session, tmp_path)
    manifest = json.loads((folder / "manifest.json").read_text())
    bad = {"id": 2, "speed_kmh": "abc", "t_start": None}
    manifest["laps"].append(bad)
    (folder / "manifest.json").write_text(json.dumps(manifest))
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", SessionWarning)
        s = Session.open(folder)
    assert [lap["id"] for lap in s.manifest["laps"]] == [1]
    s.relabel_lap(1, speed_kmh=30)
    saved = json.loads((folder / "manifest.json").read_text())
    assert saved["laps"][0]["speed_kmh"] == 30
    assert saved["laps_left_out"] == [bad]
    # opened again: still left out, kept once (not appended twice)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", SessionWarning)
        again = Session.open(folder)
    again.relabel_lap(1, speed_kmh=40)
    assert json.loads((folder / "manifest.json").read_text())["laps_left_out"] == [bad]


def test_the_first_save_keeps_an_unreadable_manifest(tmp_path, new_session):
    folder = _recording(new_session, tmp_path)
    garbage = b'{"format": "tuktuk-session", "laps": [{"id": 1, "speed_kmh": 2'  # cut off
    (folder / "manifest.json").write_bytes(garbage)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", SessionWarning)
        s = Session.open(folder)
    s.update(notes="repaired later")
    assert (folder / "manifest.json.damaged").read_bytes() == garbage
    assert json.loads((folder / "manifest.json").read_text())["notes"] == "repaired later"
    s.update(notes="twice")  # a second save leaves the kept copy alone
    assert (folder / "manifest.json.damaged").read_bytes() == garbage
