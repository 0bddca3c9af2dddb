"""The analysis modules keep their promises: __all__, a docstring on every public name, frozen
result dataclasses, no UI or I/O, and Examples that run."""

from __future__ import annotations

import ast
import dataclasses
import doctest
import importlib
import inspect
import pkgutil

import pytest

import analysis

ANALYSIS = sorted(m.name for m in pkgutil.walk_packages(analysis.__path__, "analysis."))
MODULES = ANALYSIS + ["tuktuk_tui.recording.importer", "tuktuk_tui.recording.loader",
                      "tuktuk_tui.recording.manifest", "tuktuk_tui.jsonout", "tuktuk_tui.cli.analyze"]
UI_OR_IO = {"textual", "serial", "tuktuk_tui", "matplotlib", "plotext", "textual_plotext"}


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


@pytest.mark.parametrize("name", ANALYSIS)
def test_analysis_modules_stay_pure(name):
    tree = ast.parse(inspect.getsource(importlib.import_module(name)))
    imported = {a.name.split(".")[0] for n in ast.walk(tree) if isinstance(n, ast.Import)
                for a in n.names}
    imported |= {n.module.split(".")[0] for n in ast.walk(tree)
                 if isinstance(n, ast.ImportFrom) and n.module}
    assert not imported & UI_OR_IO, (name, imported & UI_OR_IO)
    calls = {n.func.id for n in ast.walk(tree) if isinstance(n, ast.Call)
             and isinstance(n.func, ast.Name)}
    assert "open" not in calls, f"{name} opens a file: analysis takes arrays, not paths"


@pytest.mark.parametrize("name", [m for m in ANALYSIS
                                  if m not in {"analysis.errors", "analysis.report_build"}])
def test_docstring_examples_hold(name):
    result = doctest.testmod(importlib.import_module(name), optionflags=doctest.ELLIPSIS)
    assert result.attempted > 0 and result.failed == 0


def test_the_numerics_are_reexported_from_the_package():
    for name in analysis.__all__:
        value = getattr(analysis, name)
        homes = [m for m in ANALYSIS if name in getattr(importlib.import_module(m), "__all__", ())]
        assert any(getattr(importlib.import_module(m), name) is value for m in homes), name
    for name in ("evaluate_axis", "comfort_reaction", "weight", "quarter_car_preset", "identify",
                 "tuning_report", "spectral_rms", "welch_psd"):
        assert name in analysis.__all__
    assert "characteristic_coefficients" not in analysis.__all__  # two models, two meanings


def test_importing_one_module_does_not_load_every_model():
    import subprocess
    import sys

    code = "import sys, analysis.errors; print('scipy' in sys.modules)"
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "False"
