"""Spectra over several stretches of one recording, never across a junction or a gap.

A recording's laps are separate stretches of road with idle pauses between them, and a lost
frame splits a lap into gap-free pieces. Gluing the pieces end to end and running one Welch
estimate over the result lets some segments straddle a junction: they see a step and two
unrelated signals, which leaks power into every bin and biases the cross-spectrum (the
coherence drops near the junction's segments). Here Welch runs over segments that lie wholly
inside one piece: each piece's segments are averaged by :mod:`scipy.signal` (Hann, 50 %
overlap, each segment's mean removed, as :mod:`analysis.spectra`), and the pieces' averages are
combined weighted by the number of segments each contributes -- the same as one Welch average
over all the segments. For H1 and coherence the auto- and cross-spectra are averaged over the
same segments before dividing (Bendat & Piersol, Random Data, 9.2). Pieces shorter than one
segment contribute nothing; they are counted in the :class:`SegmentPlan` so that a report can
say which samples were left out.

Examples
--------
>>> import numpy as np
>>> fs = 250.0
>>> t = np.arange(int(60 * fs)) / fs
>>> x = np.r_[np.sin(2 * np.pi * 1.1 * t), 5 + np.cos(2 * np.pi * 1.1 * t)]
>>> pieces = (Piece(0, t.size, "lap 1"), Piece(t.size, 2 * t.size, "lap 2"))
>>> psd = welch_psd(x, fs, pieces, resolution_hz=0.1)
>>> psd.plan.n_segments, psd.plan.nperseg, [p.n_segments for p in psd.plan.used]
(22, 2500, [11, 11])
"""

from __future__ import annotations

from dataclasses import dataclass, field, replace

import numpy as np
from scipy import signal

from analysis import spectra
from analysis.errors import AnalysisInputError

__all__ = [
    "Piece",
    "split_pieces",
    "segment_count",
    "SegmentPlan",
    "plan_segments",
    "StretchPsd",
    "welch_psd",
    "natural_frequency_peaks",
    "StretchTransmissibility",
    "transmissibility",
    "longest_piece",
]

#: The shortest Welch segment (as :mod:`analysis.spectra`).
MIN_NPERSEG = 8


@dataclass(frozen=True)
class Piece:
    """A gap-free run of rows ``start <= i < stop`` of a recording (one lap, or part of one).

    ``label`` names it in a report ("lap 3"); ``n_segments`` is filled in by
    :func:`plan_segments`: how many Welch segments lie inside it (0: shorter than a segment).
    """

    start: int
    stop: int
    label: str = ""
    n_segments: int = 0

    @property
    def n_samples(self) -> int:
        """Number of rows in the piece."""
        return max(0, self.stop - self.start)


