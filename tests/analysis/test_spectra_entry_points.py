"""One public function per spectral quantity, taking the gap-free stretches directly.

The PSD, the natural-frequency peaks, the transmissibility and the band r.m.s. each have one
entry point in ``analysis``; a single array is the one-stretch case of the same function, and
the stretch module holds only pieces and segment plans.
"""

from __future__ import annotations

import importlib
import pkgutil

import numpy as np
import pytest

import analysis
from analysis import evaluation, spectra, spectral_peaks, stretches
from analysis.stretches import Piece

FS = 250.0
QUANTITIES = {"welch_psd": spectra, "band_rms": spectra, "transmissibility": spectra,
              "natural_frequency_peaks": spectral_peaks}


def _modules():
    for info in pkgutil.walk_packages(analysis.__path__, "analysis."):
        yield importlib.import_module(info.name)


@pytest.mark.parametrize("name", sorted(QUANTITIES))
def test_each_quantity_is_defined_in_exactly_one_module(name):
    defined = sorted({m.__name__ for m in _modules()
                      if callable(getattr(m, name, None))
                      and getattr(getattr(m, name), "__module__", None) == m.__name__})
    assert defined == [QUANTITIES[name].__name__]


def test_no_wrapper_layer_is_left():
    for module in (stretches, evaluation):
        own = [n for n in dir(module)
               if getattr(getattr(module, n), "__module__", None) == module.__name__]
        left = [n for n in own + list(module.__all__) if n in QUANTITIES
                or n.startswith("stretch_") or n in ("StretchPsd", "StretchTransmissibility")]
        assert left == [], f"{module.__name__} still has {left}"
    assert "RunningWelch" in spectra.__all__ and "find_peak" in spectral_peaks.__all__


def test_a_single_array_is_the_one_stretch_case_bit_for_bit():
    rng = np.random.default_rng(5)
    x, y = rng.normal(size=(2, 9000))
    one = (Piece(0, x.size, "the record"),)
    assert np.array_equal(spectra.welch_psd(x, FS).psd, spectra.welch_psd(x, FS, pieces=one).psd)
    assert spectra.band_rms(x, FS) == spectra.band_rms(x, FS, pieces=one)
    a, b = spectra.transmissibility(x, y, FS), spectra.transmissibility(x, y, FS, pieces=one)
    assert np.array_equal(a.h1, b.h1) and a.plan == b.plan
    nf = spectral_peaks.natural_frequency_peaks(x, FS)
    assert nf.sprung == spectral_peaks.natural_frequency_peaks(x, FS, pieces=one).sprung
    assert nf.plan.n_segments == nf.spectrum.n_averages == 8 and len(nf.plan.used) == 1


def test_every_result_says_which_stretches_it_used():
    rng = np.random.default_rng(6)
    x, y = rng.normal(size=(2, 12000))
    pieces = (Piece(0, 5000, "lap 1"), Piece(5000, 5100, "lap 1 tail"), Piece(6000, 12000, "lap 2"))
    psd = spectra.welch_psd(x, FS, pieces=pieces, resolution_hz=0.25)
    assert [p.label for p in psd.plan.used] == ["lap 1", "lap 2"]
    assert [p.label for p in psd.plan.skipped] == ["lap 1 tail"]
    tr = spectra.transmissibility(x, y, FS, pieces=pieces)
    assert tr.n_averages == tr.plan.n_segments == 9 + 11
    band = spectra.band_rms(x, FS, pieces=pieces + (Piece(5500, 5505, "blip"),))
    assert [p.label for p in band.skipped] == ["blip"]
