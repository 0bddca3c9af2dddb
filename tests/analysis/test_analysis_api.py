"""The ISO owner's modules keep their promises: __all__, a docstring on every public name, frozen
result dataclasses, no UI imports."""

from __future__ import annotations

import dataclasses
import importlib
import inspect

import pytest

PURE = ["analysis.weighting", "analysis.iso2631", "analysis.spectra", "analysis.preprocess",
        "analysis.preparation", "analysis.evaluation"]
REPORT = ["analysis.report", "analysis.report.recording", "analysis.report.values",
          "analysis.report.settings", "analysis.report.comfort", "analysis.report.spectra",
          "analysis.report.modal", "analysis.report.tuning", "analysis.report.quality",
          "analysis.report.provenance", "analysis.report.build"]
LOADING = ["tuktuk_tui.recording.importer", "tuktuk_tui.recording.loader",
           "tuktuk_tui.recording.manifest", "tuktuk_tui.jsonout", "tuktuk_tui.cli.analyze"]
MODULES = PURE + REPORT + LOADING


@pytest.mark.parametrize("name", MODULES)
def test_public_names_are_documented(name):
    mod = importlib.import_module(name)
    assert mod.__doc__ and len(mod.__doc__.strip()) > 40
    assert hasattr(mod, "__all__")
    for public in mod.__all__:
        obj = getattr(mod, public)
        if inspect.isfunction(obj) or inspect.isclass(obj):
            assert obj.__doc__, f"{name}.{public} has no docstring"
        if inspect.isclass(obj) and dataclasses.is_dataclass(obj):
            assert obj.__dataclass_params__.frozen, f"{name}.{public} is not frozen"


def test_analysis_modules_stay_pure():
    for name in PURE:
        src = inspect.getsource(importlib.import_module(name))
        for bad in ("import textual", "import serial", "tuktuk_tui", "matplotlib", "plotext",
                    "open("):
            assert bad not in src, (name, bad)


@pytest.mark.parametrize("name", PURE + ["analysis.report", "tuktuk_tui.recording.manifest",
                                          "tuktuk_tui.jsonout"])
def test_docstring_examples_hold(name):
    import doctest

    result = doctest.testmod(importlib.import_module(name), optionflags=doctest.ELLIPSIS)
    assert result.attempted > 0 and result.failed == 0
