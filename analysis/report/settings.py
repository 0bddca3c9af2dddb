"""The choices that change a report's numbers.

Examples
--------
>>> dict(ReportSettings(zeta=0.25).items())["zeta"]
'0.25'
>>> [name for name, _ in ReportSettings().items()][:3]
['agreement_threshold', 'modal_tolerance', 'model_presets']
"""

from __future__ import annotations

from dataclasses import dataclass

__all__ = ["ReportSettings"]


@dataclass(frozen=True)
class ReportSettings:
    """Every choice that changes a number in the report (recorded in the provenance).

    The EU action and limit values and the k factors are the standard's and the directive's,
    fixed in :mod:`analysis.iso2631`, not settings.
    """

    running_rms_tau_s: float = 1.0
    agreement_threshold: float = 0.10
    modal_tolerance: float = 0.10
    psd_resolution_hz: float = 0.1
    transmissibility_resolution_hz: float = 0.25
    spectrum_max_hz: float = 50.0
    sprung_band_hz: tuple[float, float] = (0.5, 3.0)
    unsprung_band_hz: tuple[float, float] = (5.0, 20.0)
    model_presets: tuple[str, ...] = ("normal", "field")
    tuning_preset: str = "field"
    zeta: float = 0.3
    tuning_surface_max_s: float = 120.0
    segments: bool = True

    def items(self) -> tuple[tuple[str, str], ...]:
        """The settings as sorted (name, repr) pairs for the provenance."""
        return tuple(
            sorted((k, repr(getattr(self, k))) for k in self.__dataclass_fields__)  # type: ignore[attr-defined]
        )
