"""Benchmark of the field-test app on the real data path (pty → link → acquisition thread →
decoder → session on disk → ring buffer → live screen), headless at 80×24.

Phase 1, real time: ``tuktuk simulate`` (250 Hz, a separate process) for 60 s while the app
records; measures the app process's CPU (all its threads), event-loop stalls (a 10 ms ticker's
lateness: max and p99), and the latency from a block's arrival in the ring buffer to the first
redraw that shows it.
Phase 2, faster than real time: 30 min of the virtual tuk-tuk's bytes replayed through a pty at
``--speedup`` × real time (default 30×) while recording; RSS sampled along the way (flat memory).

Phase 3, no real time: the live peak readout's spread on the virtual tuk-tuk (``--only peaks``).
``--load N`` runs phase 1 beside N CPU-bound processes (the shared machine at its busiest); the
longest stalls are listed with the timed steps they overlapped.

Targets: CPU ≤ 30 % of one core, stalls ≤ 100 ms, latency ≤ 300 ms, flat memory.
Run: ``.venv/bin/python bench/bench_app.py`` (about 2.5 min; ``--quick`` for a 15 s / 5 min run).
"""

from __future__ import annotations

import argparse
import asyncio
import os
import subprocess
import sys
import tempfile
import threading
import time
from pathlib import Path

import numpy as np

REPO = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(REPO))

_WRITER = r"""
import os, sys, time, tty
data = open(sys.argv[1], "rb").read()
rate = float(sys.argv[2])          # bytes per second
master, slave = os.openpty(); tty.setraw(slave)
print(os.ttyname(slave), flush=True)
chunk = max(24, int(rate * 0.02)) // 24 * 24
t0 = time.monotonic(); sent = 0
while sent < len(data):
    due = t0 + sent / rate
    now = time.monotonic()
    if due > now:
        time.sleep(due - now)
    try:
        sent += os.write(master, data[sent:sent + chunk])
    except BlockingIOError:
        time.sleep(0.005)
time.sleep(1.0)
"""


def _rss_mb() -> float:
    with open("/proc/self/status") as fh:
        for line in fh:
            if line.startswith("VmRSS:"):
                return int(line.split()[1]) / 1024
    return float("nan")


class _Probe:
    """Arrival times of ring blocks and redraw times of the traces (the latency pairs)."""

    def __init__(self) -> None:
        self.arrivals: list[tuple[float, float]] = []  # (host time, newest device t)
        self.draws: list[tuple[float, float]] = []  # (host time after render, newest t shown)

    def install(self, feed, traces) -> None:
        ring = feed.ring
        original_append = ring.append

        def append(block):
            original_append(block)
            if len(block):
                self.arrivals.append((time.perf_counter(), float(block.t[-1])))

        ring.append = append
        original_render = traces.render

        def render():
            result = original_render()
            if traces.last_t is not None:
                self.draws.append((time.perf_counter(), traces.last_t))
            return result

        traces.render = render

    def latencies_ms(self) -> np.ndarray:
        if not self.draws:
            return np.array([])
        draw_t = np.array([d[0] for d in self.draws])
        draw_shown = np.maximum.accumulate(np.array([d[1] for d in self.draws]))
        out = []
        for host, t_dev in self.arrivals:
            k = np.searchsorted(draw_shown, t_dev)  # first draw showing this block
            while k < len(draw_t) and draw_t[k] < host:
                k += 1
            if k < len(draw_t):
                out.append((draw_t[k] - host) * 1e3)
        return np.array(out)


