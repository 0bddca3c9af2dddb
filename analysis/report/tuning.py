"""The tuning section: original against recommended suspension, driven by the
recorded differential acceleration.

Examples
--------
>>> import numpy as np
>>> from analysis.report.build import build_report
>>> from analysis.report.recording import G0, Lap, RecordingData
>>> t = np.arange(6000) / 100.0
>>> road = np.random.default_rng(0).standard_normal(t.size)
>>> seat = np.column_stack([0.2 * np.sin(2 * np.pi * 2.0 * t), 0.1 * np.sin(2 * np.pi * 3.0 * t),
...                         G0 + 0.5 * np.sin(2 * np.pi * 1.5 * t)])
>>> diff = np.column_stack([0.1 * road, 0.1 * road,
...                         G0 + np.sin(2 * np.pi * 10.0 * t) + 0.3 * road])
>>> data = RecordingData.from_arrays(t, seat, diff, fs=100.0, name="demo",
...                                  laps=(Lap(1, 30.0, 1, 500.0, 0.0, 60.0),))
>>> tuning = build_report(data).tuning
>>> [(v.name, round(v.value, 2)) for v in tuning.recommended if v.name in ("m_s", "xi_s")]
[('m_s', 350.0), ('xi_s', 0.3)]
>>> row = tuning.rows[0]
>>> row.lap_id, round(row.original_a_w.value, 3), round(row.recommended_a_w.value, 3)
(1, 0.073, 0.066)
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from analysis.errors import AnalysisInputError
from analysis.report.modal import ModalSection
from analysis.report.spectra import _pieces, _speed_groups
from analysis.report.values import CLAUSES, Trace, Value, _invalid, _value

__all__ = ["TuningRow", "TuningSection"]


@dataclass(frozen=True)
class TuningRow:
    """Original against recommended suspension, driven over one lap's identified road.

    a_w is the Wk-weighted r.m.s. body (seat z) acceleration, ``peak`` the maximum
    |body acceleration|; ``travel_rms`` suspension travel and ``tyre_load_rms`` dynamic
    tyre load show the trade-off (paper section 3, "beyond the paper").

    ``a_v`` is the comfort total value (ISO 2631-1 6.5, k = 1) the labels are read from, as
    in the comfort section: the quarter car moves the body vertically only, so its x and y
    are the seat's measured Wd a_w over the same samples and its z the model's a_w. Without
    recorded seat x and y, ``a_v`` is invalid and the label says it comes from a_w z only.
    """

    lap_id: int
    speed_kmh: float
    run: int
    original_a_w: Value
    recommended_a_w: Value
    original_peak: Value
    recommended_peak: Value
    original_label: str
    recommended_label: str
    original_a_v: Value
    recommended_a_v: Value
    original_travel_rms: Value
    recommended_travel_rms: Value
    original_tyre_load_rms: Value
    recommended_tyre_load_rms: Value


@dataclass(frozen=True)
class TuningSection:
    """The recommended suspension and how it would have done on this recording's laps."""

    available: bool
    reason: str
    original: tuple[Value, ...]
    recommended: tuple[Value, ...]
    method: str
    rows: tuple[TuningRow, ...]


