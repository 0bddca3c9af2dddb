"""Offline frequency-domain weighting of a whole record (the default for evaluation): the
analog H applied exactly at every FFT bin, magnitude and phase, up to Nyquist.

Examples
--------
>>> import numpy as np
>>> fs = 250.0
>>> t = np.arange(int(60 * fs)) / fs
>>> y = weight(np.sin(2 * np.pi * 6.3 * t), fs, "Wk")
>>> round(float(np.sqrt(2) * np.std(y[2500:-2500])), 3)   # |Wk(6.3 Hz)| = 1.054
1.054
"""

from __future__ import annotations

import functools
import math

import numpy as np
from scipy import fft as sfft

from analysis.errors import AnalysisInputError
from analysis.weighting.analog import _definition, analog_response
from analysis.weighting.digital import WeightingFilter, design_digital

__all__ = ["weight", "band_coverage"]

_SQRT2 = math.sqrt(2.0)

def _odd_extension(x: np.ndarray, length: int) -> np.ndarray:
    """``length`` samples continuing ``x`` past its end by odd reflection, then held constant."""
    m = min(length, x.shape[0] - 1)
    refl = 2 * x[-1:] - x[-2:-2 - m:-1] if m > 0 else x[-1:][:0]
    last = refl[-1:] if m > 0 else x[-1:]
    return np.concatenate([refl, np.repeat(last, length - m, axis=0)])


@functools.lru_cache(maxsize=16)
def _fft_response(name: str, fs: float, nfft: int) -> np.ndarray:
    """H at the rfft bins of an nfft-point transform (memoised: every axis of a record shares it)."""
    h = analog_response(name, np.fft.rfftfreq(nfft, 1.0 / fs))
    if nfft % 2 == 0:
        h[-1] = abs(h[-1])  # the Nyquist bin of a real signal must stay real
    h.flags.writeable = False
    return h


def _fft_weight(x: np.ndarray, fs: float, name: str) -> np.ndarray:
    """Frequency-domain weighting along axis 0 with edge-value padding (linear, not circular)."""
    n = x.shape[0]
    d = _definition(name)
    # Pad long enough for the slowest stage's impulse response to decay (>= 40 time constants of
    # the f1 high-pass and at least 8 s), with edge values so that no step is made at the ends.
    pad = int(math.ceil(fs * max(8.0, 40.0 / (2 * math.pi * min(d.f1, d.f6 or d.f1) / _SQRT2))))
    # A length with small prime factors (pocketfft is fast for 2, 3, 5, 7, 11): 1,200 s at
    # 250 Hz pads 305,627 samples to 306,180 rather than to the next power of two, 524,288.
    nfft = sfft.next_fast_len(n + pad, real=True)
    after = (nfft - n) // 2
    before = nfft - n - after
    # Odd reflection about the end points continues value and slope, so the record's edges do not
    # ring the filter (a plain cut would add a start transient to the peak and crest factor); the
    # circular wrap then falls in the middle of the padding, where it decays before reaching data.
    h = _fft_response(name, fs, nfft)

    def _filtered(ext: np.ndarray) -> np.ndarray:
        # Time along the last, contiguous axis: the transforms of (n, 6) columns are 1.5x faster
        # that way than strided along axis 0.
        rows = np.ascontiguousarray(np.moveaxis(ext, 0, -1))
        y = sfft.irfft(sfft.rfft(rows, axis=-1) * h, n=nfft, axis=-1)[..., :n]
        return np.moveaxis(y, -1, 0)

    odd = _filtered(np.concatenate([x, _odd_extension(x, after),
                                    _odd_extension(x[::-1], before)[::-1]]))
    # Odd reflection suits smooth records (a sine continues exactly), but on broadband road
    # vibration it reflects about one noisy end sample: the padding then sits 2·(x_end − mean)
    # off the record's level and that step rings the 0.4 Hz high-pass into the first and last
    # second (measured on the demo laps: MTVV of x +29 %, peak +38 % against the same samples
    # weighted inside the whole recording). Padding with the edge's local mean has no such
    # offset. Each column blends the two by how much their first and last second differ from
    # the rest of the record (power ratio edge/interior, |log|): an edge artefact is what makes
    # the edges differ from the interior. The blend is continuous in the data (no switch that a
    # last-bit change could flip).
    e = max(1, int(round(fs)))
    if n < 4 * e:
        return odd
    mean = _filtered(np.concatenate([x, _mean_extension(x, after, fs),
                                     _mean_extension(x[::-1], before, fs)[::-1]]))
    m_odd, m_mean = _edge_mismatch(odd, e), _edge_mismatch(mean, e)
    w_mean = m_odd / np.maximum(m_odd + m_mean, np.finfo(float).tiny)
    return odd + (mean - odd) * w_mean