def split_pieces(ranges, *, breaks=(), finite=None, labels=None, t=None, min_samples: int = 2
                 ) -> tuple[Piece, ...]:
    """Cut row ranges into gap-free pieces.

    Parameters
    ----------
    ranges : iterable of (start, stop) or slice
        Row ranges (laps), in any order; each is cut independently.
    breaks : iterable of int
        Rows where a new continuous stretch starts (a gap lies just before them), as
        :func:`analysis.preprocess.continuous_breaks` gives them.
    finite : array_like of bool, optional
        Per row, whether every channel to be used holds a value; runs of missing rows are cut
        out (a spectrum never bridges them either).
    labels : iterable of str, optional
        One name per range ("lap 3"); a range cut into several pieces names each by its rows.
    t : array_like, optional
        Row times (s): a range cut into several pieces then names each by its times
        ("lap 3 12.0-40.3 s") instead of its rows.
    min_samples : int
        Pieces with fewer rows are dropped silently (they cannot hold any spectrum at all).

    Returns
    -------
    tuple of Piece
        In the order of ``ranges``, each range's pieces in time order.
    """
    cuts = np.unique(np.asarray(list(breaks), dtype=np.int64))
    ok = None if finite is None else np.asarray(finite, dtype=bool)
    names = list(labels) if labels is not None else None
    out: list[Piece] = []
    for k, r in enumerate(ranges):
        a, b = (r.start, r.stop) if isinstance(r, slice) else (int(r[0]), int(r[1]))
        name = names[k] if names is not None else f"rows {a}-{b}"
        inner = cuts[(cuts > a) & (cuts < b)]
        bounds = [a, *[int(c) for c in inner], b]
        runs: list[tuple[int, int]] = []
        for lo, hi in zip(bounds[:-1], bounds[1:]):
            if ok is None:
                runs.append((lo, hi))
                continue
            good = ok[lo:hi]
            # Start and end of each run of True rows (a missing row ends a piece).
            edges = np.flatnonzero(np.diff(np.r_[0, good.astype(np.int8), 0]))
            runs.extend((lo + int(s), lo + int(e)) for s, e in zip(edges[::2], edges[1::2]))
        runs = [(lo, hi) for lo, hi in runs if hi - lo >= min_samples]
        whole = len(runs) == 1 and runs[0] == (a, b)
        for lo, hi in runs:
            if whole:
                label = name
            elif t is not None:
                label = f"{name} {float(t[lo]):.1f}–{float(t[hi - 1]):.1f} s"
            else:
                label = f"{name} rows {lo}-{hi}"
            out.append(Piece(lo, hi, label))
    return tuple(out)


def segment_count(n: int, nperseg: int) -> int:
    """Welch segments of ``nperseg`` with 50 % overlap inside ``n`` samples (0 if n < nperseg)."""
    if n < nperseg:
        return 0
    step = nperseg - nperseg // 2
    return 1 + (n - nperseg) // step


@dataclass(frozen=True)
class SegmentPlan:
    """Which pieces a Welch estimate used, with how many segments each, and which it skipped.

    nperseg : samples per segment (Hann, ``noverlap`` = nperseg // 2).
    resolution_hz : fs / nperseg.
    used : pieces holding at least one segment (``n_segments`` > 0).
    skipped : pieces shorter than one segment (contribute nothing).
    """

    fs: float
    nperseg: int
    noverlap: int
    resolution_hz: float
    used: tuple[Piece, ...]
    skipped: tuple[Piece, ...] = ()

    @property
    def n_segments(self) -> int:
        """Segments averaged, over all pieces."""
        return int(sum(p.n_segments for p in self.used))

    @property
    def n_samples_used(self) -> int:
        """Rows of the pieces used (a piece's tail shorter than a hop is in no segment)."""
        return int(sum(p.n_samples for p in self.used))

    @property
    def n_samples_skipped(self) -> int:
        """Rows of the pieces skipped as shorter than one segment."""
        return int(sum(p.n_samples for p in self.skipped))

    def describe(self) -> str:
        """One sentence for a report: segments, length, resolution, pieces, what was left out."""
        what = "stretch" if len(self.used) == 1 else "stretches"
        segs = "segment" if self.n_segments == 1 else "segments"
        text = (f"{self.n_segments} Welch {segs} of {self.nperseg} samples "
                f"({self.nperseg / self.fs:.3g} s, resolution {self.resolution_hz:.3g} Hz) within "
                f"{len(self.used)} gap-free {what} ("
                + ", ".join(f"{p.label}: {p.n_segments}" for p in self.used) + ")")
        if self.skipped:
            text += (f"; {len(self.skipped)} shorter than a segment left out ("
                     + ", ".join(f"{p.label}, {p.n_samples} samples" for p in self.skipped)
                     + ")")
        return text


