"""The live seat total value a_v: three live evaluators (Wd x, Wd y, Wk z; k = 1) whose
chunked result equals the one-shot one and agrees with the offline evaluation."""

from __future__ import annotations

import numpy as np
import pytest

from analysis.errors import AnalysisInputError
from analysis.iso2631 import LiveTotalValue, evaluate_triaxial

FS = 250.0


def _seat(seconds: float = 30.0) -> np.ndarray:
    rng = np.random.default_rng(3)
    t = np.arange(int(seconds * FS)) / FS
    return np.column_stack([0.35 * np.sin(2 * np.pi * 0.9 * t) + 0.05 * rng.standard_normal(t.size),
                            0.2 * np.sin(2 * np.pi * 1.7 * t),
                            9.81 + 0.4 * np.sin(2 * np.pi * 5.0 * t)])


def test_chunks_equal_one_shot_and_reset_starts_a_lap():
    seat = _seat()
    whole = LiveTotalValue(FS).update(seat)
    live = LiveTotalValue(FS)
    for chunk in np.array_split(seat, 37):
        state = live.update(chunk)
    assert state.a_v == pytest.approx(whole.a_v, rel=1e-12)
    assert state.running_a_v == pytest.approx(whole.running_a_v, rel=1e-12)
    live.reset()
    lap = live.update(seat[:250])
    assert lap.axes[2].n_samples == 250 and lap.a_v < whole.a_v * 2


def test_agrees_with_the_offline_total_value_and_labels_by_it():
    seat = _seat()
    state = LiveTotalValue(FS).update(seat)
    offline = evaluate_triaxial(seat, FS)
    assert state.a_v == pytest.approx(offline.comfort_total.value, rel=0.03)
    assert state.reaction.label == offline.comfort.label
    assert state.reaction.label != offline.comfort_z.label  # the case the basis decides


def test_needs_three_axes():
    with pytest.raises(AnalysisInputError, match=r"\(n, 3\)"):
        LiveTotalValue(FS).update(np.zeros((10, 2)))
