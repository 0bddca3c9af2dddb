"""The live ISO 2631-1 evaluators, fed chunk by chunk for the live view.

* :class:`LiveEvaluator` - one axis: the streaming weighted running r.m.s. (1 s, Eq. 2), a_w,
  MTVV and peak since the lap start;
* :class:`LiveTotalValue` - the seat's comfort total value a_v (6.5, Eq. 10) from three of them
  (Wd x, Wd y, Wk z; k = 1 for comfort, 8.2.3), the one basis of every Annex C label.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from analysis.errors import AnalysisInputError
from analysis.iso2631.assessment import K_FACTORS, ComfortReaction, comfort_reaction
from analysis.iso2631.metrics import TAU_S
from analysis.weighting import WeightingFilter

__all__ = ["LiveState", "LiveEvaluator", "LiveTotal", "LiveTotalValue"]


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


@dataclass(frozen=True)
class LiveTotal:
    """The seat's comfort total value after a chunk (m/s²; ISO 2631-1 6.5, k = 1, 8.2.3).

    running_a_v : √(Σ k² r_i²) of the three axes' 1 s running r.m.s. r_i (the same 1 s
        window on each axis, so it is the running r.m.s. of the combined signal).
    a_v : √(Σ k² a_wi²) of the axes' a_w since the lap start.
    axes : the per-axis :class:`LiveState`, x, y, z.
    reaction : Annex C reaction of ``a_v`` (the label and every band that holds it).
    running_reaction : the same of ``running_a_v`` (shown between laps).
    """

    running_a_v: float
    a_v: float
    axes: tuple[LiveState, LiveState, LiveState]
    reaction: ComfortReaction
    running_reaction: ComfortReaction


class LiveTotalValue:
    """Streaming comfort total value a_v of the seat: a :class:`LiveEvaluator` per axis (Wd x,
    Wd y, Wk z; k from ``K_FACTORS["comfort_seat"]``), fed chunks of shape (n, 3).

    The reports label every lap by the same a_v (``analysis.report.comfort``); live and
    offline differ only in the filter (causal IIR here, FFT offline) and in gravity (the live
    sensor axes, the reports' projection on the measured vertical; the Wd/Wk high-pass removes
    the static part either way).

    Examples
    --------
    >>> import numpy as np
    >>> live = LiveTotalValue(250.0)
    >>> t = np.arange(2500) / 250.0
    >>> seat = np.column_stack([0.3 * np.sin(2 * np.pi * 1.0 * t), 0 * t,
    ...                         9.81 + 0.4 * np.sin(2 * np.pi * 6.3 * t)])
    >>> s = live.update(seat)
    >>> a_x, a_z = s.axes[0].weighted_rms, s.axes[2].weighted_rms
    >>> bool(abs(s.a_v - np.hypot(a_x, a_z)) < 1e-12), round(s.a_v, 2), s.reaction.label
    (True, 0.37, 'a little uncomfortable')
    """

    def __init__(self, fs: float, *, tau_s: float = TAU_S, method: str = "fitted"):
        factors = K_FACTORS["comfort_seat"]
        self.k = tuple(factors[a][0] for a in ("x", "y", "z"))
        self.weightings = tuple(factors[a][1] for a in ("x", "y", "z"))
        self._axes = tuple(LiveEvaluator(fs, weighting=w, tau_s=tau_s, method=method)
                           for w in self.weightings)
        #: The first warning of the three weightings at this rate, or None.
        self.warning = next((e.warning for e in self._axes if e.warning), None)

    def reset(self) -> None:
        """Start a new lap on every axis (the filters keep their state)."""
        for evaluator in self._axes:
            evaluator.reset()

    def update(self, chunk) -> LiveTotal:
        """Feed raw seat samples (n, 3) in m/s², gravity allowed; the total after the last."""
        x = np.asarray(chunk, dtype=float)
        if x.ndim != 2 or x.shape[1] != 3:
            raise AnalysisInputError(f"the live total value needs (n, 3) seat samples, got "
                                     f"shape {x.shape}")
        states = tuple(e.update(x[:, i]) for i, e in enumerate(self._axes))
        running = math.sqrt(sum((k * s.running_rms) ** 2 for k, s in zip(self.k, states)))
        a_v = math.sqrt(sum((k * s.weighted_rms) ** 2 for k, s in zip(self.k, states)))
        return LiveTotal(running, a_v, states, comfort_reaction(a_v), comfort_reaction(running))