class _Timings:
    """Wall time of each redraw step on the event loop (where a stall comes from)."""

    def __init__(self) -> None:
        self.ms: dict[str, list[float]] = {}
        self.stalls: list[tuple[float, float]] = []
        """(due, woke) of the ticker's late wake-ups over 20 ms."""
        self.spans: list[tuple[float, float, str]] = []
        """(start, end, label) of every timed step, to name what a stall overlapped."""

    def wrap(self, owner, name: str, label: str) -> None:
        original = getattr(owner, name)
        times = self.ms.setdefault(label, [])
        spans = self.spans

        def timed(*args, **kwargs):
            t0 = time.perf_counter()
            try:
                return original(*args, **kwargs)
            finally:
                t1 = time.perf_counter()
                times.append((t1 - t0) * 1e3)
                spans.append((t0, t1, label.strip()))

        setattr(owner, name, timed)

    def install(self, live) -> None:
        from tuktuk_tui.ui.widgets.spectrum_plot import SpectrumPlot
        from tuktuk_tui.ui.widgets.trace_plot import TracePlot

        traces, spectrum = live.query_one(TracePlot), live.query_one(SpectrumPlot)
        feed = live.feed
        self.wrap(feed, "view", "feed.view (all of it)")
        self.wrap(feed.ring, "snapshot", "  ring.snapshot")
        self.wrap(feed, "_update_comfort", "  _update_comfort (LiveEvaluator)")
        self.wrap(feed, "_stats", "  _stats (acquisition.stats)")
        self.wrap(feed, "spectrum", "feed.spectrum (running Welch + peaks, worker)")
        if hasattr(spectrum, "prepare"):
            self.wrap(spectrum, "prepare", "SpectrumPlot.prepare (plotext build, worker)")
        self.wrap(traces, "render", "TracePlot.render (envelope, no plotext)")
        self.install_gc()
        self.wrap(spectrum, "render", "SpectrumPlot.render (prepared text)")
        self.wrap(live, "_compositor_refresh", "screen repaint (renders + compositor)")
        self.wrap(live, "_refresh_layout", "screen layout")
        if hasattr(live, "redraw_panels"):
            self.wrap(live, "redraw_panels", "LiveScreen.redraw_panels (after the frame)")
        for timer in list(live._timers):
            callback = timer._callback
            label = getattr(callback, "__name__", "")
            if label in ("redraw", "redraw_tick", "redraw_spectrum"):
                self.wrap_timer(timer, f"LiveScreen.{label} (timer, all of it)")

    def wrap_timer(self, timer, label: str) -> None:
        """Time a timer's callback (the timer holds the bound method it was given)."""
        original = timer._callback
        times = self.ms.setdefault(label, [])

        def timed():
            t0 = time.perf_counter()
            try:
                return original()
            finally:
                t1 = time.perf_counter()
                times.append((t1 - t0) * 1e3)
                self.spans.append((t0, t1, label))

        timer._callback = timed

    def install_gc(self) -> None:
        """Time the cyclic collector's passes too (a full one can stall the loop)."""
        import gc

        started: list[float] = []
        for generation in range(3):
            self.ms.setdefault(f"gc generation {generation} (any thread)", [])

        def callback(phase: str, info: dict) -> None:
            if phase == "start":
                started[:] = [time.perf_counter()]
            elif started:
                t1 = time.perf_counter()
                label = f"gc generation {info['generation']} (any thread)"
                self.ms[label].append((t1 - started[0]) * 1e3)
                self.spans.append((started[0], t1, label))

        gc.callbacks.append(callback)

    def worst_stalls(self, stalls: list[tuple[float, float]], n: int = 5) -> None:
        """The ``n`` longest stalls and the steps that overlapped them (main thread or not)."""
        for start, end in sorted(stalls, key=lambda s: s[0] - s[1])[:n]:
            inside = [f"{label} {(min(b, end) - max(a, start)) * 1e3:.0f}"
                      for a, b, label in self.spans if a < end and b > start]
            print(f"    stall {(end - start) * 1e3:5.1f} ms: {', '.join(inside) or '(no timed step)'}")

    def report(self) -> None:
        for label, values in self.ms.items():
            v = np.array(values)
            if v.size:
                print(f"    {label:<44} n {v.size:4d}  p50 {np.percentile(v, 50):5.1f}  p99 "
                      f"{np.percentile(v, 99):5.1f}  max {v.max():5.1f} ms")


