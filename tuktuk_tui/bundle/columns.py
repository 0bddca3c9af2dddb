"""Column names in words, with units, for the tables a reader sees (Markdown, HTML, LaTeX).

The CSV files keep the short machine names (``a_wz``, ``spread_pct``) that scripts read; the
documents show ``a_w z (m/s²)`` and ``spread (%)``. Units: accelerations in m/s², VDV in
m/s^1.75 (ISO 2631-1 6.3.2), frequencies in Hz, times in s or h.
"""

from __future__ import annotations

import re

__all__ = ["COLUMN_NAMES", "column_label"]

COLUMN_NAMES: dict[str, str] = {
    "scope": "scope", "lap": "lap", "speed_kmh": "speed (km/h)", "run": "run",
    "segment": "segment", "t_start_s": "start (s)", "t_end_s": "end (s)", "n": "samples",
    "a_wx": "a_w x (m/s²)", "a_wy": "a_w y (m/s²)", "a_wz": "a_w z (m/s²)",
    "a_v": "a_v (m/s²)", "mtvv_z": "MTVV z (m/s²)", "vdv_z": "VDV z (m/s^1.75)",
    "crest_z": "crest factor z", "peak_z": "peak z (m/s²)", "label": "comfort (Annex C)",
    "annex_c_bands": "Annex C bands it lies in", "additional_methods": "axes needing 6.3.3",
    "metric": "metric", "runs": "runs", "laps": "laps", "values": "values",
    "spread_pct": "spread (%)", "verdict": "verdict", "driving_s": "driving (s)",
    "dominant": "dominant axis", "A8_per_hour": "A(8), 1 h a day (m/s²)",
    "h_to_action": "h a day to action value", "h_to_limit": "h a day to limit value",
    "vdv_h_to_action": "h a day to VDV action", "vdv_h_to_limit": "h a day to VDV limit",
    "sprung_peak_hz": "sprung peak (Hz)", "unsprung_peak_hz": "unsprung peak (Hz)",
    "T_at_sprung": "|T| at sprung peak", "frequency_hz": "frequency (Hz)",
    "mode": "mode", "model": "model", "measured_low_hz": "measured from (Hz)",
    "measured_high_hz": "measured to (Hz)", "model_hz": "model (Hz)",
    "difference_pct": "difference (%)", "tolerance_pct": "tolerance (%)",
    "predicted_peak_hz": "model's spectral peak (Hz)",
    "predicted_difference_pct": "peak difference (%)", "predicted_verdict": "peak verdict",
    "parameter": "parameter", "value": "value", "unit": "unit", "method": "method",
    "note": "note", "original": "original", "recommended": "recommended",
    "a_w_original": "a_w original (m/s²)", "a_w_recommended": "a_w recommended (m/s²)",
    "a_v_original": "a_v original (m/s²)", "a_v_recommended": "a_v recommended (m/s²)",
    "peak_original": "peak original (m/s²)", "peak_recommended": "peak recommended (m/s²)",
    "label_original": "comfort original", "label_recommended": "comfort recommended",
    "travel_original": "travel r.m.s. original (m)",
    "travel_recommended": "travel r.m.s. recommended (m)",
    "tyre_load_original": "tyre load r.m.s. original (N)",
    "tyre_load_recommended": "tyre load r.m.s. recommended (N)",
    "rate_hz": "rate (Hz)", "lost_frames": "lost frames", "gaps": "gaps", "gap_s": "gaps (s)",
    "clipped": "clipped samples", "held": "held samples", "status": "status",
    "clipped_lower_bound": "clipped (figures are lower bounds)",
    "reason": "reason", "quantity": "quantity", "sensor": "sensor", "weighting": "weighting",
    "clause / equation": "clause / equation", "item": "item",
    "shocks": "shocks", "t_from_record_start_s": "t from record start (s)",
    "t_device_s": "t device (s)", "peak_m_s2": "peak (m/s²)", "vdv4_share_pct": "VDV⁴ share (%)",
    "road_first": "road first", "lead_s": "lead (s)",
}

_PER_SPEED = re.compile(r"^(seat_z|diff_z|T|coherence)_(.+?)(kmh)?$")
_PER_SPEED_NAMES = {"seat_z": "seat z PSD ((m/s²)²/Hz)", "diff_z": "differential z PSD ((m/s²)²/Hz)",
                    "T": "|T|", "coherence": "coherence γ²"}


def column_label(name: str) -> str:
    """The reader's name of a CSV column.

    Examples
    --------
    >>> column_label("vdv_z")
    'VDV z (m/s^1.75)'
    >>> column_label("seat_z_30kmh")
    'seat z PSD ((m/s²)²/Hz), 30 km/h'
    """
    if name in COLUMN_NAMES:
        return COLUMN_NAMES[name]
    match = _PER_SPEED.match(name)
    if match:
        speed = match.group(2) + (" km/h" if match.group(3) else "")
        return f"{_PER_SPEED_NAMES[match.group(1)]}, {speed}"
    return name.replace("_", " ")
