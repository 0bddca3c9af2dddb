"""The live ISO 2631-1 evaluator: the streaming weighted running r.m.s. (1 s, Eq. 2), a_w, MTVV
and peak since the lap start, fed chunk by chunk for the live view."""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from analysis.errors import AnalysisInputError
from analysis.iso2631.assessment import comfort_reaction
from analysis.iso2631.metrics import TAU_S
from analysis.weighting import WeightingFilter

__all__ = ["LiveState", "LiveEvaluator"]


@dataclass(frozen=True)
class LiveState:
    """What the live view shows after a chunk (all in m/s²).

    running_rms : the linear 1 s running r.m.s. of the last weighted sample (Eq. 2); during the
        first second since the start it integrates what exists (reads low).
    weighted_rms : a_w since the lap start (or the last :meth:`LiveEvaluator.reset`).
    mtvv : max running r.m.s. since the start (full 1 s windows only; 0 before).
    peak : max |a_w| since the start.
    duration_s, n_samples : since the start.
    comfort : Annex C label of ``weighted_rms``.
    """

    running_rms: float
    weighted_rms: float
    mtvv: float
    peak: float
    duration_s: float
    n_samples: int
    comfort: str
    weighting: str


class LiveEvaluator:
    """Streaming Wk evaluation for the live view: feed chunks of raw vertical acceleration.

    Uses the causal IIR weighting (:class:`analysis.weighting.WeightingFilter`, ``"fitted"``), a
    ring of the last τ·fs squared samples for the linear running r.m.s., and running sums for a_w
    since the start. Cost per chunk is O(chunk), memory O(τ·fs).

    Parameters
    ----------
    fs : float
        Sample rate in Hz (>= 50).
    weighting : str
        ``"Wk"`` by default (vertical seat).
    tau_s : float
        Running r.m.s. integration time.

    Examples
    --------
    >>> import numpy as np
    >>> live = LiveEvaluator(250.0)
    >>> s = live.update(9.81 + np.zeros(250))
    >>> round(s.weighted_rms, 9)  # gravity alone: no vibration
    0.0
    """

    def __init__(self, fs: float, *, weighting: str = "Wk", tau_s: float = TAU_S,
                 method: str = "fitted"):
        self.fs = float(fs)
        self.weighting = weighting
        self.tau_s = tau_s
        self._filter = WeightingFilter(weighting, fs, method=method)
        #: The digital weighting in use and its measured accuracy at this rate.
        self.design = self._filter.design
        #: None, or the sentence to show when this rate cannot represent the weighting's band.
        self.warning = self.design.warning
        self._n_win = max(1, int(round(tau_s * fs)))
        self.reset(keep_filter_state=False)

    def reset(self, *, keep_filter_state: bool = True) -> None:
        """Start a new lap: a_w, MTVV and peak restart; the weighting filter keeps its state
        (so the lap does not begin with a filter transient) unless ``keep_filter_state=False``."""
        if not keep_filter_state:
            self._filter.reset()
        self._ring = np.zeros(self._n_win)
        self._win_sum = 0.0
        self._sum_sq = 0.0
        self._n = 0
        self._mtvv = 0.0
        self._peak = 0.0

    def update(self, chunk) -> LiveState:
        """Feed raw samples (m/s², gravity allowed), return the state after the last sample."""
        x = np.asarray(chunk, dtype=float).ravel()
        if x.size:
            if not np.all(np.isfinite(x)):
                raise AnalysisInputError("live chunk contains NaN/inf samples")
            aw = self._filter.process(x)
            sq = aw * aw
            self._sum_sq += float(np.sum(sq))
            self._peak = max(self._peak, float(np.max(np.abs(aw))))
            # Window sums at every sample of this chunk (for MTVV), from the ring + the chunk.
            nw = self._n_win
            hist = np.concatenate([self._ring, sq])  # the ring holds the last nw squares
            c = np.concatenate([[0.0], np.cumsum(hist)])
            idx = np.arange(nw + 1, len(hist) + 1)
            win = c[idx] - c[idx - nw]
            n_before = self._n
            self._n += x.size
            full = np.arange(n_before + 1, self._n + 1) >= nw
            if np.any(full):
                self._mtvv = max(self._mtvv, float(np.sqrt(max(np.max(win[full]), 0.0) / nw)))
            self._win_sum = float(max(win[-1], 0.0))
            tail = hist[-nw:]
            self._ring = tail.copy()
        n = self._n
        a_w = math.sqrt(self._sum_sq / n) if n else 0.0
        return LiveState(
            running_rms=math.sqrt(self._win_sum / self._n_win),
            weighted_rms=a_w,
            mtvv=self._mtvv,
            peak=self._peak,
            duration_s=n / self.fs,
            n_samples=n,
            comfort=comfort_reaction(a_w).label,
            weighting=self.weighting,
        )
