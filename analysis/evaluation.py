"""One call for a whole record: ISO 2631-1 per sensor, natural-frequency peaks, band r.m.s. and
seat/differential transmissibility. Used by ``tuktuk analyze``, the benchmark and reports.

The spectra (PSD peaks, transmissibility) are Welch estimates over segments that lie wholly
inside one gap-free stretch of the evaluated rows (``pieces``, :mod:`analysis.spectra`): a record whose
cut gaps were joined end to end is never averaged across a junction, where a segment would see
a step and two unrelated signals (spurious low-frequency power, a shifted body peak). The band
r.m.s. takes each stretch's own FFT, and the ISO 2631-1 weighting runs per stretch too
(``breaks``). A record without gaps is one stretch and
gets exactly the one-record estimate.

Input is gravity-aligned dynamic acceleration on a uniform grid (x, y horizontal; z vertical), as
produced by :func:`analysis.preparation.prepare`. The seat is the evaluation position (ISO 2631-1
seat surface); the differential (unsprung) sensor is evaluated the same way for comparison, and
the pair gives the transmissibility seat z / differential z.

Examples
--------
>>> import numpy as np
>>> rng = np.random.default_rng(0)
>>> seat = rng.normal(scale=0.3, size=(250 * 30, 3))
>>> r = evaluate_record({"seat": seat}, 250.0)
>>> r.evaluation_sensor, r.transmissibility is None
('seat', True)
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from analysis import stretches
from analysis.errors import AnalysisInputError
from analysis.iso2631 import TriaxialEvaluation, evaluate_triaxial
from analysis.spectra import BandRms, Transmissibility, band_rms, transmissibility
from analysis.spectral_peaks import (
    NaturalFrequencies,
    RideModes,
    natural_frequency_peaks,
    ride_modes,
)

__all__ = [
    "SensorEvaluation",
    "TransmissibilityAt",
    "TransmissibilitySummary",
    "RecordingEvaluation",
    "SPECTRA_METHOD",
    "spectrum_pieces",
    "evaluate_record",
]

#: How the spectra are estimated, in words (notes of ``tuktuk analyze``; as the report's).
SPECTRA_METHOD = ("Welch, Hann, 50 % overlap, each segment's mean removed; segments lie inside one "
                  "gap-free stretch (the rows between cut gaps) and never cross a gap; the "
                  "stretches' spectra are averaged weighted by their number of segments (H1 and "
                  "coherence: auto- and cross-spectra averaged over the same segments, then "
                  "divided); a stretch shorter than one segment is left out and listed")


@dataclass(frozen=True)
class SensorEvaluation:
    """ISO 2631-1 and spectra of one triaxial sensor.

    iso : seat-surface evaluation (x, y Wd; z Wk) of this sensor's signal.
    peaks : sprung/unsprung peaks of the unweighted vertical PSD (per gap-free stretch).
    band : unweighted vertical r.m.s. in ``band.band_hz`` (4-8 Hz by default), from each gap-free
        stretch's FFT.
    spectrum_plan : the PSD's Welch segments: per stretch, and the stretches left out.
    """

    name: str
    iso: TriaxialEvaluation
    peaks: NaturalFrequencies
    band: BandRms
    spectrum_plan: stretches.SegmentPlan | None = None


@dataclass(frozen=True)
class TransmissibilityAt:
    """|H1| and coherence of seat z / differential z at one frequency."""

    label: str
    frequency_hz: float
    magnitude: float
    coherence: float


@dataclass(frozen=True)
class TransmissibilitySummary:
    """Transmissibility seat z / differential z (H1) and the numbers a report quotes.

    at_sprung : at the body mode (seat); at_unsprung : at the wheel mode (differential);
    max_in_band : the largest |H1| in ``band_hz``. plan : the Welch segments per stretch.
    """

    at_sprung: TransmissibilityAt | None
    at_unsprung: TransmissibilityAt | None
    max_in_band: TransmissibilityAt
    mean_coherence: float
    band_hz: tuple[float, float]
    spectrum: Transmissibility = field(repr=False)
    input: str = "diff z"
    output: str = "seat z"
    plan: stretches.SegmentPlan | None = None


@dataclass(frozen=True)
class RecordingEvaluation:
    """Everything ``tuktuk analyze`` reports about a record.

    ``pieces`` are the gap-free stretches the spectra were taken over; ``notes`` say how (segments,
    segment length, resolution, per stretch, and which stretches were left out as too short).
    ``modes``: the body mode from the seat, the wheel mode from the differential
    (:func:`analysis.spectral_peaks.ride_modes`).
    """

    fs: float
    duration_s: float
    n_samples: int
    evaluation_sensor: str
    sensors: tuple[SensorEvaluation, ...]
    transmissibility: TransmissibilitySummary | None
    warnings: tuple[str, ...]
    settings: dict
    pieces: tuple[stretches.Piece, ...] = ()
    notes: tuple[str, ...] = ()
    modes: RideModes | None = None

    def sensor(self, name: str) -> SensorEvaluation:
        """The :class:`SensorEvaluation` called ``name``."""
        for s in self.sensors:
            if s.name == name:
                return s
        raise KeyError(name)

    @property
    def evaluation(self) -> SensorEvaluation:
        """The evaluation sensor's results (the seat when there is one)."""
        return self.sensor(self.evaluation_sensor)


