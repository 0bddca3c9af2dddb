"""The tuning report: response surface (eqs. 38-47), ζ = 0.3 design, 4-8 Hz band-stop (eq. 48).

Steps, as in the paper's section III.E-F, done so that each result can be trusted:

1. **Response surface.** Simulate the car with k_s and C_s at −20, −10, 0, +10, +20 % (25 runs)
   and record the peak body acceleration and the Wk-weighted r.m.s. (ISO 2631-1). Fit the
   paper's polynomial f = a1·k_s² + a2·C_s² + a3·k_s·C_s + b (eq. 38) by least squares
   (``numpy.linalg.lstsq``, eq. 47 without the explicit inverse). That polynomial has no linear
   terms, so ∂f/∂k_s = ∂f/∂C_s = 0 (eqs. 40-41) only at (0, 0) unless its quadratic form is
   singular: the "critical point" never lies in the tested range. The full quadratic
   b0 + b1·k_s + b2·C_s + b11·k_s² + b22·C_s² + b12·k_s·C_s is fitted beside it, with R² of
   both, the stationary point, the Hessian's eigenvalues (minimum / saddle / maximum), whether
   the point is inside the box, and the best point in the box.
2. **Damping-ratio design:** C_s = 2·ζ·√(k_s·m_s), ζ = 0.3.
3. **Band-stop (eq. 48):** H(s) = (s² + ω0²)/(s² + ωc·s + ω0²), ω0 = 2π√(f1·f2) (geometric
   centre), ωc = 2π(f2 − f1); Bode data of G (X_s/R), H and H·G. H·G is an *ideal filter*
   acting on the body response, not a suspension a workshop can fit: it is reported as a bound.
4. **Candidates** side by side: comfort (a_w, peak, Annex C label), 4-8 Hz band r.m.s.,
   suspension travel (rattle space) and dynamic tyre load (road holding), because a softer spring
   alone always "wins" comfort.

The input is a synthetic road (:class:`analysis.road.RoadProfile`) through the full quarter car,
or a recorded differential acceleration driving the sprung mass
(:func:`analysis.quarter_car.simulate_on_wheel`): "what if on my road".

Examples
--------
>>> from analysis.parameters import quarter_car_preset
>>> from analysis.road import iso8608_profile
>>> road = iso8608_profile("C", 30, 94, 250, seed=1)
>>> rep = tuning_report(quarter_car_preset("field"), road=road)
>>> rep.surfaces[1].paper.inside_box
False
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Callable

import numpy as np

from analysis.errors import AnalysisInputError
from analysis.bode import BandStop, BodeData, band_stop, bode_data
from analysis.parameters import QuarterCarParameters
from analysis.quarter_car import (G0, QuarterCarResponse, simulate, simulate_on_wheel,
                                  undamped_natural_frequencies)
from analysis.surface_fit import (ResponseSurface, SurfaceFit, fit_full_quadratic,
                                       fit_paper_polynomial)
from analysis.road import RoadProfile

__all__ = [
    "LEVELS",
    "SurfaceFit",
    "ResponseSurface",
    "BandStop",
    "BodeData",
    "Candidate",
    "CandidateTable",
    "PaperTuningRow",
    "Figure",
    "TuningReport",
    "band_stop",
    "bode_data",
    "fit_paper_polynomial",
    "fit_full_quadratic",
    "zeta_design",
    "evaluate_candidate",
    "response_surface",
    "tuning_report",
]

#: The paper's variations: ±10 % and ±20 % around the tested spring and damper.
LEVELS = (0.8, 0.9, 1.0, 1.1, 1.2)


# ----------------------------------------------------------------------------- candidates
@dataclass(frozen=True)
class Candidate:
    """One suspension evaluated on one input.

    Attributes
    ----------
    name, description : str
    params : QuarterCarParameters or None
        None for the ideal band-stop filter (not hardware).
    weighted_rms : float
        a_w, Wk, m/s² (ISO 2631-1 6.4).
    peak : float
        max |body acceleration|, m/s² (the paper's "maximum acceleration").
    comfort : str
        Annex C label (the paper's reading of the overlapping bands).
    comfort_bands : tuple of str
        Every Annex C band a_w lies in.
    band_rms_4_8 : float
        Unweighted body r.m.s. in 4-8 Hz, m/s².
    travel_rms, travel_max : float or None
        Suspension travel x_s − x_u, m.
    tyre_load_rms : float or None
        Dynamic tyre load r.m.s., N.
    tyre_load_ratio : float or None
        max |dynamic tyre load| / static wheel load (m_s + m_u)·g0: ≥ 1 means the tyre lifts.
    xi_s : float or None
    natural_hz : tuple of float or None
        Undamped (body, wheel).
    """

    name: str
    description: str
    params: QuarterCarParameters | None
    weighted_rms: float
    peak: float
    comfort: str
    comfort_bands: tuple[str, ...]
    band_rms_4_8: float
    travel_rms: float | None
    travel_max: float | None
    tyre_load_rms: float | None
    tyre_load_ratio: float | None
    xi_s: float | None
    natural_hz: tuple[float, float] | None


@dataclass(frozen=True)
class CandidateTable:
    """Candidates side by side on one input."""

    input_description: str
    candidates: tuple[Candidate, ...]


@dataclass(frozen=True)
class Figure:
    """Figure data for the app and the PNG writer (no plotting here).

    ``kind`` is "lines" (x and named y series) or "surface" (x, y grids and z values).
    """

    name: str
    title: str
    kind: str
    x_label: str
    y_label: str
    x: np.ndarray = field(repr=False)
    series: dict = field(default_factory=dict, repr=False)
    y: np.ndarray | None = field(default=None, repr=False)
    z: np.ndarray | None = field(default=None, repr=False)
    log_x: bool = False
    log_y: bool = False


@dataclass(frozen=True)
class PaperTuningRow:
    """A Table II condition on this report's input, beside the paper's published outcome.

    The paper's road input is not published, so these are targets to discuss, not to match.
    """

    condition: str
    weighted_rms: float
    peak: float
    comfort: str
    paper_rms: float | None
    paper_peak: float | None
    paper_comfort: str | None


@dataclass(frozen=True)
class TuningReport:
    """Everything ``tuktuk tune`` shows (see the module docstring)."""

    base: QuarterCarParameters
    input_description: str
    fs: float
    evaluated_s: float
    surfaces: tuple[ResponseSurface, ResponseSurface]
    zeta: float
    zeta_design: QuarterCarParameters
    band_stop: BandStop
    bode: BodeData
    tables: tuple[CandidateTable, ...]
    figures: tuple[Figure, ...]
    paper_targets: dict
    paper_rows: tuple[PaperTuningRow, ...]
    notes: tuple[str, ...]


def zeta_design(p: QuarterCarParameters, zeta: float = 0.3) -> QuarterCarParameters:
    """C_s = 2·ζ·√(k_s·m_s) with the same springs (paper section III.F)."""
    if not (0 < zeta < 5):
        raise AnalysisInputError(f"damping ratio {zeta!r}: give 0 < ζ < 5")
    return p.with_values(C_s=2 * zeta * math.sqrt(p.k_s * p.m_s),
                         name=f"{p.name} ζ={zeta:g}")


def _weighted(x: np.ndarray, fs: float) -> np.ndarray:
    from analysis.weighting import weight

    return weight(x, fs, "Wk")


def _apply_analog(x: np.ndarray, fs: float, response: Callable[[np.ndarray], np.ndarray]):
    """Filter ``x`` by an analog frequency response, exactly at each FFT bin (zero-padded)."""
    n = x.size
    nfft = 1 << int(math.ceil(math.log2(2 * n)))
    spec = np.fft.rfft(x, nfft)
    f = np.fft.rfftfreq(nfft, 1.0 / fs)
    return np.fft.irfft(spec * response(f), nfft)[:n]


def _band_rms(x: np.ndarray, fs: float, band=(4.0, 8.0)) -> float:
    from analysis.spectra import band_rms

    return float(band_rms(x, fs, band).rms)


def _metrics(body: np.ndarray, fs: float) -> tuple[float, float, np.ndarray]:
    aw = _weighted(body, fs)
    return float(np.sqrt(np.mean(aw * aw))), float(np.max(np.abs(body))), aw


def evaluate_candidate(name: str, description: str, p: QuarterCarParameters | None,
                       response: QuarterCarResponse, fs: float, skip: int,
                       body_override: np.ndarray | None = None) -> Candidate:
    """Comfort, travel and tyre load of one simulated response (samples from ``skip`` on)."""
    from analysis.iso2631 import comfort_reaction

    body = response.body_acceleration if body_override is None else body_override
    body = body[skip:]
    a_w, peak, _ = _metrics(body, fs)
    comfort = comfort_reaction(a_w)
    if p is None:
        travel_rms = travel_max = tyre_rms = tyre_ratio = xi = None
        natural = None
    else:
        travel = response.suspension_travel[skip:]
        tyre = response.dynamic_tyre_load[skip:]
        travel_rms = float(np.sqrt(np.mean(travel**2)))
        travel_max = float(np.max(np.abs(travel)))
        tyre_rms = float(np.sqrt(np.mean(tyre**2)))
        tyre_ratio = float(np.max(np.abs(tyre)) / ((p.m_s + p.m_u) * G0))
        xi = p.xi_s
        natural = undamped_natural_frequencies(p)
    return Candidate(name=name, description=description, params=p, weighted_rms=a_w,
                     peak=peak, comfort=comfort.label, comfort_bands=comfort.bands,
                     band_rms_4_8=_band_rms(body, fs), travel_rms=travel_rms,
                     travel_max=travel_max, tyre_load_rms=tyre_rms, tyre_load_ratio=tyre_ratio,
                     xi_s=xi, natural_hz=natural)


def _driver(road: RoadProfile | None, wheel_acceleration: np.ndarray | None, fs: float | None):
    if (road is None) == (wheel_acceleration is None):
        raise AnalysisInputError("give either a road profile or a measured wheel acceleration")
    if road is not None:
        return (lambda p: simulate(p, road.z, road.fs)), road.fs, road.description
    if fs is None or not (fs > 0):
        raise AnalysisInputError("a measured wheel acceleration needs its sample rate")
    wheel = np.asarray(wheel_acceleration, dtype=float)
    wheel = wheel - wheel.mean()  # dynamic part only (gravity / offset removed)
    return (lambda p: simulate_on_wheel(p, wheel, fs)), float(fs), \
        "recorded differential acceleration (sprung mass driven by the measured wheel)"


def response_surface(base: QuarterCarParameters, drive: Callable, fs: float, skip: int,
                     levels=LEVELS) -> tuple[ResponseSurface, ResponseSurface]:
    """The 25 runs (k_s × C_s at ``levels``) and both fits, for peak and a_w."""
    ks, cs, peaks, rmss = [], [], [], []
    for lk in levels:
        for lc in levels:
            p = base.scaled(k_s=lk, C_s=lc)
            r = drive(p)
            a_w, peak, _ = _metrics(r.body_acceleration[skip:], fs)
            ks.append(p.k_s)
            cs.append(p.C_s)
            peaks.append(peak)
            rmss.append(a_w)
    ks, cs = np.array(ks), np.array(cs)
    box = (min(levels), max(levels))
    out = []
    for metric, values in (("peak body acceleration", np.array(peaks)),
                           ("Wk-weighted r.m.s. a_w", np.array(rmss))):
        i = int(np.argmin(values))
        out.append(ResponseSurface(
            metric=metric, unit="m/s²", k_s=ks, C_s=cs, values=values,
            paper=fit_paper_polynomial(ks, cs, values, base.k_s, base.C_s, box),
            full=fit_full_quadratic(ks, cs, values, base.k_s, base.C_s, box),
            best_run=(float(ks[i]), float(cs[i]), float(values[i]))))
    return out[0], out[1]


#: Section IV.B's published outcome (road input not published: targets to discuss, not match).
PAPER_TARGETS = {
    "normal_rms": 0.985, "modified_rms": 0.537, "normal_peak": 1.12, "modified_peak": 0.582,
    "soft_peak": 2.25, "hard_peak": 2.13, "rms_range": (0.985, 1.085),
    "comfort_normal": "fairly uncomfortable", "comfort_modified": "a little uncomfortable",
}
# The paper's modification of "normal" as ratios (Table II normal -> modified).
_PAPER_RATIOS = {"k_s": 485.0 / 510.0, "k_t": 2214.0 / 3075.0, "C_s": 253.0 / 520.0}


def _candidates(base: QuarterCarParameters, drive: Callable, fs: float, skip: int, zeta: float,
                h: BandStop, best: tuple[float, float, float] | None,
                extra: tuple[tuple[str, str, QuarterCarParameters], ...] = ()):
    rows = []
    responses = {}
    designs = [("original", "as given", base),
               (f"ζ = {zeta:g}", f"C_s = 2ζ√(k_s m_s), springs unchanged", zeta_design(base, zeta)),
               ("paper's modification", "k_s ×0.951, k_t ×0.720, C_s ×0.487 (Table II normal → "
                "modified)", base.scaled(k_s=_PAPER_RATIOS["k_s"], C_s=_PAPER_RATIOS["C_s"],
                                         k_t=_PAPER_RATIOS["k_t"],
                                         name=f"{base.name} paper-modified"))]
    if best is not None:
        designs.append(("best in box", "full-quadratic a_w optimum within ±20 %",
                        base.with_values(k_s=best[0], C_s=best[1], name=f"{base.name} best")))
    designs.extend(extra)
    for name, desc, p in designs:
        r = drive(p)
        responses[name] = r
        rows.append(evaluate_candidate(name, desc, p, r, fs, skip))
    filtered = _apply_analog(responses["original"].body_acceleration, fs, h.response)
    rows.append(evaluate_candidate(
        "band-stop H·G", f"ideal {h.f1_hz:g}-{h.f2_hz:g} Hz filter on the original body response "
        "(a bound, not hardware)", None, responses["original"], fs, skip, body_override=filtered))
    return tuple(rows), responses, filtered


_PAPER_ROWS = (  # condition, paper r.m.s., paper peak, paper comfort (section IV.B)
    ("soft", None, 2.25, None), ("normal", 0.985, 1.12, "fairly uncomfortable"),
    ("hard", None, 2.13, None), ("modified", 0.537, 0.582, "a little uncomfortable"),
)


def _paper_rows(drive: Callable, fs: float, skip: int) -> tuple[PaperTuningRow, ...]:
    from analysis.iso2631 import comfort_reaction
    from analysis.parameters import quarter_car_preset

    rows = []
    for name, rms, peak, comfort in _PAPER_ROWS:
        a_w, pk, _ = _metrics(drive(quarter_car_preset(name)).body_acceleration[skip:], fs)
        rows.append(PaperTuningRow(name, a_w, pk, comfort_reaction(a_w).label, rms, peak,
                                   comfort))
    return tuple(rows)


def _roughness_note(rows: tuple[PaperTuningRow, ...], road: RoadProfile | None) -> str | None:
    """How rough an ISO 8608 road would have to be for Table II normal to give 0.985 m/s²."""
    from analysis.road import ISO8608_GD_N0

    if road is None or road.gd_n0 is None:
        return None
    normal = next(r for r in rows if r.condition == "normal")
    if normal.weighted_rms <= 0:
        return None
    # a_w scales with √Gd(n0) on a linear model
    needed = road.gd_n0 * (normal.paper_rms / normal.weighted_rms) ** 2
    label = "beyond class H"
    for cls, gd in ISO8608_GD_N0.items():
        if gd / 2 <= needed < gd * 2:
            label = f"class {cls}"
            break
    if needed < ISO8608_GD_N0["A"] / 2:
        label = "smoother than class A"
    return (f"Table II normal gives a_w {normal.weighted_rms:.3g} m/s² here; the paper's 0.985 "
            f"would need Gd(n0) = {needed:.3g} m³ ({label}, {needed / road.gd_n0:.3g}× this "
            f"road's) at {road.speed_kmh:g} km/h")


def tuning_report(base: QuarterCarParameters, road: RoadProfile | None = None,
                  wheel_acceleration: np.ndarray | None = None, fs: float | None = None,
                  input_description: str | None = None, zeta: float = 0.3,
                  band_hz: tuple[float, float] = (4.0, 8.0), settle_s: float = 10.0,
                  synthetic_road: RoadProfile | None = None) -> TuningReport:
    """The full tuning report for ``base`` on one input.

    Parameters
    ----------
    base : QuarterCarParameters
        The suspension as tested.
    road : RoadProfile, optional
        A synthetic (or measured) road profile through the full quarter car ...
    wheel_acceleration, fs : ndarray, float, optional
        ... or a recorded differential acceleration driving the sprung mass.
    input_description : str, optional
        Label for the input (default from the road or "recorded ...").
    zeta : float
        The damping-ratio design target (0.3 in the paper).
    band_hz : (float, float)
        Band of the band-stop (4-8 Hz).
    settle_s : float
        The first seconds are left out of every metric (start-up transient).
    synthetic_road : RoadProfile, optional
        When the main input is a recording, the candidates are also evaluated on this road.
    """
    drive, fs_, desc = _driver(road, wheel_acceleration, fs)
    desc = input_description or desc
    n = road.z.size if road is not None else np.asarray(wheel_acceleration).size
    skip = int(round(settle_s * fs_))
    if n - skip < 10 * fs_:
        raise AnalysisInputError(
            f"input is {n / fs_:.1f} s; need at least {settle_s + 10:g} s (the first "
            f"{settle_s:g} s settle)")
    h = band_stop(*band_hz)
    surfaces = response_surface(base, drive, fs_, skip)
    best = surfaces[1].full.best_in_box
    rows, responses, filtered = _candidates(base, drive, fs_, skip, zeta, h, best)
    tables = [CandidateTable(desc, rows)]
    notes = []
    if wheel_acceleration is not None:
        notes.append("on a recorded lap the wheel moves as measured: a candidate's k_t and its "
                     "effect on the wheel are not seen; the tyre load is m_s·a_s + m_u·a_u")
    if synthetic_road is not None:
        drive2 = lambda p: simulate(p, synthetic_road.z, synthetic_road.fs)  # noqa: E731
        skip2 = int(round(settle_s * synthetic_road.fs))
        rows2, _, _ = _candidates(base, drive2, synthetic_road.fs, skip2, zeta, h, best)
        tables.append(CandidateTable(synthetic_road.description, rows2))
    f_body, f_wheel = undamped_natural_frequencies(base)
    if f_body < 0.5:
        notes.append(f"body natural frequency {f_body:.2f} Hz: these stiffnesses fail the "
                     "paper's own 10 % rule against the measured 1.06-1.18 Hz; try the 'field' "
                     "preset for a car that matches the road test")
    notes.append("a softer spring alone always improves comfort: read travel and tyre load too")
    if synthetic_road is not None:
        paper_rows = _paper_rows(drive2, synthetic_road.fs, skip2)
        rough = _roughness_note(paper_rows, synthetic_road)
    else:
        paper_rows = _paper_rows(drive, fs_, skip)
        rough = _roughness_note(paper_rows, road)
    if rough:
        notes.append(rough)
    figures = _figures(surfaces, bode_data(base, h), responses, filtered, fs_, skip, h)
    return TuningReport(base=base, input_description=desc, fs=fs_,
                        evaluated_s=(n - skip) / fs_, surfaces=surfaces, zeta=zeta,
                        zeta_design=zeta_design(base, zeta), band_stop=h,
                        bode=bode_data(base, h), tables=tuple(tables), figures=figures,
                        paper_targets=dict(PAPER_TARGETS), paper_rows=paper_rows,
                        notes=tuple(notes))


def _figures(surfaces, bode: BodeData, responses: dict, filtered: np.ndarray, fs: float,
             skip: int, h: BandStop) -> tuple[Figure, ...]:
    from analysis.spectra import welch_psd

    figs = [Figure("bode", "Bode magnitude: G = X_s/R, band-stop H, H·G", "lines",
                   "frequency (Hz)", "magnitude (dB)", bode.f,
                   {"G": bode.g_db, "H": bode.h_db, "H·G": bode.hg_db}, log_x=True)]
    psd = {}
    f = None
    for name, r in responses.items():
        spec = welch_psd(r.body_acceleration[skip:], fs, resolution_hz=0.1)
        keep = spec.frequency_hz <= 30.0
        f = spec.frequency_hz[keep]
        psd[name] = spec.psd[keep]
    spec = welch_psd(filtered[skip:], fs, resolution_hz=0.1)
    psd["band-stop H·G"] = spec.psd[spec.frequency_hz <= 30.0]
    figs.append(Figure("psd", "Body acceleration PSD before and after", "lines",
                       "frequency (Hz)", "PSD ((m/s²)²/Hz)", f, psd, log_y=True))
    for s in surfaces:
        n = int(round(math.sqrt(s.values.size)))
        figs.append(Figure(f"surface_{'peak' if 'peak' in s.metric else 'aw'}",
                           f"Response surface: {s.metric}", "surface", "k_s (N/m)",
                           "C_s (N·s/m)", np.unique(s.k_s), {}, y=np.unique(s.C_s),
                           z=s.values.reshape(n, n)))
    return tuple(figs)
