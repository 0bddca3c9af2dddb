"""One call for a whole record: ISO 2631-1 per sensor, natural-frequency peaks, band r.m.s. and
seat/differential transmissibility. Used by ``tuktuk analyze``, the benchmark and reports.

Input is gravity-aligned dynamic acceleration on a uniform grid (x, y horizontal; z vertical), as
produced by :func:`analysis.preprocess.prepare`. The seat is the evaluation position (ISO 2631-1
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

from analysis.errors import AnalysisInputError
from analysis.iso2631 import TriaxialEvaluation, evaluate_triaxial
from analysis.spectra import (
    BandRms,
    NaturalFrequencies,
    Transmissibility,
    band_rms,
    natural_frequency_peaks,
    transmissibility,
)

__all__ = [
    "SensorEvaluation",
    "TransmissibilityAt",
    "TransmissibilitySummary",
    "RecordingEvaluation",
    "evaluate_record",
]


@dataclass(frozen=True)
class SensorEvaluation:
    """ISO 2631-1 and spectra of one triaxial sensor.

    iso : seat-surface evaluation (x, y Wd; z Wk) of this sensor's signal.
    peaks : sprung/unsprung peaks of the unweighted vertical PSD.
    band : unweighted vertical r.m.s. in ``band.band_hz`` (4-8 Hz by default).
    """

    name: str
    iso: TriaxialEvaluation
    peaks: NaturalFrequencies
    band: BandRms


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

    at_sprung : at the seat's sprung peak; at_unsprung : at the differential's unsprung peak;
    max_in_band : the largest |H1| in ``band_hz``.
    """

    at_sprung: TransmissibilityAt | None
    at_unsprung: TransmissibilityAt | None
    max_in_band: TransmissibilityAt
    mean_coherence: float
    band_hz: tuple[float, float]
    spectrum: Transmissibility = field(repr=False)
    input: str = "diff z"
    output: str = "seat z"


@dataclass(frozen=True)
class RecordingEvaluation:
    """Everything ``tuktuk analyze`` reports about a record."""

    fs: float
    duration_s: float
    n_samples: int
    evaluation_sensor: str
    sensors: tuple[SensorEvaluation, ...]
    transmissibility: TransmissibilitySummary | None
    warnings: tuple[str, ...]
    settings: dict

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


def evaluate_record(channels: dict, fs: float, *, evaluation_sensor: str | None = None,
                    filter_method: str = "fft", running_method: str = "linear",
                    daily_exposure_h: float = 8.0, resolution_hz: float = 0.1,
                    band_hz: tuple[float, float] = (4.0, 8.0),
                    transmissibility_band_hz: tuple[float, float] = (0.5, 20.0),
                    select: slice | None = None, breaks=()) -> RecordingEvaluation:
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
        Evaluate only these rows (a lap): the whole record is weighted once per continuous
        stretch and the ISO 2631-1 numbers are taken over the slice (see
        :func:`analysis.iso2631.evaluate_triaxial`); spectra use the slice's samples.
    breaks : sequence of int
        Rows where a new continuous stretch starts (gaps); no weighting filter crosses them.
    """
    if not channels:
        raise AnalysisInputError("no sensors to evaluate")
    names = list(channels)
    ev = evaluation_sensor or ("seat" if "seat" in channels else names[0])
    if ev not in channels:
        raise AnalysisInputError(f"no sensor {ev!r}; have {', '.join(names)}")
    sensors = []
    warnings: list[str] = []
    for name in names:
        whole = np.asarray(channels[name], dtype=float)
        iso = evaluate_triaxial(whole, fs, filter_method=filter_method,
                                running_method=running_method, daily_exposure_h=daily_exposure_h,
                                select=select, breaks=breaks)
        acc = whole if select is None else whole[select]
        peaks = natural_frequency_peaks(acc[:, 2], fs, resolution_hz=resolution_hz)
        sensors.append(SensorEvaluation(name, iso, peaks, band_rms(acc[:, 2], fs, band_hz)))
        for w in iso.warnings + peaks.warnings:
            text = w if len(names) == 1 else f"{name}: {w}"
            if text not in warnings:
                warnings.append(text)
    trans = None
    if "seat" in channels and "diff" in channels:
        sl = slice(None) if select is None else select
        t = transmissibility(np.asarray(channels["diff"])[sl, 2],
                             np.asarray(channels["seat"])[sl, 2], fs)
        lo, hi = transmissibility_band_hz
        sel = (t.frequency_hz >= lo) & (t.frequency_hz <= min(hi, fs / 2))
        # Body bounce shows best on the seat, wheel hop on the differential.
        seat_peaks = next(s.peaks for s in sensors if s.name == "seat")
        diff_peaks = next(s.peaks for s in sensors if s.name == "diff")
        i = np.flatnonzero(sel)[int(np.nanargmax(t.magnitude[sel]))]
        trans = TransmissibilitySummary(
            at_sprung=_at(t, "sprung", seat_peaks.sprung.frequency_hz) if seat_peaks.sprung else None,
            at_unsprung=(_at(t, "unsprung", diff_peaks.unsprung.frequency_hz)
                         if diff_peaks.unsprung else None),
            max_in_band=TransmissibilityAt("max", float(t.frequency_hz[i]), float(t.magnitude[i]),
                                           float(t.coherence[i])),
            mean_coherence=float(np.nanmean(t.coherence[sel])),
            band_hz=(float(lo), float(hi)),
            spectrum=t,
        )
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
                  "transmissibility_band_hz": list(transmissibility_band_hz)},
    )
