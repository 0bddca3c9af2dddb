"""The gap-free stretches of a recording, and how Welch segments are laid inside them.

A recording's laps are separate stretches of road with idle pauses between them, and a lost
frame splits a lap into gap-free pieces. Gluing the pieces end to end and running one Welch
estimate over the result lets some segments straddle a junction: they see a step and two
unrelated signals, which leaks power into every bin and biases the cross-spectrum (the
coherence drops near the junction's segments). Here a :class:`Piece` is one such stretch
(rows of the whole series) and a :class:`SegmentPlan` says how many Welch segments of which
length lie wholly inside each; the spectra of :mod:`analysis.spectra` take the pieces and
average over exactly those segments. Pieces shorter than one segment contribute nothing; the
plan counts them so that a report can say which samples were left out.

Examples
--------
>>> pieces = (Piece(0, 15000, "lap 1"), Piece(15000, 30000, "lap 2"))
>>> plan = plan_segments(pieces, 250.0, resolution_hz=0.1, min_averages=8)
>>> plan.n_segments, plan.nperseg, [p.n_segments for p in plan.used]
(22, 2500, [11, 11])
"""

from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np

from analysis.errors import AnalysisInputError

__all__ = [
    "Piece",
    "split_pieces",
    "segment_count",
    "SegmentPlan",
    "plan_segments",
    "whole_record",
    "piece_rows",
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


def whole_record(n: int, pieces=None) -> tuple[Piece, ...]:
    """``pieces`` as a tuple; without them the whole ``n``-row series is one stretch.

    Examples
    --------
    >>> whole_record(100)
    (Piece(start=0, stop=100, label='the record', n_segments=0),)
    """
    if pieces is None:
        return (Piece(0, int(n), "the record"),)
    return tuple(pieces)


def piece_rows(a: np.ndarray, p: Piece, name: str) -> np.ndarray:
    """The rows of ``p`` in the series ``a``, checked: inside the series and all finite.

    Raises
    ------
    AnalysisInputError
        The piece reaches outside the series, or holds NaN/inf samples.
    """
    if p.start < 0 or p.stop > a.size or p.stop <= p.start:
        raise AnalysisInputError(f"{name}: {p.label or 'piece'} rows {p.start}-{p.stop} are outside "
                                 f"the {a.size}-sample series")
    seg = a[p.start:p.stop]
    if not np.all(np.isfinite(seg)):
        raise AnalysisInputError(f"{name}: {p.label or 'piece'} holds NaN/inf samples; cut the "
                                 "pieces at missing samples (split_pieces(finite=...))")
    return seg


def longest_piece(pieces) -> Piece | None:
    """The piece with the most rows (the first of equals), for time-domain use; None if none."""
    best = None
    for p in pieces:
        if best is None or p.n_samples > best.n_samples:
            best = p
    return best