def _tuning(data, settings, modal_section: ModalSection) -> tuple[TuningSection, list[str]]:
    """Original against recommended suspension on this recording's laps ("what if on my road").

    The original is the suspension identified from this recording (or the preset
    ``settings.tuning_preset`` when identification was not possible); the recommendation is
    the paper's damping-ratio design C_s = 2ζ√(k_s m_s), ζ = 0.3 (section III.F), checked on
    the longest gap-free stretch of the longest speed group by
    :func:`analysis.tuning.tuning_report`. Each lap's measured differential acceleration (its
    longest gap-free stretch: a time-domain simulation must not run across a gap) drives the
    sprung mass of both (quarter_car.simulate_on_wheel).
    """
    from analysis import stretches, tuning
    from analysis.parameters import QuarterCarParameters

    warnings: list[str] = []
    if "z" not in data.diff_axes() or "z" not in data.seat_axes():
        return TuningSection(False, "needs the seat z and differential z axes", (), (), "", ()), warnings
    base, origin = _base_suspension(modal_section, settings)
    groups = [(speed, laps) for speed, laps in _speed_groups(data)]
    longest = max(groups, key=lambda g: sum(l.duration_s for l in g[1]) if g[1] else data.duration_s)
    # The response surface simulates the car in the time domain: one continuous drive, so the
    # longest gap-free stretch of the longest speed group (never laps glued end to end).
    piece = stretches.longest_piece(_pieces(data, longest[1], ("diff",)))
    if piece is None:
        return TuningSection(False, "tuning not evaluated: no gap-free stretch of differential z",
                             (), (), "", ()), warnings
    wheel = data.diff[piece.start:piece.stop, 2]
    wheel = wheel - wheel.mean()
    n, t0, t1 = wheel.size, float(data.t[piece.start]), float(data.t[piece.stop - 1])
    # The response surface runs the model 25 times: a few minutes of road are plenty for it
    # (the recommendation itself does not depend on the length).
    n_max = int(settings.tuning_surface_max_s * data.fs)
    if n > n_max:
        wheel, n = wheel[:n_max], n_max
        t1 = t0 + (n - 1) / data.fs
    settle = min(10.0, 0.2 * n / data.fs)
    try:
        rep = tuning.tuning_report(base, wheel_acceleration=wheel, fs=data.fs, zeta=settings.zeta,
                                   settle_s=settle)
    except AnalysisInputError as exc:
        return TuningSection(False, f"tuning not evaluated: {exc}", (), (), "", ()), warnings
    rec_params = rep.zeta_design
    cands = {c.name: c for c in rep.tables[0].candidates}
    best = cands.get("best in box")
    tr_p = Trace(t0, t1, n, "seat+diff", "none", CLAUSES["identified"] if base.name == "identified"
                 else "preset (analysis.parameters)")
    tr_r = Trace(t0, t1, n, "diff", "Wk", "paper section III.F: C_s = 2 zeta sqrt(k_s m_s)")

    def params(p: QuarterCarParameters, tr: Trace) -> tuple[Value, ...]:
        return (
            _value("k_s", p.k_s, "N/m", tr), _value("C_s", p.C_s, "N·s/m", tr),
            _value("k_t", p.k_t, "N/m", tr), _value("m_s", p.m_s, "kg", tr),
            _value("xi_s", p.xi_s, "1", tr, "C_s / (2 sqrt(k_s m_s))"),
        )

    method = (f"Original: {origin}. Recommended: the paper's damping-ratio design "
              f"ζ = {settings.zeta:g} (C_s = 2ζ√(k_s·m_s), springs unchanged). Each lap's measured "
              "differential acceleration drives the sprung mass of both in the time domain "
              "over the lap's longest gap-free stretch (never "
              f"across a gap); the first {settle:.0f} s of each settle and are left out.")
    if best is not None and best.params is not None:
        group = 'the recording' if longest[0] is None else f'the {longest[0]:g} km/h laps'
        method += (f" The full-quadratic response surface's best point within "
                   f"±20 %: k_s = {best.params.k_s:.4g} N/m, C_s = {best.params.C_s:.4g} N·s/m "
                   f"(a_w {best.weighted_rms:.3f} m/s² on {n / data.fs:.0f} s of {piece.label}, "
                   f"{t0:.1f}–{t1:.1f} s: the longest gap-free stretch of {group}).")
    method += " Notes: " + "; ".join(rep.notes) + "."
    rows = _lap_rows(data, base, rec_params, warnings)
    return TuningSection(True, "", params(base, tr_p), params(rec_params, tr_r), method,
                         tuple(rows)), warnings


def _base_suspension(modal_section: ModalSection, settings):
    """The suspension identified in the modal section, or the preset; and which it is."""
    from analysis.parameters import QuarterCarParameters, quarter_car_preset

    ident = {v.name: v for v in modal_section.identified}
    if all(k in ident and ident[k].valid for k in ("k_s", "C_s")):
        k_t = ident["k_t"].value if ident.get("k_t") is not None and ident["k_t"].valid else \
            quarter_car_preset(settings.tuning_preset).k_t
        base = QuarterCarParameters(m_s=ident["m_s"].value, m_u=ident["m_u"].value,
                                    k_s=ident["k_s"].value, k_t=k_t,
                                    C_s=ident["C_s"].value, name="identified")
        origin = "the suspension identified from this recording (modal section)"
    else:
        base = quarter_car_preset(settings.tuning_preset)
        origin = f"the preset '{settings.tuning_preset}' (identification was not possible)"
    return base, origin


