"""Report objects: the pure, frozen result of evaluating one recording.

The same objects feed every view of a report: the app's reports view renders them, and
``tuktuk_tui.bundle.writer`` writes them as Markdown, HTML, JSON, CSV and PNG. Nothing here
does I/O; :class:`RecordingData` is the container of arrays that the app package fills from
a session folder (``tuktuk_tui.recording.loader``) and :func:`build_report` turns it into a
:class:`Report`.

One module per section, each holding its objects and the code that builds them:
:mod:`.recording` (the input), :mod:`.values` (Trace, Value, clauses), :mod:`.settings`,
:mod:`.comfort`, :mod:`.spectra`, :mod:`.modal`, :mod:`.tuning`, :mod:`.quality`,
:mod:`.provenance`, and :mod:`.build` which runs them in order. Sections import only the
modules above them in that list, never each other in a circle.

Traceability: every number in a report is a :class:`Value`, which
carries its :class:`Trace` -- which samples (time range and count, which sensor), which
frequency weighting, and which clause or equation produced it.

The tree::

    Report
    ├── comfort: ComfortSection
    │   ├── rows: ComfortRow (scope recording / lap / segment; per axis AxisComfort)
    │   ├── agreement: RunAgreement (repeated runs at one speed, flagged > 10 %)
    │   └── exposure: ExposureRow (A(8) per hour of driving, daily time to EU values)
    ├── spectra: SpectraSection -> SpeedSpectrum (PSD, sprung/unsprung peaks, transmissibility)
    ├── modal: ModalSection -> ModalCheck (the paper's 10 % check), identified Values, verdicts
    ├── tuning: TuningSection -> TuningRow (original vs recommended on this recording's laps)
    ├── data_quality: DataQualitySection -> LapQuality, MetricValidity
    └── provenance: Provenance -> FileHash, settings, clauses

Sections that could not be evaluated (missing axis, too short a record, a model that
failed) keep ``available=False`` and a ``reason`` that says why, instead of disappearing.

Examples
--------
>>> import numpy as np
>>> t = np.arange(0, 10, 1 / 250)
>>> seat = np.random.default_rng(0).normal(scale=0.1, size=(t.size, 3)) + [0, 0, 9.80665]
>>> data = RecordingData.from_arrays(t, seat, name="parked")
>>> data.n_samples, data.duration_s
(2500, 9.996)
"""


from __future__ import annotations

from analysis.report.build import Report, build_report
from analysis.report.comfort import (AxisComfort, ComfortRow, ComfortSection, ExposureRow,
                                     RunAgreement)
from analysis.report.modal import ModalCheck, ModalSection
from analysis.report.provenance import FileHash, Provenance
from analysis.report.quality import DataQualitySection, LapQuality, MetricValidity
from analysis.report.recording import (AXES, G0, EvaluatedRows, Gap, Lap, RecordingData,
                                       Segment, lap_label)
from analysis.report.settings import ReportSettings
from analysis.report.spectra import SPECTRA_METHOD, SpectraSection, SpeedSpectrum
from analysis.report.tuning import TuningRow, TuningSection
from analysis.report.values import CLAUSES, Trace, Value

__all__ = [
    "G0",
    "AXES",
    "CLAUSES",
    "SPECTRA_METHOD",
    "Segment",
    "Lap",
    "lap_label",
    "Gap",
    "RecordingData",
    "EvaluatedRows",
    "Trace",
    "Value",
    "AxisComfort",
    "ComfortRow",
    "RunAgreement",
    "ExposureRow",
    "ComfortSection",
    "SpeedSpectrum",
    "SpectraSection",
    "ModalCheck",
    "ModalSection",
    "TuningRow",
    "TuningSection",
    "LapQuality",
    "MetricValidity",
    "DataQualitySection",
    "FileHash",
    "Provenance",
    "ReportSettings",
    "Report",
    "build_report",
]
