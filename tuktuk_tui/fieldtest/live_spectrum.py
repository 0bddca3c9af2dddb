"""The live spectrum: a running Welch average of seat z and differential z that survives a
lossy link, and the two peaks with the range they may lie in.

A running Welch average (:class:`analysis.spectra.RunningWelch`) over the last
:data:`SPECTRUM_S` seconds, each 4 s segment transformed once when it is complete, and the
peaks with the range they may lie in (:func:`analysis.spectral_peaks.spectrum_peaks`).

A lost frame breaks a Welch segment: on a link losing 2.6 % of its frames (about two CRC
errors a second) no 4 s segment would ever complete. For this live view only, isolated
losses of up to :data:`BRIDGE_MAX_S` (10 frames at 250 Hz) are bridged by linear
interpolation between their neighbours; a 40 ms bridge lies far above the 20 Hz the plot
shows, so it moves the PSD by less than the estimate's own scatter. Longer gaps end the
segment. Recordings and reports never see a bridged sample. The average restarts at a lap's
start, so the spectrum shown during a lap is that lap's.

Why 60 s and a range: the virtual tuk-tuk's wheel hop is heavily damped (ζ ≈ 0.4), so the
differential's PSD has a flat top from ≈ 7.5 to 11 Hz; over 20 s (9 averages, ±33 % per
bin) its highest bin wandered from 6.5 to 13.5 Hz from one second to the next. Over 60 s (29
averages) with the peak placed at the centroid of the bins compatible with the maximum, it
stays within ≈ 8.6–9.8 Hz (bench/bench_app.py --only peaks), and the caption shows the range
of a broad peak instead of a precision it does not have.

Examples
--------
>>> import numpy as np
>>> spectrum = LiveSpectrum()
>>> seq = np.r_[0:5, 8:12]          # frames 5, 6 and 7 lost: bridged
>>> x = np.column_stack([seq, -seq]).astype(float)
>>> bridged_seq, bridged_x = spectrum.bridge(seq, x, fs=250.0)
>>> bridged_seq.tolist() == list(range(12)), bridged_x[6].tolist(), spectrum.bridged
(True, [6.0, -6.0], 3)
"""

from __future__ import annotations

import threading
from dataclasses import dataclass

import numpy as np

__all__ = ["LiveSpectrum", "SpectrumView", "SPECTRUM_S", "BRIDGE_MAX_S"]

#: Longest run of lost frames bridged for the live view (seconds).
BRIDGE_MAX_S = 0.04
#: Seconds of data averaged in the live spectrum (segments kept by the running Welch, not the
#: ring) and how often it is recomputed.
SPECTRUM_S = 60.0
SPECTRUM_EVERY_S = 0.9  # the 1 Hz timer fires a little early at times
#: Bin spacing of the live spectrum (4 s segments at any rate).
SPECTRUM_RESOLUTION_HZ = 0.25


@dataclass(frozen=True)
class SpectrumView:
    """A live spectrum: PSD of seat z and differential z, and the two peaks (Hz).

    ``sprung``/``unsprung`` are the full peaks (``range_hz``: where each may lie);
    ``sprung_pm_hz``/``unsprung_pm_hz`` are their ± when broader than a bin, else ``None``;
    ``sprung_range_hz``/``unsprung_range_hz`` the range itself, which the caption writes.
    """

    frequency_hz: np.ndarray
    seat: np.ndarray
    diff: np.ndarray
    sprung_hz: float | None
    unsprung_hz: float | None
    sprung: object | None = None
    unsprung: object | None = None
    n_averages: int = 0
    resolution_hz: float | None = None
    seconds: float = 0.0
    """Seconds of samples the average spans."""
    bridged_frames: int = 0
    """Isolated lost frames bridged (interpolated) for this live view since the average
    began; never in recordings or reports."""

    @property
    def note(self) -> str:
        """What is shown, in a few words: ``12 s averaged, 5 segments``."""
        return f"{self.seconds:.0f} s averaged, {self.n_averages} segments"

    @property
    def sprung_pm_hz(self) -> float | None:
        """± of the sprung peak when it is broader than one bin."""
        return _pm(self.sprung)

    @property
    def unsprung_pm_hz(self) -> float | None:
        """± of the unsprung peak when it is broader than one bin."""
        return _pm(self.unsprung)

    @property
    def sprung_range_hz(self) -> tuple[float, float] | None:
        """Where the sprung peak may lie when it is broader than one bin (the caption)."""
        return None if _pm(self.sprung) is None else self.sprung.range_hz

    @property
    def unsprung_range_hz(self) -> tuple[float, float] | None:
        """Where the unsprung peak may lie when it is broader than one bin (the caption)."""
        return None if _pm(self.unsprung) is None else self.unsprung.range_hz


