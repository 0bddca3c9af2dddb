"""Parameter units as engineers write them, and error messages that spell them that way."""

from __future__ import annotations

import pytest

from analysis.errors import AnalysisInputError
from analysis.parameters import parse_quantity


def test_kilonewton_per_millimetre_is_a_stiffness():
    assert parse_quantity("18 kN/mm", "stiffness", "k_t") == pytest.approx(1.8e7)


def test_unit_error_lists_units_in_their_usual_spelling():
    with pytest.raises(AnalysisInputError) as err:
        parse_quantity("18 kg", "stiffness", "k_s")
    text = str(err.value)
    assert "N/m" in text and "kN/m" in text and "kn/m" not in text
    with pytest.raises(AnalysisInputError, match="N·s/m"):
        parse_quantity("500 N", "damping", "C_s")
