"""Lost frames are checked against the elapsed device time: a sequence counter that steps back
(or is reset) cannot count tens of thousands of frames lost in a 15 s recording."""

from __future__ import annotations

import numpy as np

from analysis.report import build_report
from tuktuk_tui.device.decoder import SampleBlock
from tuktuk_tui.recording.loader import report_data
from tuktuk_tui.recording.session import Session

G0 = 9.80665
FS = 250.0


def _session(root, seq, t):
    rng = np.random.default_rng(1)
    seat = rng.normal(scale=0.3, size=(t.size, 3)) + [0.0, 0.0, G0]
    diff = rng.normal(scale=0.6, size=(t.size, 3)) + [0.0, 0.0, G0]
    s = Session.create(root, "seq", created="2026-01-05T10:00:00Z",
                       device={"rate_hz": FS, "range_g": 4})
    s.write_samples(SampleBlock(seq, t, seat, diff, np.full(t.size, 0x03, np.uint8)))
    s.start_lap(20, 1, t=1.0)
    s.end_lap(14.0)
    s.close()
    return s.path


def test_a_counter_that_stepped_back_is_capped_by_the_device_time(tmp_path):
    n = int(15 * FS)
    t = np.arange(n) / FS
    seq = np.arange(n, dtype=np.int64)
    # A u16 counter stepping back by 300 at 7 s, unwrapped: a jump of 65,237 in one period.
    seq[int(7 * FS):] += 65536 - 300
    # A real loss elsewhere: 10 frames missing, and 11 periods of device time between rows.
    keep = np.ones(n, bool)
    keep[int(3 * FS):int(3 * FS) + 10] = False
    quality = build_report(report_data(_session(tmp_path, seq[keep], t[keep]))).data_quality
    total = quality.laps[0]
    assert total.lost_frames == 10 and total.gaps == 1
    line = next(w for w in quality.warnings if "elapsed device time" in w)
    assert "at 1 place" in line and "up to 65236 frames" in line
    assert "10 instead of 65246" in line


def test_a_clean_counter_is_not_touched(tmp_path):
    n = int(15 * FS)
    t = np.arange(n) / FS
    keep = np.ones(n, bool)
    keep[int(5 * FS):int(5 * FS) + 25] = False
    quality = build_report(report_data(_session(tmp_path, np.arange(n)[keep], t[keep]))
                           ).data_quality
    assert quality.laps[0].lost_frames == 25
    assert not any("elapsed device time" in w for w in quality.warnings)