def _pm(peak) -> float | None:
    if peak is None or peak.range_hz is None or peak.resolved:
        return None
    return peak.uncertainty_hz


class LiveSpectrum:
    """The running average behind the live spectrum (thread-safe: the screen computes it in a
    worker while tests call it on the event loop)."""

    def __init__(self) -> None:
        self._lock = threading.Lock()
        self._welch = None
        self._welch_seq: int | None = None
        self._tail: tuple[int, np.ndarray] | None = None
        self.bridged = 0
        """Frames bridged since the average began."""
        self.view: SpectrumView | None = None
        self._at = -1e9

    def restart(self) -> None:
        """Forget the average (a lap starts); samples already seen are not fed again."""
        with self._lock:
            if self._welch is not None:
                self._welch.reset()
            self._tail = None
            self.bridged = 0
            self.view = None
            self._at = -1e9

    def update(self, block, fs: float, now: float) -> SpectrumView | None:
        """Feed the samples of ``block`` not seen yet; recompute at most every
        :data:`SPECTRUM_EVERY_S`. Returns the spectrum to show (``None``: none yet)."""
        with self._lock:
            if now - self._at < SPECTRUM_EVERY_S or not len(block):
                return self.view
            self._feed(block, fs)
            welch = self._welch
            if welch is None or welch.n_averages == 0:
                return self.view  # less than one 4 s segment so far
            from analysis.spectral_peaks import ride_modes, spectrum_peaks

            self._at = now
            seat_psd, diff_psd = welch.spectrum(0), welch.spectrum(1)
            # Body from the seat, wheel from the differential, as analyze and the report.
            modes = ride_modes(spectrum_peaks(seat_psd), spectrum_peaks(diff_psd))
            body, wheel = modes.body.peak, modes.wheel.peak
            span = (seat_psd.n_averages - 1) * welch.hop + welch.nperseg
            self.view = SpectrumView(
                seat_psd.frequency_hz, seat_psd.psd, diff_psd.psd,
                modes.body.frequency_hz, modes.wheel.frequency_hz,
                body, wheel, seat_psd.n_averages, seat_psd.resolution_hz,
                span / welch.fs, self.bridged)
            return self.view

    def _feed(self, block, fs: float) -> None:
        """Hand the samples not seen yet (by sequence number) to the running Welch."""
        from analysis.spectra import RunningWelch

        if self._welch is None or self._welch.fs != fs:
            self._welch = RunningWelch(fs, resolution_hz=SPECTRUM_RESOLUTION_HZ,
                                       seconds=SPECTRUM_S, channels=2)
            self._welch_seq, self._tail = None, None
        seq = block.seq
        if self._welch_seq is not None and seq[-1] < self._welch_seq:
            # the device restarted: its numbering begins again
            self._welch_seq, self._tail = None, None
        new = slice(None) if self._welch_seq is None else seq > self._welch_seq
        seq = seq[new]
        if seq.size:
            x = np.column_stack([block.seat[new, 2], block.diff[new, 2]])
            self._welch_seq = int(seq[-1])
            seq, x = self.bridge(seq, x, fs)
            self._welch.update(seq, x)
            self._tail = (int(seq[-1]), x[-1].copy())

    def bridge(self, seq: np.ndarray, x: np.ndarray, fs: float
               ) -> tuple[np.ndarray, np.ndarray]:
        """``seq``/``x`` with runs of up to :data:`BRIDGE_MAX_S` of lost frames filled by
        linear interpolation (also across the previous call's last sample)."""
        max_missing = max(1, int(round(BRIDGE_MAX_S * fs)))
        tail = self._tail
        if tail is not None and 1 < int(seq[0]) - tail[0] <= max_missing + 1:
            seq = np.r_[tail[0], seq]
            x = np.vstack([tail[1][None, :], x])
            lead = 1
        else:
            lead = 0
        step = np.diff(seq)
        small = np.flatnonzero((step > 1) & (step <= max_missing + 1))
        if small.size == 0:
            return seq[lead:], x[lead:]
        missing = np.concatenate([np.arange(seq[i] + 1, seq[i + 1]) for i in small])
        out_seq = np.sort(np.r_[seq, missing])
        out_x = np.column_stack([np.interp(out_seq, seq, x[:, c]) for c in range(x.shape[1])])
        self.bridged += int(missing.size)
        return out_seq[lead:], out_x[lead:]
