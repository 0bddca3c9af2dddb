"""Per-lap and per-segment metrics of one session: the one place compare and catalog read.

:func:`lap_metrics` opens a session folder, prepares it once (gravity projected once on the
recording's vertical, resampled if irregular), weights the seat once per continuous stretch
(ISO 2631-1 Wd, Wd, Wk; never across a gap) and takes every lap's and every segment's numbers
as slices of that one weighted record, as ``tuktuk analyze`` does for its lap table. The
spectra (body peak of the seat, wheel peak of the differential, the differential's low-band
road input) are Welch/FFT estimates inside each gap-free stretch of the lap. The suspension is
identified once per session from all laps (seat/differential transmissibility, eq. 4 of
:mod:`analysis.identification`).

``tuktuk compare`` and ``tuktuk catalog build`` both get their numbers here and only here, so a
catalog query of a lap's a_v is the number compare averages.

The other functions turn a :class:`RecordingMetrics` into the pure inputs of
:mod:`analysis.compare` and :mod:`analysis.compare_checks`.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

__all__ = ["RecordingMetrics", "lap_metrics", "setup_table", "field_conditions",
           "identified_parameters", "LAP_COLUMNS", "SEGMENT_COLUMNS"]

#: Metric columns of a lap row (besides lap, speed_kmh, run, t_start, t_end, duration_s).
LAP_COLUMNS = ("a_v", "a_w_x", "a_w_y", "a_w_z", "vdv_z", "mtvv_z", "peak_z", "crest_factor_z",
               "body_hz", "body_at_band_edge", "wheel_hz", "wheel_at_band_edge",
               "peak_resolution_hz", "road_ms")
#: Metric columns of a segment row.
SEGMENT_COLUMNS = ("a_v", "a_w_x", "a_w_y", "a_w_z", "vdv_z", "mtvv_z", "peak_z",
                   "crest_factor_z")


@dataclass(frozen=True)
class RecordingMetrics:
    """One session's numbers: session facts, a row per lap, a row per segment, identification.

    session : path, name, vehicle, date, created, setup, rate_hz, range_g, fs_hz, duration_s,
        n_laps, frames, lost_frames, gaps, resampled, warnings (data quality).
    laps, segments : lists of dicts (``LAP_COLUMNS``, ``SEGMENT_COLUMNS`` and the keys lap,
        speed_kmh, run, t_start, t_end, duration_s; segments also segment, segment_index);
        a row that could not be evaluated has ``error`` set and NaN metrics.
    identification : k_s, k_s_std, C_s, C_s_std, k_t, k_t_std, xi_s, f_body_hz, m_s (or
        ``error``).
    """

    session: dict
    laps: list = field(default_factory=list)
    segments: list = field(default_factory=list)
    identification: dict = field(default_factory=dict)
    segment_names: tuple[str, ...] = ()


def _iso_row(seat, fs, weighted, sl) -> dict:
    """ISO 2631-1 numbers of the rows ``sl`` of the once-weighted seat.

    The clause 6 quantities of each axis over the slice (a_w 6.1, MTVV 6.3.1 from the
    whole record's running r.m.s., VDV 6.3.2, peak and crest factor 6.2.1) and the comfort total
    a_v with k = 1, 1, 1 (6.5): the numbers of ``evaluate_triaxial`` over the same
    slice, without its health, exposure and motion-sickness parts.
    """
    from analysis.errors import AnalysisInputError
    from analysis.iso2631 import K_FACTORS, TAU_S, evaluate_weighted, total_value

    if (sl.stop - sl.start) < TAU_S * fs:
        raise AnalysisInputError(f"{(sl.stop - sl.start) / fs:.2f} s of samples: shorter than "
                                 f"the {TAU_S:g} s running r.m.s. of MTVV")
    x, y, z = (evaluate_weighted(w.weighted[sl], fs, axis=ax, weighting=w.weighting,
                                 running=w.running(sl), unweighted=seat[sl, i])
               for i, (ax, w) in enumerate(zip("xyz", weighted)))
    k = [K_FACTORS["comfort_seat"][ax][0] for ax in "xyz"]
    a_v = total_value([x.weighted_rms, y.weighted_rms, z.weighted_rms], k).value
    return {"a_v": a_v, "a_w_x": x.weighted_rms, "a_w_y": y.weighted_rms,
            "a_w_z": z.weighted_rms, "vdv_z": z.vdv, "mtvv_z": z.mtvv, "peak_z": z.peak,
            "crest_factor_z": z.crest_factor, "duration_s": z.duration_s}


def _nan_row(columns) -> dict:
    return {c: (False if c.endswith("at_band_edge") else math.nan) for c in columns}


def lap_metrics(path) -> RecordingMetrics:
    """Every lap's and segment's seat metrics, peaks, road input and the identified suspension.

    Parameters
    ----------
    path : str or Path
        A tuktuk session folder.

    Returns
    -------
    RecordingMetrics
    """
    from analysis.errors import AnalysisInputError
    from analysis.evaluation import spectrum_pieces
    from analysis.spectra import band_rms
    from analysis.spectral_peaks import natural_frequency_peaks, ride_modes
    from analysis.compare_checks import ROAD_BAND_HZ
    from analysis.iso2631 import weight_continuous
    from tuktuk_tui.recording.loader import open_recording

    # The one loader: gravity projected once for the recording, its gap-free stretches
    # (``breaks``) from the grid and the manifest's gaps; every lap and segment is a slice.
    rec = open_recording(path)
    prep = rec.prepared
    fs, t = prep.fs, prep.t
    breaks = rec.breaks
    seat, diff = prep.channels.get("seat"), prep.channels.get("diff")
    if seat is None:
        from tuktuk_tui.errors import InputError

        raise InputError(f"{path}: no seat sensor data; compare and catalog need the seat")
    weighted = tuple(weight_continuous(seat[:, i], fs, w, breaks=breaks)
                     for i, w in enumerate(("Wd", "Wd", "Wk")))
    laps, segments, all_pieces, names = [], [], [], []
    for lap in rec.laps:
        sl = rec.rows(lap)
        row = {"lap": int(lap.id), "speed_kmh": float(lap.speed_kmh), "run": int(lap.run or 0),
               "t_start": float(lap.t_start), "t_end": float(lap.t_end), "error": None}
        row.update(_nan_row(LAP_COLUMNS))
        try:
            row.update(_iso_row(seat, fs, weighted, sl))
            pcs = spectrum_pieces(t.size, select=sl, breaks=breaks, t=t, label=f"lap {lap.id}")
            all_pieces.extend(pcs)
            seat_nf = natural_frequency_peaks(seat[:, 2], fs, pieces=pcs)
            row["peak_resolution_hz"] = seat_nf.spectrum.resolution_hz
            diff_nf = None if diff is None else natural_frequency_peaks(diff[:, 2], fs,
                                                                        pieces=pcs)
            # Body from the seat, wheel from the differential only (no diff: no wheel_hz).
            modes = ride_modes(seat_nf, diff_nf)
            for key, mode in (("body", modes.body), ("wheel", modes.wheel)):
                if mode.peak is not None:
                    row.update({f"{key}_hz": mode.peak.frequency_hz,
                                f"{key}_at_band_edge": bool(mode.peak.at_band_edge)})
            if diff is not None:
                road = band_rms(diff[:, 2], fs, ROAD_BAND_HZ, pieces=pcs)
                row["road_ms"] = road.rms ** 2
        except AnalysisInputError as exc:
            row["error"] = str(exc)
        laps.append(row)
        segments.extend(_segment_rows(lap, row, t, seat, fs, weighted, names))
    ident = _identify(seat, diff, fs, all_pieces, laps)
    return RecordingMetrics(_session_facts(rec, prep, laps), laps, segments, ident,
                            tuple(names))


def _segment_rows(lap, row, t, seat, fs, weighted, names: list) -> list:
    """A lap's segment rows: each from its mark to the next mark or the lap's end.

    ``names`` collects the segment names in first-seen order (the columns of compare).
    """
    from analysis.errors import AnalysisInputError

    out = []
    for i, segment in enumerate(lap.segments):
        s0, s1, name = float(segment.t_start), float(segment.t_end), str(segment.name)
        if name not in names:
            names.append(name)
        seg = {"lap": row["lap"], "speed_kmh": row["speed_kmh"], "run": row["run"],
               "segment": name, "segment_index": i, "t_start": s0, "t_end": s1, "error": None}
        seg.update(_nan_row(SEGMENT_COLUMNS))
        seg["duration_s"] = math.nan
        try:
            seg.update(_iso_row(seat, fs, weighted, _rows(t, s0, s1)))
        except AnalysisInputError as exc:
            seg["error"] = str(exc)
        out.append(seg)
    return out


def _rows(t: np.ndarray, t0: float, t1: float) -> slice:
    """Rows with t0 <= t < t1 (a lap or segment runs from its mark to the next)."""
    return slice(int(np.searchsorted(t, t0, side="left")),
                 int(np.searchsorted(t, t1, side="left")))


def _identify(seat, diff, fs, pieces, laps) -> dict:
    """k_s, C_s, k_t from all laps' gap-free stretches (or the reason they are missing)."""
    from analysis.errors import AnalysisInputError
    from analysis.identification import identify

    if diff is None or not pieces:
        return {"error": "needs both sensors and at least one lap"}
    speeds = [r["speed_kmh"] for r in laps if r["error"] is None]
    try:
        fit = identify(seat[:, 2], diff[:, 2], fs, pieces=pieces,
                       speed_kmh=min(speeds) if speeds else None)
    except AnalysisInputError as exc:
        return {"error": str(exc)}
    return {"k_s": fit.k_s, "k_s_std": fit.k_s_std, "C_s": fit.C_s, "C_s_std": fit.C_s_std,
            "k_t": fit.k_t, "k_t_std": fit.k_t_std, "xi_s": fit.xi_s,
            "f_body_hz": fit.f_body_hz, "m_s": fit.m_s, "mean_coherence": fit.mean_coherence,
            "error": None}


def _session_facts(rec, prep, laps) -> dict:
    meta = rec.source.metadata
    device = meta.get("device") or {}
    manifest = _manifest(rec.path)
    stats = manifest.get("stats") or {}
    created = str(manifest.get("created") or "")
    return {
        "path": str(Path(rec.path).resolve()), "folder": Path(rec.path).name,
        "name": str(meta.get("name") or Path(rec.path).name),
        "vehicle": str(meta.get("vehicle") or ""), "created": created, "date": created[:10],
        "setup": str(manifest.get("setup") or meta.get("name") or Path(rec.path).name),
        "rate_hz": _float(device.get("rate_hz")), "range_g": _float(device.get("range_g")),
        "fs_hz": float(prep.fs), "duration_s": float(prep.t[-1] - prep.t[0]),
        "n_laps": len(laps), "frames": int(manifest.get("frames") or 0),
        "lost_frames": int(stats.get("lost_frames") or stats.get("frames_lost") or 0),
        "gaps": len(rec.gaps), "resampled": bool(prep.resampled),
        "warnings": list(prep.warnings) + list(rec.problems),
    }


def _manifest(path) -> dict:
    import json

    try:
        return json.loads((Path(path) / "manifest.json").read_text(encoding="utf-8"))
    except (OSError, ValueError):
        return {}


def _float(v) -> float | None:
    try:
        return None if v is None else float(v)
    except (TypeError, ValueError):
        return None


def setup_table(m: RecordingMetrics):
    """The :class:`analysis.compare.SetupTable` of a session (evaluated laps only)."""
    from analysis.compare import COMFORT_METRICS, PEAK_METRICS, SetupTable

    laps = [r for r in m.laps if r["error"] is None]
    names = m.segment_names
    n, k = len(laps), len(names)
    dur = np.full((n, k), np.nan)
    ms = np.full((n, k, 3), np.nan)
    vdv4, mtvv, peak = (np.full((n, k), np.nan) for _ in range(3))
    index = {r["lap"]: i for i, r in enumerate(laps)}
    for s in m.segments:
        i = index.get(s["lap"])
        if i is None or s["error"] is not None:
            continue
        j = names.index(s["segment"])
        dur[i, j] = s["duration_s"]
        ms[i, j] = [s["a_w_x"] ** 2, s["a_w_y"] ** 2, s["a_w_z"] ** 2]
        vdv4[i, j], mtvv[i, j], peak[i, j] = s["vdv_z"] ** 4, s["mtvv_z"], s["peak_z"]
    values = {c: np.array([r[c] for r in laps], float) for c in COMFORT_METRICS + PEAK_METRICS}
    return SetupTable(m.session["setup"], np.array([r["speed_kmh"] for r in laps], float),
                      np.array([r["run"] for r in laps], int), values, names, dur, ms, vdv4,
                      mtvv, peak, np.array([r["duration_s"] for r in laps], float),
                      max((r["peak_resolution_hz"] for r in laps
                           if math.isfinite(r["peak_resolution_hz"])), default=0.0))


def field_conditions(m: RecordingMetrics):
    """The :class:`analysis.compare_checks.FieldConditions` of a session."""
    from analysis.compare_checks import FieldConditions

    laps = [r for r in m.laps if r["error"] is None]
    speeds = tuple(sorted({r["speed_kmh"] for r in laps}))
    road = {}
    for s in speeds:
        vals = [r["road_ms"] for r in laps if r["speed_kmh"] == s and math.isfinite(r["road_ms"])]
        if vals:
            road[s] = float(np.mean(vals))
    return FieldConditions(m.session["setup"], speeds, m.segment_names, m.session["rate_hz"],
                          m.session["range_g"], road)


def identified_parameters(m: RecordingMetrics) -> dict:
    """k_s, C_s, k_t as :class:`analysis.compare_checks.ParameterEstimate` (value None if not)."""
    from analysis.compare_checks import ParameterEstimate

    ident = m.identification
    return {name: ParameterEstimate(ident.get(name), ident.get(f"{name}_std"))
            for name in ("k_s", "C_s", "k_t")}