async def _stall_ticker(stop: asyncio.Event, lateness: list[float],
                        stalls: list[tuple[float, float]] | None = None) -> None:
    period = 0.010
    while not stop.is_set():
        t0 = time.perf_counter()
        await asyncio.sleep(period)
        t1 = time.perf_counter()
        lateness.append(max(0.0, t1 - t0 - period) * 1e3)
        if stalls is not None and t1 - t0 - period > 0.020:
            stalls.append((t0 + period, t1))


async def _run_app(port: str, seconds: float, recordings: Path, *, probe: _Probe | None,
                   rss: list[tuple[float, float]] | None = None,
                   timings: _Timings | None = None) -> dict:
    from tuktuk_tui.ui.app import AppOptions, TuktukApp
    from tuktuk_tui.ui.screens.live import LiveScreen
    from tuktuk_tui.ui.widgets.trace_plot import TracePlot

    app = TuktukApp(AppOptions(recordings_dir=recordings))
    lateness: list[float] = []
    async with app.run_test(size=(80, 24)) as pilot:
        app.push_screen(LiveScreen(port))
        await pilot.pause()
        live = app.screen
        deadline = time.monotonic() + 15
        while (live.feed.ring is None or live.feed.ring.total < 250) and time.monotonic() < deadline:
            await asyncio.sleep(0.05)
        if probe is not None:
            probe.install(live.feed, live.query_one(TracePlot))
        if timings is not None:
            timings.install(live)
        await pilot.press("l")  # a lap: recording, a_w since lap start, lap timer
        await asyncio.sleep(3.0)  # warm-up: first spectrum, plotext themes, caches
        stop = asyncio.Event()
        ticker = asyncio.create_task(_stall_ticker(
            stop, lateness, timings.stalls if timings is not None else None))
        cpu0, wall0 = time.process_time(), time.perf_counter()
        total0 = live.feed.ring.total
        end = time.monotonic() + seconds
        while time.monotonic() < end:
            await asyncio.sleep(1.0)
            if rss is not None:
                rss.append((time.perf_counter() - wall0, _rss_mb()))
        cpu, wall = time.process_time() - cpu0, time.perf_counter() - wall0
        frames = live.feed.ring.total - total0
        stats = live.feed._stats()
        stop.set()
        await ticker
        await pilot.press("e")
        await pilot.press("d")
        await pilot.pause()
    lat = np.array(lateness)
    return {"cpu_pct": 100 * cpu / wall, "wall_s": wall, "frames": frames,
            "frames_per_s": frames / wall, "stall_max_ms": float(lat.max()),
            "stall_p99_ms": float(np.percentile(lat, 99)), "crc_errors": stats.crc_errors,
            "lost_frames": stats.lost_frames}


_BUSY = "import time\nend = time.monotonic() + float(__import__('sys').argv[1])\n" \
        "while time.monotonic() < end:\n    sum(range(10000))\n"


def _busy_load(n: int, seconds: float) -> list[subprocess.Popen]:
    """``n`` CPU-bound processes for ``seconds``: a reproducible stand-in for the other
    engineers' test runs on the shared 2-core machine (the stalls that matter come then)."""
    return [subprocess.Popen([sys.executable, "-c", _BUSY, str(seconds)]) for _ in range(n)]


#: The field day's faults: about 2.6 % of frames lost to CRC errors and a 5 s link loss at
#: 40 s (then every 60 s); the pty comes back under the same symlink.
LOSSY = ("--corrupt", "1e-3", "--link-loss", "5@40/60")


