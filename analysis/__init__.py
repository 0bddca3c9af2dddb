"""Pure numerics for tuktuk: ISO 2631-1, spectra, vehicle models, modal, tuning, reports.

Arrays in, frozen dataclasses out; no I/O, no globals, and never an import of the UI,
Textual or pyserial (``tests/test_foundation.py`` asserts it).

The public names of the numerics are re-exported here, as python-control does, so that
``from analysis import evaluate_axis, quarter_car_preset, identify`` works; each module stays
importable on its own (``analysis.iso2631``, ``analysis.weighting`` ...). Modules by topic:

* ``weighting`` - ISO 2631-1 Annex A weightings: analog, digital IIR, offline FFT;
* ``iso2631`` - clause 6 metrics, Annex B/C assessment, EU daily exposure, live evaluator;
* ``spectra`` - PSD, band r.m.s., transmissibility; ``spectral_peaks`` - the body and wheel
  peaks;
* ``parameters``, ``units`` - the paper's parameter sets, presets, parameter-file text;
* ``road`` - ISO 8608 road profiles; ``quarter_car``, ``bounce_pitch`` - the models;
  ``ride_spectrum`` - ride r.m.s. from the road PSD without simulation;
* ``modal`` - natural frequencies against the paper; ``identification`` - k_s, C_s, k_t from
  two-sensor data;
* ``surface_fit``, ``bode``, ``tuning`` - the tuning study of the paper's section III.

``preprocess``, ``stretches``, ``evaluation`` and ``report`` (the recording's path from samples
to a report) are used through their modules.

Examples
--------
>>> from analysis import comfort_reaction, quarter_car_preset
>>> comfort_reaction(0.537).label
'a little uncomfortable'
>>> round(quarter_car_preset("normal").xi_s, 4)
0.6154
"""

import importlib

__version__ = "0.1.0"

# Re-exported on first use (PEP 562), so that importing one module (the CLI's ``--help`` reads
# only analysis.errors) does not load scipy and every model with it.
_MODULES = ("bode", "bounce_pitch", "errors", "identification", "iso2631", "modal", "parameters",
            "quarter_car", "ride_spectrum", "road", "spectra", "spectral_peaks", "surface_fit",
            "tuning", "units", "weighting")
# The bounce-pitch and quarter-car models each have a characteristic_coefficients of their own:
# neither is re-exported, so the name never means the wrong one.
_AMBIGUOUS = frozenset({"characteristic_coefficients"})


def _public() -> dict[str, str]:
    """Public name -> the module that defines it (the first in ``_MODULES`` order)."""
    found: dict[str, str] = {}
    for module in _MODULES:
        for name in importlib.import_module(f"analysis.{module}").__all__:
            if name not in _AMBIGUOUS:
                found.setdefault(name, module)
    return found


def __getattr__(name: str):
    if name == "__all__":
        return sorted(_public())
    if name.startswith("_") or name in _AMBIGUOUS:
        raise AttributeError(f"module 'analysis' has no attribute {name!r}")
    module = _public().get(name)
    if module is None:
        raise AttributeError(f"module 'analysis' has no attribute {name!r}")
    value = getattr(importlib.import_module(f"analysis.{module}"), name)
    globals()[name] = value
    return value


def __dir__() -> list[str]:
    return sorted(set(globals()) | set(_public()))
