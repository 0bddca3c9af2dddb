"""Virtual setup studies for the compare and catalog tests, generated once per test session.

Every recording is a real session folder written by the virtual tuk-tuk (firmware bytes,
decoded samples, manifest with laps and segment marks). Laps are one loop of a 400 m route
(the 16 campus segments) so a recording takes seconds to make, not minutes.
"""

from __future__ import annotations

import pytest

PLAN = ((30.0, 1), (30.0, 2), (40.0, 1), (40.0, 2))
ROUTE_M = 400.0
#: Road seeds driven by both field-soft and field-hard.
PAIRED_SEEDS = (1, 2)
#: field-soft on 21 different roads: 20 consecutive seed pairs.
SAME_PRESET_SEEDS = tuple(range(100, 121))


def _make(root, preset, seed, vehicle, day, plan=PLAN):
    from tuktuk_tui.sim.study import make_study_session

    return make_study_session(root, preset=preset, seed=seed, plan=plan,
                              route_length_m=ROUTE_M, vehicle=vehicle,
                              created=f"2026-01-{day:02d}T09:00:00Z", idle_s=1.0)


@pytest.fixture(scope="session")
def study(tmp_path_factory):
    """``{"root", "paired": {seed: (soft, hard)}, "same": {seed: path}, "extra": [paths]}``.

    The paired sessions are the only ones of their vehicles ("tuk-tuk soft-<seed>",
    "tuk-tuk hard-<seed>"), so a catalog query by vehicle selects exactly one recording.
    Together 4 + 21 + 25 = 50 sessions.
    """
    root = tmp_path_factory.mktemp("recordings")
    paired = {s: (_make(root, "field-soft", s, f"tuk-tuk soft-{s}", 5),
                  _make(root, "field-hard", s, f"tuk-tuk hard-{s}", 5)) for s in PAIRED_SEEDS}
    same = {s: _make(root, "field-soft", s, f"tuk-tuk {'CDE'[s % 3]}", 6 + s % 3)
            for s in SAME_PRESET_SEEDS}
    extra = [_make(root, ("field", "field-hard")[i % 2], 200 + i, f"tuk-tuk {'FG'[i % 2]}",
                   10 + i % 4, plan=((30.0, 1), (40.0, 1))) for i in range(25)]
    return {"root": root, "paired": paired, "same": same, "extra": extra}


@pytest.fixture(scope="session")
def metrics_of():
    """``metrics_of(path)``: :func:`lap_metrics` of a recording, computed once per session."""
    from tuktuk_tui.recording.lap_metrics import lap_metrics

    cache = {}

    def get(path):
        key = str(path)
        if key not in cache:
            cache[key] = lap_metrics(path)
        return cache[key]

    return get


@pytest.fixture(scope="session")
def catalog(study, tmp_path_factory):
    """The catalog of all 50 study sessions (built once per test session)."""
    from tuktuk_tui.recording.catalog import build_catalog

    out = tmp_path_factory.mktemp("catalog")
    res = build_catalog(study["root"], out, jobs=2)
    assert res.failed == []
    assert len(res.added) == 50
    return out