def phase_realtime(seconds: float, tmp: Path, load: int = 0, lossy: bool = False) -> None:
    tmp.mkdir(parents=True, exist_ok=True)
    faults = (*LOSSY, "--link", str(tmp / "ttyBENCH")) if lossy else ()
    sim = subprocess.Popen([sys.executable, "-m", "tuktuk_tui", "simulate", "--seed", "5",
                            *faults],
                           stdout=subprocess.PIPE, stderr=subprocess.DEVNULL, text=True)
    try:
        port = sim.stdout.readline().strip()
        probe = _Probe()
        timings = _Timings()
        busy = _busy_load(load, seconds + 30.0)
        try:
            r = asyncio.run(_run_app(port, seconds, tmp / "rt", probe=probe, timings=timings))
        finally:
            for proc in busy:
                proc.kill()
                proc.wait(5)
    finally:
        sim.terminate()
        sim.wait(5)
    lat = probe.latencies_ms()
    print(f"phase 1: 250 Hz real time for {r['wall_s']:.0f} s (tuktuk simulate on a pty), "
          f"recording, default refresh 5 Hz, 80x24"
          + (f", {load} busy processes beside it" if load else "")
          + (f", lossy link ({' '.join(LOSSY)})" if lossy else ""))
    print(f"  frames received         {r['frames']} ({r['frames_per_s']:.1f}/s), "
          f"CRC errors {r['crc_errors']}, lost {r['lost_frames']}")
    print(f"  app CPU (all threads)   {r['cpu_pct']:.1f} % of one core   (target <= 30 %: "
          f"{r['cpu_pct'] / 30:.2f} of budget)")
    print(f"  event-loop stalls       max {r['stall_max_ms']:.1f} ms, p99 {r['stall_p99_ms']:.1f} ms"
          f"   (target <= 100 ms: {r['stall_max_ms'] / 100:.2f} of budget)")
    if lat.size:
        print(f"  arrival -> on screen    p50 {np.percentile(lat, 50):.0f} ms, p99 "
              f"{np.percentile(lat, 99):.0f} ms, max {lat.max():.0f} ms over {lat.size} blocks"
              f"   (target <= 300 ms: {np.percentile(lat, 99) / 300:.2f} of budget at p99)")
    print("  time per step (event loop unless marked worker; warm-up included):")
    timings.report()
    print("  the longest stalls and what ran during them (ms of overlap):")
    timings.worst_stalls(timings.stalls)