def _edge_mismatch(y: np.ndarray, e: int) -> np.ndarray:
    """Per column, |log| of the power ratio of the first and last ``e`` samples to the interior."""
    tiny = np.finfo(float).tiny
    interior = np.mean(y[e:-e] ** 2, axis=0) + tiny
    return (np.abs(np.log((np.mean(y[:e] ** 2, axis=0) + tiny) / interior))
            + np.abs(np.log((np.mean(y[-e:] ** 2, axis=0) + tiny) / interior)))


def _mean_extension(x: np.ndarray, length: int, fs: float) -> np.ndarray:
    """``length`` samples of the mean of ``x``'s last second (its local level, without noise)."""
    level = x[-max(1, min(x.shape[0], int(round(fs)))):].mean(axis=0, keepdims=True)
    return np.repeat(level, length, axis=0)


def weight(x, fs: float, name: str, *, method: str = "fft", axis: int = 0) -> np.ndarray:
    """Frequency-weight a whole record.

    Parameters
    ----------
    x : array_like
        Acceleration in m/s², 1-D or N-D (time along ``axis``).
    fs : float
        Sample rate in Hz.
    name : str
        Weighting name.
    method : {"fft", "fitted", "matched", "bilinear"}
        ``"fft"``: the analog H applied exactly at every frequency bin (offline; exact to
        Nyquist). ``"fitted"``/``"matched"``/``"bilinear"``: the causal IIR of
        :func:`design_digital`, the same numbers as :class:`WeightingFilter` fed the record in any
        chunking.

    Returns
    -------
    numpy.ndarray, same shape as ``x``.
    """
    arr = np.moveaxis(np.asarray(x, dtype=float), axis, 0)
    if arr.shape[0] == 0:
        raise AnalysisInputError("empty signal: nothing to weight")
    if method == "fft":
        if not np.isfinite(fs) or fs <= 0:
            raise AnalysisInputError(f"sample rate {fs!r} is not a positive number")
        _definition(name)
        y = _fft_weight(arr, float(fs), name)
    else:
        filt = WeightingFilter(name, fs, channels=int(np.prod(arr.shape[1:], dtype=int)),
                               method=method)
        y = filt.process(arr)
    return np.moveaxis(y, 0, axis)


def band_coverage(name: str, fs: float, method: str = "fft") -> tuple[tuple[float, float], str | None]:
    """The band a realisation is valid in at ``fs`` and the warning to show, if any.

    For ``method="fft"`` the weighting is exact up to Nyquist, so the only limit is the data:
    a warning when fs/2 is below the weighting's upper band edge. For the IIR methods this is
    :func:`design_digital`'s measured ``valid_band_hz`` and ``warning``.
    """
    d = _definition(name)
    if method != "fft":
        dw = design_digital(name, fs, method=method)
        return dw.valid_band_hz, dw.warning
    if fs / 2 >= d.band_hz[1]:
        return (0.0, fs / 2), None
    return (0.0, fs / 2), (
        f"at fs = {fs:g} Hz the data cannot represent the {name} band {d.band_hz[0]:g}-"
        f"{d.band_hz[1]:g} Hz: everything above Nyquist ({fs / 2:g} Hz) is missing, so the "
        f"weighted values can be too low"
    )
