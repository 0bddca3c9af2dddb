"""Build a :class:`Report` from a :class:`~analysis.report.recording.RecordingData`.

Examples
--------
>>> import numpy as np
>>> from analysis.report.build import build_report
>>> from analysis.report.recording import G0, Lap, RecordingData
>>> t = np.arange(4000) / 200.0
>>> seat = np.column_stack([0.2 * np.sin(2 * np.pi * 2.0 * t), 0.1 * np.sin(2 * np.pi * 3.0 * t),
...                         G0 + 0.5 * np.sin(2 * np.pi * 1.5 * t)])
>>> data = RecordingData.from_arrays(t, seat, fs=200.0, name="demo",
...                                  laps=(Lap(1, 30.0, 1, 160.0, 0.0, 20.0),))
>>> report = build_report(data)
>>> report.title, report.n_samples, report.duration_s
('Ride comfort report: demo', 4000, 19.995)
>>> report.tuning.available, report.tuning.reason
(False, 'needs the seat z and differential z axes')
"""

from __future__ import annotations

from dataclasses import dataclass, field

from analysis import __version__ as _analysis_version
from analysis.errors import AnalysisInputError
from analysis.report.comfort import ComfortSection, _comfort
from analysis.report.modal import ModalSection, _modal
from analysis.report.provenance import FileHash, Provenance, _library_versions, _recording_sha
from analysis.report.quality import DataQualitySection, _quality
from analysis.report.recording import RecordingData
from analysis.report.settings import ReportSettings
from analysis.report.spectra import SpectraSection, _spectra
from analysis.report.tuning import TuningSection, _tuning
from analysis.report.values import CLAUSES

__all__ = ["Report", "build_report", "build"]


@dataclass(frozen=True)
class Report:
    """The whole report of one recording."""

    title: str
    recording: str
    duration_s: float
    n_samples: int
    comfort: ComfortSection
    spectra: SpectraSection
    modal: ModalSection
    tuning: TuningSection
    data_quality: DataQualitySection
    provenance: Provenance
    warnings: tuple[str, ...] = field(default_factory=tuple)


def build_report(
    data: RecordingData,
    settings: ReportSettings | None = None,
    *,
    files: tuple[FileHash, ...] = (),
    tool_version: str = "",
    generated_at: str = "",
) -> Report:
    """Evaluate a recording into a :class:`Report` (pure: arrays in, frozen objects out).

    Parameters
    ----------
    data : RecordingData
        The recording.
    settings : ReportSettings, optional
        Choices that change numbers; defaults as in :class:`ReportSettings`.
    files : tuple of FileHash
        Hashes of the recording's files (the app package computes them).
    tool_version : str
        Version of the tool that asked for the report.
    generated_at : str
        ISO 8601 timestamp to record; the only field allowed to differ between runs.

    Returns
    -------
    Report
    """
    return build(
        data,
        settings or ReportSettings(),
        files=files,
        tool_version=tool_version,
        generated_at=generated_at,
    )


def build(data: RecordingData, settings: ReportSettings, *, files: tuple[FileHash, ...],
          tool_version: str, generated_at: str) -> Report:
    """Evaluate every section; see :func:`analysis.report.build_report`."""
    if not isinstance(data, RecordingData):
        raise AnalysisInputError("build_report needs a RecordingData; use RecordingData.from_arrays")
    warnings: list[str] = list(data.problems)
    # Every number comes from the recording's one preparation (uniform grid, gravity projected
    # once); the recorded rows only feed the data-quality section.
    rows = data.evaluated
    comfort, w = _comfort(rows, settings)
    warnings += w
    spectra_section, w = _spectra(rows, settings)
    warnings += w
    modal, w = _modal(rows, settings, spectra_section)
    warnings += w
    # Why the fit did not run, for the validity table (it fits the laps' gap-free stretches,
    # not the whole recording's duration).
    not_identified = next((x.split(": ", 1)[1] for x in w
                           if x.startswith("identification not possible: ")), None)
    tuning, w = _tuning(rows, settings, modal)
    warnings += w
    quality = _quality(data, settings, not_identified=not_identified)
    warnings += list(quality.warnings)
    flagged = [a for a in comfort.agreement if a.flagged]
    if flagged:
        warnings.append(f"{len(flagged)} repeated-run comparisons differ by more than "
                        f"{100 * settings.agreement_threshold:.0f} %")
    provenance = Provenance(
        tool="tuktuk",
        tool_version=tool_version,
        analysis_version=_analysis_version,
        recording=data.name,
        files=tuple(sorted(files, key=lambda f: f.name)),
        recording_sha256=_recording_sha(files),
        settings=settings.items() + tuple(("recording." + k, v) for k, v in data.metadata),
        clauses=tuple(sorted(CLAUSES.items())),
        library_versions=_library_versions(),
        generated_at=generated_at,
    )
    return Report(
        title=f"Ride comfort report: {data.name}",
        recording=data.name,
        duration_s=data.duration_s,
        n_samples=data.n_samples,
        comfort=comfort,
        spectra=spectra_section,
        modal=modal,
        tuning=tuning,
        data_quality=quality,
        provenance=provenance,
        warnings=tuple(dict.fromkeys(warnings)),
    )