def _at(t: Transmissibility, label: str, f0: float) -> TransmissibilityAt:
    i = int(np.argmin(np.abs(t.frequency_hz - f0)))
    return TransmissibilityAt(label, float(t.frequency_hz[i]), float(t.magnitude[i]),
                              float(t.coherence[i]))


def spectrum_pieces(n_rows: int, *, select: slice | None = None, breaks=(), t=None,
                    label: str | None = None) -> tuple[stretches.Piece, ...]:
    """The gap-free stretches of the evaluated rows, for the spectra.

    The rows of ``select`` (all ``n_rows`` when None) cut at ``breaks`` (rows where a new
    continuous stretch starts, :func:`analysis.preprocess.continuous_breaks`). ``label`` names
    the rows ("lap 3"; default "the record" or "the selection"); with ``t`` (row times, s) a
    stretch of a cut range is named by its times. Every row is in a piece (even a one-row
    stretch), so a report can list what a spectrum left out.

    Examples
    --------
    >>> [(p.start, p.stop) for p in spectrum_pieces(10, breaks=(4,))]
    [(0, 4), (4, 10)]
    """
    start, stop, _ = (slice(None) if select is None else select).indices(int(n_rows))
    name = label or ("the record" if select is None else "the selection")
    return stretches.split_pieces([(start, stop)], breaks=breaks, labels=[name], t=t,
                                  min_samples=1)


def _skipped_warning(what: str, plan: stretches.SegmentPlan) -> str:
    """The stretches a spectrum left out, in one sentence (samples not in any segment)."""
    n = len(plan.skipped)
    return (f"{what}: {n} gap-free stretch{'es' if n != 1 else ''} shorter than one "
            f"{plan.nperseg}-sample Welch segment ({plan.resolution_hz:.3g} Hz) left out: "
            + ", ".join(f"{p.label} ({p.n_samples} samples)" for p in plan.skipped))


def _sensor(name: str, whole: np.ndarray, fs: float, pcs, named: bool, warnings: list, *,
            select, breaks, filter_method, running_method, daily_exposure_h, resolution_hz,
            band_hz) -> SensorEvaluation:
    """ISO 2631-1, PSD peaks and band r.m.s. of one sensor (its warnings appended)."""
    iso = evaluate_triaxial(whole, fs, filter_method=filter_method,
                            running_method=running_method, daily_exposure_h=daily_exposure_h,
                            select=select, breaks=breaks)
    # Welch segments inside each gap-free stretch: joining the stretches end to end would
    # put a step and two unrelated signals into the segments that straddle a junction.
    peaks = natural_frequency_peaks(whole[:, 2], fs, pieces=pcs, resolution_hz=resolution_hz)
    band = band_rms(whole[:, 2], fs, band_hz, pieces=pcs)
    if band.skipped:
        warnings.append(f"{name}: band r.m.s.: {len(band.skipped)} gap-free stretches shorter "
                        "than 8 samples left out: "
                        + ", ".join(f"{p.label} ({p.n_samples} samples)" for p in band.skipped))
    for w in iso.warnings + peaks.warnings:
        text = f"{name}: {w}" if named else w
        if text not in warnings:
            warnings.append(text)
    return SensorEvaluation(name, iso, peaks, band, peaks.plan)


def _transmissibility_summary(channels, fs, pcs, modes: RideModes, band_hz, notes: list,
                              warnings: list) -> TransmissibilitySummary:
    """Seat z / differential z over the gap-free stretches, and the numbers a report quotes."""
    t_h = transmissibility(np.asarray(channels["diff"], dtype=float)[:, 2],
                           np.asarray(channels["seat"], dtype=float)[:, 2], fs, pieces=pcs)
    t_plan = t_h.plan
    notes.append(f"transmissibility: {t_plan.describe()}")
    if t_plan.skipped:
        warnings.append(_skipped_warning("transmissibility", t_plan))
    lo, hi = band_hz
    sel = (t_h.frequency_hz >= lo) & (t_h.frequency_hz <= min(hi, fs / 2))
    # Body bounce shows best on the seat, wheel hop on the differential (ride_modes).
    i = np.flatnonzero(sel)[int(np.nanargmax(t_h.magnitude[sel]))]
    body, wheel = modes.body.frequency_hz, modes.wheel.frequency_hz
    return TransmissibilitySummary(
        at_sprung=_at(t_h, "sprung", body) if body is not None else None,
        at_unsprung=_at(t_h, "unsprung", wheel) if wheel is not None else None,
        max_in_band=TransmissibilityAt("max", float(t_h.frequency_hz[i]),
                                       float(t_h.magnitude[i]), float(t_h.coherence[i])),
        mean_coherence=float(np.nanmean(t_h.coherence[sel])),
        band_hz=(float(lo), float(hi)),
        spectrum=t_h,
        plan=t_plan,
    )


