"""The Examples sections of the models' docstrings run and hold."""

from __future__ import annotations

import doctest
import importlib

import pytest

MODULES = ["analysis.parameters", "analysis.road", "analysis.quarter_car",
           "analysis.bounce_pitch", "analysis.identification", "analysis.modal",
           "analysis.tuning"]


@pytest.mark.parametrize("name", MODULES)
def test_docstring_examples(name):
    result = doctest.testmod(importlib.import_module(name), optionflags=doctest.ELLIPSIS)
    assert result.attempted > 0 and result.failed == 0
