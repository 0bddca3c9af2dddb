"""The virtual tuk-tuk's pty closes across a link-loss window even when it runs late.

On a loaded machine the runner may wake long after its tick and catch up many sample periods at
once. The port must still be closed for exactly the window's samples and reopened after it: a
catch-up that sent the samples after the window on a port never closed would turn a link loss
into frames missing on a live link. A runner that ticks every 1.6 s stands for the late one.
"""

from __future__ import annotations

import os

from tuktuk_tui.sim.faults import Fault
from tuktuk_tui.sim.pty import run_pty
from tuktuk_tui.sim.stream import FirmwareStream
from tuktuk_tui.sim.vehicle import VirtualTukTuk


def _stream() -> FirmwareStream:
    return FirmwareStream(VirtualTukTuk(20.0, seed=2), link_losses=(Fault(0.5, 1.0),))


def test_link_run_stops_at_each_window_edge():
    stream = _stream()
    rate = stream.model.rate_hz
    assert stream.link_run(int(3 * rate)) == int(1.0 * rate)  # up to the window's start
    stream.next_bytes(int(1.0 * rate))
    assert stream.link_down()
    assert stream.link_run(int(3 * rate)) == int(0.5 * rate)  # the window itself
    stream.next_bytes(int(0.5 * rate))
    assert not stream.link_down()
    assert stream.link_run(10) == 10
    assert FirmwareStream(VirtualTukTuk(20.0, seed=2)).link_run(500) == 500


def test_a_late_runner_still_closes_the_port_across_the_window(tmp_path):
    stream = _stream()
    said: list[str] = []
    link = str(tmp_path / "tuktuk-port")
    counters = run_pty(stream, 3.3, link=link, tick_s=1.6, print_fn=said.append)
    rate = stream.model.rate_hz
    assert said[0] == link
    assert "link lost" in said, said
    assert f"link back {link}" in said, said
    assert said.index("link lost") < said.index(f"link back {link}")
    assert counters.dropped_link == int(0.5 * rate)
    assert counters.generated == int(round(3.3 * rate))
    assert not os.path.exists(link) or os.path.islink(link)
