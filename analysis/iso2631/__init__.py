"""ISO 2631-1:1997 whole-body vibration evaluation: a_w, running r.m.s., MTVV, VDV, crest factor,
total value, comfort (Annex C), health (Annex B), daily exposure A(8) (Directive 2002/44/EC), MSDV.

Every result is a frozen dataclass that names the weighting, the realisation of the filter, the
clause or equation, and the settings it was computed with, so a number in a report can be traced.

* :mod:`analysis.iso2631.metrics` - the clause 6 quantities of one axis (and MSDV, clause 9);
* :mod:`analysis.iso2631.assessment` - Annex C comfort, Annex B health, the EU daily exposure
  and :func:`evaluate_triaxial`, the seat-surface evaluation that combines them;
* :mod:`analysis.iso2631.live` - :class:`LiveEvaluator`, the streaming running r.m.s. (1 s)
  and a_w since lap start for the live view, fed chunk by chunk, and :class:`LiveTotalValue`,
  the seat's comfort total value a_v from three of them.

Everything is re-exported here: ``from analysis.iso2631 import evaluate_axis``.

Examples
--------
>>> import numpy as np
>>> fs = 250.0
>>> t = np.arange(int(60 * fs)) / fs
>>> z = 1.0 * np.sqrt(2) * np.sin(2 * np.pi * 6.3 * t)
>>> r = evaluate_axis(z, fs, axis="z")
>>> round(r.weighted_rms, 2)    # |Wk(6.3 Hz)| = 1.054
1.05
>>> comfort_reaction(0.985).label
'fairly uncomfortable'
"""

from analysis.iso2631 import assessment, live, metrics
from analysis.iso2631.assessment import (COMFORT_BANDS, K_FACTORS, ComfortBand, ComfortReaction,
                                         DailyExposure, HealthVerdict, TriaxialEvaluation,
                                         comfort_reaction, daily_exposure, evaluate_triaxial,
                                         health_verdict)
from analysis.iso2631.live import LiveEvaluator, LiveState, LiveTotal, LiveTotalValue
from analysis.iso2631.metrics import (TAU_S, AxisEvaluation, MotionSicknessDose, TotalValue,
                                      WeightedSignal, combine_vdv, crest_factor, evaluate_axis,
                                      evaluate_weighted, motion_sickness_dose, running_rms,
                                      total_value, vibration_dose_value, weight_continuous,
                                      weighted_rms)

__all__ = metrics.__all__ + assessment.__all__ + live.__all__