def _ride_modes(sensors, ev: str) -> RideModes:
    """Body mode from the seat (or from a single sensor other than the differential: the
    evaluation position), wheel mode from the differential only."""
    by_name = {s.name: s.peaks for s in sensors}
    seat = by_name.get("seat", by_name.get(ev) if ev != "diff" else None)
    return ride_modes(seat, by_name.get("diff"))


def evaluate_record(channels: dict, fs: float, *, evaluation_sensor: str | None = None,
                    filter_method: str = "fft", running_method: str = "linear",
                    daily_exposure_h: float = 8.0, resolution_hz: float = 0.1,
                    band_hz: tuple[float, float] = (4.0, 8.0),
                    transmissibility_band_hz: tuple[float, float] = (0.5, 20.0),
                    select: slice | None = None, breaks=(), t=None,
                    pieces=None) -> RecordingEvaluation:
    """Evaluate every sensor of a record; transmissibility when both seat and diff exist.

    Parameters
    ----------
    channels : dict
        Sensor name → (n, 3) gravity-aligned acceleration, m/s² (``"seat"``, ``"diff"``, or any
        single name).
    fs : float
        Sample rate in Hz.
    evaluation_sensor : str, optional
        Which sensor is the ISO 2631-1 evaluation position (default ``"seat"`` if present, else
        the first).
    filter_method, running_method, daily_exposure_h
        See :func:`analysis.iso2631.evaluate_triaxial`.
    resolution_hz : float
        PSD resolution for the peaks.
    band_hz : tuple
        Band for :func:`analysis.spectra.band_rms` of the vertical.
    transmissibility_band_hz : tuple
        Band over which the transmissibility maximum and mean coherence are taken.
    select : slice, optional
        Only these rows (a lap): weighted as part of the whole record, numbers over the slice.
    breaks : sequence of int
        Rows where a new continuous stretch starts: no filter or Welch segment crosses them.
    t : array_like, optional
        Row times (s), only to name the stretches in the notes by their times.
    pieces : sequence of analysis.stretches.Piece, optional
        The gap-free stretches for the spectra; default :func:`spectrum_pieces` of ``select``
        and ``breaks``.
    """
    if not channels:
        raise AnalysisInputError("no sensors to evaluate")
    names = list(channels)
    ev = evaluation_sensor or ("seat" if "seat" in channels else names[0])
    if ev not in channels:
        raise AnalysisInputError(f"no sensor {ev!r}; have {', '.join(names)}")
    n_rows = int(np.asarray(channels[names[0]]).shape[0])
    pcs = tuple(pieces) if pieces is not None else spectrum_pieces(
        n_rows, select=select, breaks=breaks, t=t)
    sensors = []
    warnings: list[str] = []
    for name in names:
        sensors.append(_sensor(name, np.asarray(channels[name], dtype=float), fs, pcs,
                               len(names) > 1, warnings, select=select, breaks=breaks,
                               filter_method=filter_method, running_method=running_method,
                               daily_exposure_h=daily_exposure_h, resolution_hz=resolution_hz,
                               band_hz=band_hz))
    notes: list[str] = []
    # The sensors share their rows, hence the plan: one note for all of them.
    psd_plan = sensors[0].spectrum_plan
    notes.append(f"z PSD ({', '.join(names)}): {psd_plan.describe()}")
    if psd_plan.skipped:
        warnings.append(_skipped_warning("z PSD", psd_plan))
    modes = _ride_modes(sensors, ev)
    trans = None
    if "seat" in channels and "diff" in channels:
        trans = _transmissibility_summary(channels, fs, pcs, modes, transmissibility_band_hz,
                                          notes, warnings)
    first = sensors[0].iso.axes[0]
    return RecordingEvaluation(
        fs=float(fs), duration_s=first.duration_s, n_samples=first.n_samples,
        evaluation_sensor=ev, sensors=tuple(sensors), transmissibility=trans,
        warnings=tuple(warnings),
        settings={"fs_hz": float(fs), "filter_method": filter_method,
                  "running_method": running_method, "tau_s": 1.0,
                  "daily_exposure_h": daily_exposure_h, "psd_resolution_hz": resolution_hz,
                  "band_hz": list(band_hz), "sprung_band_hz": [0.5, 3.0],
                  "unsprung_band_hz": [5.0, 20.0],
                  "transmissibility_band_hz": list(transmissibility_band_hz),
                  "spectra_method": SPECTRA_METHOD},
        pieces=pcs, notes=tuple(notes), modes=modes,
    )
