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
    # 20 km/h: above ~40 Hz the seat's answer to the road sinks into the sensor noise (the
    # tyre's contact patch passes little near its first zero, 55.6 Hz): coherence < 0.5 there,
    # nothing drawn. Below 30 Hz the road moves both sensors: coherent, drawn.
    far = (f > 42) & (f <= 50)
    assert np.all(coh[far] < 0.5) and np.all(np.isnan(mag[far]))
    keep = coh >= 0.5
    assert keep[(f > 2) & (f < 30)].all()
    np.testing.assert_array_equal(mag[keep], np.asarray(speed.transmissibility)[keep])