def phase_memory(minutes: float, speedup: float, tmp: Path) -> None:
    stream = tmp / "stream.bin"
    subprocess.run([sys.executable, "-m", "tuktuk_tui", "simulate", "--seed", "6", "--duration",
                    str(minutes * 60), "--out", str(stream)], check=True,
                   stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    size = stream.stat().st_size
    rate = 250 * 24 * speedup
    writer = subprocess.Popen([sys.executable, "-c", _WRITER, str(stream), str(rate)],
                              stdout=subprocess.PIPE, text=True)
    try:
        port = writer.stdout.readline().strip()
        rss: list[tuple[float, float]] = []
        seconds = size / rate
        r = asyncio.run(_run_app(port, seconds, tmp / "mem", probe=None, rss=rss))
    finally:
        writer.kill()
        writer.wait(5)
    t = np.array([a for a, _ in rss])
    m = np.array([b for _, b in rss])
    first = m[t >= min(10.0, t[-1] / 4)][0]
    slope = np.polyfit(t[len(t) // 4:], m[len(m) // 4:], 1)[0] * 60 if len(t) > 8 else float("nan")
    print(f"phase 2: {minutes:.0f} min of stream ({size / 1e6:.1f} MB) replayed at {speedup:.0f}x "
          f"in {r['wall_s']:.0f} s, recording")
    print(f"  frames received         {r['frames']} ({r['frames_per_s']:.0f}/s)")
    print(f"  RSS                     {first:.1f} MB after warm-up -> {m[-1]:.1f} MB at the end "
          f"(drift {slope:+.2f} MB per wall minute over the last 3/4)")
    print(f"  app CPU at {speedup:.0f}x        {r['cpu_pct']:.1f} % of one core; stalls max "
          f"{r['stall_max_ms']:.1f} ms, p99 {r['stall_p99_ms']:.1f} ms")


def phase_peaks(seconds: float = 60.0) -> None:
    """Spread of the live peak readout on the virtual tuk-tuk over ``seconds`` once the
    average is full: the firmware's bytes through the real decoder, ring and feed (no real
    time), beside the former readout (highest bin of a 20 s Welch) on the same samples."""
    from analysis.spectral_peaks import natural_frequency_peaks
    from tuktuk_tui.device.decoder import FrameDecoder
    from tuktuk_tui.acquire.ring import RingBuffer
    from tuktuk_tui.fieldtest.live_feed import SPECTRUM_S, LiveFeed
    from tuktuk_tui.sim.virtual import FirmwareStream, VirtualTukTuk

    class Replay:
        def __init__(self, ring, stream) -> None:
            self.ring, self.stream, self.decoder = ring, stream, FrameDecoder()

        def advance(self, s: float) -> None:
            self.ring.append(self.decoder.feed(self.stream.next_bytes(int(s * 250))))

        def stats(self):
            from tuktuk_tui.acquire.events import AcquisitionStats, LinkState

            return AcquisitionStats(
                state=LinkState.STREAMING, port="virtual", format="tuktuk-binary",
                bytes_per_s=6000.0, frames_per_s=250.0, reconnects=0, losses=0, gaps=0,
                recording=False, latest_t=self.ring.latest_t(), decoder={},
                device={"rate_hz": 250})

    print(f"peaks: virtual tuk-tuk (field-soft, wheel hop 9.43 Hz undamped, zeta ~0.4), "
          f"{seconds:.0f} s after the {SPECTRUM_S:.0f} s average filled, one readout a second")
    for seed, speed in ((5, 30.0), (1, 40.0), (2, 20.0)):
        ring = RingBuffer(30.0, 2500.0)
        replay = Replay(ring, FirmwareStream(VirtualTukTuk(speed, seed=seed)))
        now = [0.0]
        feed = LiveFeed("virtual", ring=ring, acquisition=replay, clock=lambda: now[0])
        replay.advance(30.0)
        new, old, pm = [], [], []
        for second in range(int(SPECTRUM_S - 30 + seconds)):
            replay.advance(1.0)
            now[0] += 1.0
            view = feed.spectrum()
            if second < SPECTRUM_S - 30:
                continue
            block = ring.snapshot(20.0)
            sprung = natural_frequency_peaks(block.seat[:, 2], 250.0, resolution_hz=0.25)
            unsprung = natural_frequency_peaks(block.diff[:, 2], 250.0, resolution_hz=0.25)
            old.append((sprung.sprung.frequency_hz, unsprung.unsprung.frequency_hz))
            new.append((view.sprung_hz, view.unsprung_hz))
            pm.append((view.sprung_pm_hz or 0.0, view.unsprung_pm_hz or 0.0))
        o, n, e = np.array(old), np.array(new), np.array(pm)
        for k, name in ((1, "unsprung"), (0, "sprung  ")):
            print(f"  seed {seed} {speed:2.0f} km/h {name}: 20 s highest bin {o[:, k].min():5.2f}-"
                  f"{o[:, k].max():5.2f} Hz (sd {o[:, k].std():.2f})  ->  60 s centroid "
                  f"{n[:, k].min():5.2f}-{n[:, k].max():5.2f} Hz (sd {n[:, k].std():.2f}), "
                  f"shown ± median {np.median(e[:, k]):.2f} Hz")


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="15 s real time, 5 min replay")
    parser.add_argument("--speedup", type=float, default=30.0)
    parser.add_argument("--load", type=int, default=0, metavar="N",
                        help="phase 1 with N CPU-bound processes beside the app (a busy machine)")
    parser.add_argument("--only", choices=("realtime", "memory", "peaks"),
                        help="run one phase (e.g. realtime, to compare rendering changes)")
    parser.add_argument("--lossy", action="store_true",
                        help="phase 1 on a lossy link: " + " ".join(LOSSY))
    args = parser.parse_args()
    with tempfile.TemporaryDirectory() as tmp:
        if args.only in (None, "realtime"):
            phase_realtime(15.0 if args.quick else 60.0, Path(tmp), args.load, args.lossy)
        if args.only in (None, "memory"):
            phase_memory(5.0 if args.quick else 30.0, args.speedup, Path(tmp))
        if args.only in (None, "peaks"):
            phase_peaks(30.0 if args.quick else 60.0)
    return 0


if __name__ == "__main__":
    sys.exit(main())
