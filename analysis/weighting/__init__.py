"""Frequency weightings of ISO 2631-1 Annex A (identical in ISO 8041-1): Wk, Wd, Wf, Wc, We, Wj, Wb.

Three realisations of the same definition (one module each, all re-exported here):

* :func:`analog_response` - the Annex A transfer function H(p) = K·Hh·Hl·Ht·Hs at any frequency
  (the reference; within 0.01 dB of ISO 8041-1 Annex B by construction).
* :func:`design_digital` - a digital IIR filter (second-order sections) for any fs >= 50 Hz, with the
  band it is valid in at that rate (magnitude within ``tolerance_db`` of the analog H) measured on a
  dense grid and stored in the result. ``method="matched"`` maps the analog poles exactly
  (z = e^(pT)) and fits each section's numerator to the analog magnitude by linear least squares;
  ``method="fitted"`` (default) then fits the cascade jointly (nonlinear least squares on the
  complex log response, magnitude and phase), which at 250 Hz brings Wk within 0.003 dB and
  1.2° of the analog H over 0.5-80 Hz;
  ``method="bilinear"`` is the textbook bilinear transform, kept for comparison (it warps the
  100 Hz band limit and the 12.5 Hz transition: 7.8 dB off at 80 Hz when fs = 250 Hz).
* :func:`weight` with ``method="fft"`` - offline frequency-domain weighting: the analog H applied
  exactly at every FFT bin (the record extended by odd reflection and padded, so the circular
  convolution is linear and the edges do not ring). Exact magnitude and phase
  up to Nyquist; used for whole-record evaluation. Streaming uses :class:`WeightingFilter`.

A rate that cannot represent the weighting's frequency range (0.5-80 Hz for Wk/Wd/..., ISO 2631-1
clause 1) is not an error, but the result says so: :attr:`DigitalWeighting.warning`.

Examples
--------
>>> from analysis.weighting import analog_magnitude, design_digital
>>> round(float(analog_magnitude("Wk", 6.3)), 3)
1.054
>>> d = design_digital("Wk", 250.0)
>>> d.valid_band_hz[1] > 80.0
True
"""

from analysis.weighting import analog, digital, offline
from analysis.weighting.analog import (MIN_FS_HZ, WEIGHTINGS, WeightingDefinition,
                                       analog_magnitude, analog_response, analog_sections)
from analysis.weighting.digital import (PHASE_TOLERANCE_DEG, DigitalWeighting, WeightingFilter,
                                        design_digital, digital_error_table)
from analysis.weighting.offline import band_coverage, weight

__all__ = analog.__all__ + digital.__all__ + offline.__all__