def plan_segments(pieces, fs: float, *, resolution_hz: float, min_averages: int) -> SegmentPlan:
    """Choose the segment length and count each piece's segments.

    The segment is ``fs / resolution_hz`` samples, shortened (down to 8) until the pieces
    together hold ``min_averages`` segments -- for a single piece exactly the length
    :func:`analysis.spectra.welch_psd` would choose.

    Raises
    ------
    AnalysisInputError
        No piece, a bad rate or resolution, or no piece long enough for even a short segment.
    """
    if not (np.isfinite(fs) and fs > 0):
        raise AnalysisInputError(f"sample rate {fs!r} is not a positive number")
    if not (np.isfinite(resolution_hz) and resolution_hz > 0):
        raise AnalysisInputError(f"frequency resolution {resolution_hz!r} Hz is not a positive number")
    pcs = tuple(pieces)
    lengths = np.array([p.n_samples for p in pcs], dtype=np.int64)
    if lengths.size == 0 or lengths.max() < MIN_NPERSEG:
        raise AnalysisInputError(
            f"no gap-free stretch of at least {MIN_NPERSEG} samples to take a spectrum of; "
            "record longer laps")
    want = int(round(fs / resolution_hz))
    top = max(MIN_NPERSEG, min(want, int(lengths.max())))
    # Total segments for every candidate length at once, longest first; take the first that
    # gives min_averages (50 % overlap: hop = nperseg - nperseg // 2).
    cand = np.arange(top, MIN_NPERSEG - 1, -1, dtype=np.int64)
    hop = cand - cand // 2
    fit = lengths[None, :] >= cand[:, None]
    counts = np.where(fit, 1 + (lengths[None, :] - cand[:, None]) // hop[:, None], 0).sum(axis=1)
    ok = np.flatnonzero(counts >= min_averages)
    nper = int(cand[ok[0]]) if ok.size else MIN_NPERSEG
    used, skipped = [], []
    for p in pcs:
        n_seg = segment_count(p.n_samples, nper)
        (used if n_seg else skipped).append(replace(p, n_segments=n_seg))
    return SegmentPlan(float(fs), nper, nper // 2, fs / nper, tuple(used), tuple(skipped))


def _series(x, name: str) -> np.ndarray:
    a = np.asarray(x, dtype=float)
    if a.ndim != 1:
        raise AnalysisInputError(f"{name}: need a 1-D series, got shape {a.shape}")
    return a


def _check_piece(a: np.ndarray, p: Piece, name: str) -> np.ndarray:
    if p.start < 0 or p.stop > a.size or p.stop <= p.start:
        raise AnalysisInputError(f"{name}: {p.label or 'piece'} rows {p.start}-{p.stop} are outside "
                                 f"the {a.size}-sample series")
    seg = a[p.start:p.stop]
    if not np.all(np.isfinite(seg)):
        raise AnalysisInputError(f"{name}: {p.label or 'piece'} holds NaN/inf samples; cut the "
                                 "pieces at missing samples (split_pieces(finite=...))")
    return seg


@dataclass(frozen=True)
class StretchPsd:
    """A Welch PSD averaged over the segments of several pieces, with its :class:`SegmentPlan`.

    ``spectrum.n_averages`` is the total number of segments.
    """

    spectrum: spectra.PowerSpectrum
    plan: SegmentPlan


def welch_psd(x, fs: float, pieces, *, resolution_hz: float = 0.1, min_averages: int = 8
              ) -> StretchPsd:
    """Welch PSD of ``x`` over segments inside ``pieces`` (rows of ``x``), never across one.

    Parameters
    ----------
    x : array_like
        The whole series, m/s²; ``pieces`` index into it.
    fs : float
        Sample rate, Hz.
    pieces : iterable of Piece
        Gap-free row ranges (:func:`split_pieces`).
    resolution_hz, min_averages
        As :func:`analysis.spectra.welch_psd`, over all the pieces' segments together.
    """
    a = _series(x, "signal")
    plan = plan_segments(pieces, fs, resolution_hz=resolution_hz, min_averages=min_averages)
    total = None
    for p in plan.used:
        f, pxx = signal.welch(_check_piece(a, p, "signal"), fs=fs, window="hann",
                              nperseg=plan.nperseg, noverlap=plan.noverlap, detrend="constant",
                              scaling="density")
        # Weighted by segment count: the mean over every segment of every piece.
        total = pxx * p.n_segments if total is None else total + pxx * p.n_segments
    psd = total / plan.n_segments
    return StretchPsd(spectra.PowerSpectrum(f, psd, float(fs), plan.nperseg, plan.n_segments,
                                            plan.resolution_hz), plan)


def natural_frequency_peaks(x, fs: float, pieces, *, resolution_hz: float = 0.1,
                            sprung_band_hz=spectra.SPRUNG_BAND_HZ,
                            unsprung_band_hz=spectra.UNSPRUNG_BAND_HZ
                            ) -> tuple[spectra.NaturalFrequencies, SegmentPlan]:
    """Sprung and unsprung peaks of the per-piece Welch PSD (as the one-record version).

    Returns the :class:`analysis.spectra.NaturalFrequencies` and the plan of segments.
    """
    sp = welch_psd(x, fs, pieces, resolution_hz=resolution_hz)
    psd = sp.spectrum
    nf = spectra._peaks(psd, sprung_band_hz, unsprung_band_hz, None, 0.9,
                        too_short="stretches too short")
    return nf, sp.plan


@dataclass(frozen=True)
class StretchTransmissibility:
    """H1 and coherence from auto- and cross-spectra averaged over the pieces' segments.

    ``result`` is an :class:`analysis.spectra.Transmissibility` (``n_averages`` = segments);
    ``pxx``, ``pyy``, ``pxy`` are the averaged spectra it was divided from.
    """

    result: spectra.Transmissibility
    plan: SegmentPlan
    pxx: np.ndarray = field(repr=False)
    pyy: np.ndarray = field(repr=False)
    pxy: np.ndarray = field(repr=False)


def transmissibility(input_x, output_y, fs: float, pieces, *, resolution_hz: float = 0.25,
                     min_averages: int = 16) -> StretchTransmissibility:
    """H1 = G_xy / G_xx and γ² = |G_xy|² / (G_xx G_yy) over segments inside ``pieces``.

    ``input_x`` is the differential (unsprung), ``output_y`` the seat; both whole series on
    the same rows, ``pieces`` index into them. The spectra are averaged over all segments
    first and divided once: a coherence averaged piece by piece would be biased upwards by
    the few segments of each piece.
    """
    x = _series(input_x, "input")
    y = _series(output_y, "output")
    if x.size != y.size:
        raise AnalysisInputError(f"input and output lengths differ ({x.size} vs {y.size})")
    plan = plan_segments(pieces, fs, resolution_hz=resolution_hz, min_averages=min_averages)
    kw = dict(fs=fs, window="hann", nperseg=plan.nperseg, noverlap=plan.noverlap,
              detrend="constant")
    sxx = syy = sxy = None
    for p in plan.used:
        xs, ys = _check_piece(x, p, "input"), _check_piece(y, p, "output")
        f, pxx = signal.welch(xs, **kw)
        _, pyy = signal.welch(ys, **kw)
        _, pxy = signal.csd(xs, ys, **kw)
        w = p.n_segments
        if sxx is None:
            sxx, syy, sxy = pxx * w, pyy * w, pxy * w
        else:
            sxx, syy, sxy = sxx + pxx * w, syy + pyy * w, sxy + pxy * w
    n = plan.n_segments
    sxx, syy, sxy = sxx / n, syy / n, sxy / n
    with np.errstate(divide="ignore", invalid="ignore"):
        h1 = sxy / sxx
        coh = np.abs(sxy) ** 2 / (sxx * syy)
    h1 = np.where(np.isfinite(h1), h1, np.nan)
    coh = np.clip(np.where(np.isfinite(coh), coh, np.nan), 0.0, 1.0)
    res = spectra.Transmissibility(f, h1, np.abs(h1), np.degrees(np.angle(h1)), coh, float(fs),
                                   plan.nperseg, n, plan.resolution_hz)
    return StretchTransmissibility(res, plan, sxx, syy, sxy)


def longest_piece(pieces) -> Piece | None:
    """The piece with the most rows (the first of equals), for time-domain use; None if none."""
    best = None
    for p in pieces:
        if best is None or p.n_samples > best.n_samples:
            best = p
    return best