def _lap_rows(data, base, rec_params, warnings: list) -> list[TuningRow]:
    """Original and recommended driven by each lap's longest gap-free differential stretch."""
    from analysis import stretches, tuning
    from analysis.quarter_car import simulate_on_wheel

    rows = []
    for lap in data.laps:
        lap_pieces = _pieces(data, (lap,), ("diff",))
        lp = stretches.longest_piece(lap_pieces)
        sl = slice(0, 0) if lp is None else slice(lp.start, lp.stop)
        wheel_lap = data.diff[sl, 2]
        skip = int(round(min(10.0, 0.2 * wheel_lap.size / data.fs) * data.fs))
        if wheel_lap.size - skip < 2 * data.fs:
            warnings.append(f"lap {lap.id}: too short or incomplete for the tuning comparison")
            continue
        if len(lap_pieces) > 1:
            warnings.append(f"lap {lap.id}: tuning comparison on its longest gap-free stretch "
                            f"{lp.label} ({lp.n_samples} of {sum(p.n_samples for p in lap_pieces)}"
                            f" samples in {len(lap_pieces)} stretches)")
        wheel_lap = wheel_lap - wheel_lap.mean()
        t_a, t_b, n_used = float(data.t[sl.start + skip]), float(data.t[sl.stop - 1]), wheel_lap.size - skip
        tr = Trace(t_a, t_b, n_used, "diff", "Wk", CLAUSES["tuning"])
        tr_raw = Trace(t_a, t_b, n_used, "diff", "none", CLAUSES["tuning"])
        out = {}
        for key, p in (("original", base), ("recommended", rec_params)):
            resp = simulate_on_wheel(p, wheel_lap, data.fs)
            out[key] = tuning.evaluate_candidate(key, "", p, resp, data.fs, skip)
        o, r = out["original"], out["recommended"]
        horizontal = _measured_horizontal(data, sl.start + skip, sl.stop)
        tr_v = Trace(t_a, t_b, n_used, "seat x, y + diff", "Wd x, Wd y (measured), Wk z (model)",
                     CLAUSES["a_v"])
        (a_v_o, label_o), (a_v_r, label_r) = (_total(horizontal, c.weighted_rms, tr_v)
                                              for c in (o, r))
        rows.append(TuningRow(
            lap_id=lap.id, speed_kmh=lap.speed_kmh, run=lap.run,
            original_a_w=_value("a_w_body", o.weighted_rms, "m/s²", tr),
            recommended_a_w=_value("a_w_body", r.weighted_rms, "m/s²", tr),
            original_peak=_value("peak_body", o.peak, "m/s²", tr_raw),
            recommended_peak=_value("peak_body", r.peak, "m/s²", tr_raw),
            original_label=label_o,
            recommended_label=label_r,
            original_a_v=a_v_o,
            recommended_a_v=a_v_r,
            original_travel_rms=_value("travel_rms", o.travel_rms, "m", tr_raw),
            recommended_travel_rms=_value("travel_rms", r.travel_rms, "m", tr_raw),
            original_tyre_load_rms=_value("tyre_load_rms", o.tyre_load_rms, "N", tr_raw,
                                          "m_s a_s + m_u a_u (the wheel moves as measured)"),
            recommended_tyre_load_rms=_value("tyre_load_rms", r.tyre_load_rms, "N", tr_raw,
                                             "m_s a_s + m_u a_u (the wheel moves as measured)"),
        ))
    return rows


def _measured_horizontal(data, start: int, stop: int) -> tuple[float, float] | None:
    """The seat's measured Wd a_w of x and y over rows ``start:stop`` (a gap-free stretch), or
    None when either axis was not recorded or has missing samples there."""
    from analysis import iso2631

    if not {"x", "y"} <= set(data.seat_axes()):
        return None
    seat = data.seat[start:stop, :2]
    if seat.shape[0] < 2 or not np.all(np.isfinite(seat)):
        return None
    return tuple(iso2631.evaluate_axis(seat[:, i], data.fs, axis=a).weighted_rms
                 for i, a in enumerate("xy"))


def _total(horizontal, a_w_z: float, trace: Trace) -> tuple[Value, str]:
    """a_v of the measured x, y and the modelled z (k = 1) and its Annex C label; with no
    horizontal axes, the label of a_w z, said so (as the comfort section does)."""
    from analysis import iso2631

    if horizontal is None:
        label = iso2631.comfort_reaction(a_w_z).label + " (from a_wz only)"
        return _invalid("a_v", "m/s²", trace, "total value needs the seat's x and y"), label
    k = [iso2631.K_FACTORS["comfort_seat"][a][0] for a in ("x", "y", "z")]
    total = iso2631.total_value([*horizontal, a_w_z], k)
    return (_value("a_v", total.value, "m/s²", trace,
                   "x, y: the seat as measured; z: the model's body"),
            iso2631.comfort_reaction(total.value).label)
