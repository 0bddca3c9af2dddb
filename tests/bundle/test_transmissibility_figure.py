"""The report's transmissibility figure draws only the bins with a coherent input."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from tuktuk_tui.bundle.writer import make_report

DEMO = Path(__file__).resolve().parents[2] / "recordings" / "demo-paper-plan"


@pytest.fixture(scope="module")
def demo_report():
    assert (DEMO / "manifest.json").is_file(), "recordings/demo-paper-plan is missing"
    return make_report(DEMO, generated_at="2026-01-01T00:00:00Z")


def test_transmissibility_figure_leaves_out_incoherent_bins(demo_report):
    from tuktuk_tui.bundle.spectra_figures import coherent_transmissibility

    speed = next(s for s in demo_report.spectra.speeds if s.speed_kmh == 20.0)
    f = np.asarray(speed.transmissibility_frequency_hz)
    coh = np.asarray(speed.coherence)
    mag = coherent_transmissibility(speed)
    # 20 km/h: the road gives no input above ~16 Hz, coherence ~0 there: nothing drawn.
    assert np.all(np.isnan(mag[(f > 17) & (f < 30)]))
    keep = coh >= 0.5
    assert keep[(f > 2) & (f < 15)].all()
    np.testing.assert_array_equal(mag[keep], np.asarray(speed.transmissibility)[keep])
