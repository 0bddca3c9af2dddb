"""The field day in a real terminal: the app in tmux at 80×24 through the whole test plan on a
lossy, dropping link, driven by keys as a field team drives it.

``tuktuk simulate --plan --corrupt 1e-3 --link-loss 5@40/60 --link LINK`` streams the paper's
plan (20, 20, 30, 30, 40, 40 km/h laps of the 700 m loop) on a pty that goes away for 5 s every
minute; ``tuktuk --port LINK`` runs in tmux at 80×24. The script starts each lap (``l``) as the
virtual tuk-tuk enters the loop, marks every segment (``space``) as it enters it plus a human's
0.2-0.6 s reaction, ends the lap (``e``) when the loop is done, and reads the screen four times
a second. The first lap starts once the app records and shows its first spectrum (the
simulator's first loop has begun by then: segments passed before are not marked), the others
on the loop boundaries; after ``l`` the next key waits until the screen shows the lap.

Measured and printed:

- the share of screen reads, from 10 s after each lap's start to its end, that show a spectrum
  (its peak caption) rather than a waiting caption; target ≥ 90 %;
- for every mark pressed while the link was down (the simulator's link-loss windows), how far
  its time in the manifest lies from the moment it was pressed; target ≤ 0.3 s. Press times are
  mapped onto device time by the median offset of the marks made while the link was up (which
  also carries the key's way through tmux into the app, so both kinds are compared alike).

Run: ``.venv/bin/python bench/field_day.py`` (the whole plan: about 9.5 min; ``--laps 2`` for
the first two laps). Needs tmux.
"""

from __future__ import annotations

import argparse
import json
import os
import re
import shutil
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

REPO = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(REPO))

from tuktuk_tui.sim.course import campus_route  # noqa: E402
from tuktuk_tui.sim.demo import DEMO_PLAN  # noqa: E402

LOOP_M = 700.0
LOSS_S, LOSS_START_S, LOSS_PERIOD_S = 5.0, 40.0, 60.0
_SPECTRUM = re.compile(r"sprung \S+(?: Hz)?\s+unsprung \S+ Hz")


class Terminal:
    """``tuktuk`` in a private tmux server at 80×24: keys in, screen text out."""

    def __init__(self, name: str, command: str):
        self.tmux = ["tmux", "-L", name]
        self.name = name
        env = "TERM=xterm-256color COLUMNS=80 LINES=24"
        subprocess.run(self.tmux + ["new-session", "-d", "-s", name, "-x", "80", "-y", "24",
                                    f"env {env} {command}"], check=True)

    def screen(self) -> str:
        """The pane's text now."""
        out = subprocess.run(self.tmux + ["capture-pane", "-p", "-t", self.name],
                             capture_output=True, text=True)
        return out.stdout

    def keys(self, *keys: str) -> float:
        """Send keys; return the host time (monotonic) just before they were sent."""
        t = time.monotonic()
        subprocess.run(self.tmux + ["send-keys", "-t", self.name, *keys], check=True)
        return t

    def wait_for(self, predicate, timeout: float, what: str) -> str:
        """Poll the screen until ``predicate(text)``; raise with the screen on timeout."""
        deadline = time.monotonic() + timeout
        while True:
            text = self.screen()
            if predicate(text):
                return text
            if time.monotonic() > deadline:
                raise SystemExit(f"field_day: no {what} after {timeout:g} s; screen:\n{text}")
            time.sleep(0.1)

    def close(self) -> None:
        """Kill this script's tmux server (only it)."""
        subprocess.run(self.tmux + ["kill-server"], capture_output=True)


def link_down(stream_t: float) -> bool:
    """Whether the simulator's ``--link-loss 5@40/60`` window covers stream time ``stream_t``."""
    if stream_t < LOSS_START_S:
        return False
    return (stream_t - LOSS_START_S) % LOSS_PERIOD_S < LOSS_S


def schedule(laps: int, t_ready: float, rng: np.random.Generator) -> list[tuple[float, str, int]]:
    """(stream time, key, lap index) of every key of the plan's first ``laps`` laps.

    Lap k starts on the simulator's k-th loop boundary (the first as soon as the app streams,
    ``t_ready``); a segment is marked at its entry plus a 0.2-0.6 s reaction; a segment entered
    before the lap could start is marked right after ``l``.
    """
    route = campus_route(LOOP_M)
    events = []
    t_loop = 0.0
    for k, (speed, _run) in enumerate(DEMO_PLAN[:laps]):
        lap_s = LOOP_M / (speed / 3.6)
        start = max(t_loop, t_ready) if k == 0 else t_loop
        events.append((start, "l", k))
        for feature in route:
            t_in = t_loop + feature.start_m / (speed / 3.6)
            t_next = t_in + feature.length_m / (speed / 3.6)
            if t_next <= start:
                continue  # passed before the lap started: a team misses it
            t_key = max(t_in + (rng.uniform(0.2, 0.6) if feature.start_m else 0.0), start + 0.3)
            events.append((t_key, "Space", k))
        t_loop += lap_s
        events.append((t_loop, "e", k))
    return sorted(events)


def drive(term: Terminal, t0: float, events, read_s: float) -> tuple[list, list]:
    """Send the keys on time, reading the screen in between; (presses, screen reads)."""
    presses, reads = [], []
    for t_stream, key, lap in events:
        due = t0 + t_stream
        while True:
            now = time.monotonic()
            if now >= due:
                break
            text = term.screen()
            reads.append((time.monotonic() - t0, bool(_SPECTRUM.search(text)), text[-400:]))
            time.sleep(max(0.0, min(read_s, due - time.monotonic())))
        sent = term.keys(key)
        presses.append((sent - t0, key, lap))
        if key == "l":  # as a team does: the next key only once the lap shows as running
            term.wait_for(lambda s: "LAP " in s, 15, "lap start")
    return presses, reads


def spectrum_share(presses, reads) -> list[tuple[int, float, int]]:
    """Per lap: (lap index, share of reads showing a spectrum from 10 s in, reads counted)."""
    out = []
    starts = {lap: t for t, key, lap in presses if key == "l"}
    ends = {lap: t for t, key, lap in presses if key == "e"}
    for lap in sorted(starts):
        window = [shown for t, shown, _ in reads if starts[lap] + 10 <= t <= ends.get(lap, 1e9)]
        out.append((lap, float(np.mean(window)) if window else float("nan"), len(window)))
    return out


def mark_errors(presses, manifest: dict) -> dict:
    """Marks pressed during an outage against the manifest: offsets and errors, s."""
    marks = [m for lap in manifest["laps"] for m in lap["segments"]]
    pressed = [t for t, key, _ in presses if key == "Space"]
    if len(marks) != len(pressed):
        raise SystemExit(f"field_day: {len(pressed)} marks pressed, {len(marks)} in the "
                         "manifest")
    t_mark = np.array([m["t"] for m in marks])
    t_press = np.array(pressed)
    down = np.array([link_down(t) for t in t_press])
    offset = t_mark - t_press
    base = float(np.median(offset[~down]))
    err = np.abs(offset - base)
    flagged = np.array(["during a gap" in m.get("note", "") for m in marks])
    return {"marks": len(marks), "during_outage": int(down.sum()),
            "flagged_in_gap": int(flagged.sum()),
            "outage_err_s": err[down].round(3).tolist(),
            "outage_err_max_s": round(float(err[down].max()), 3) if down.any() else None,
            "up_err_p95_s": float(np.percentile(err[~down], 95)),
            "up_err_max_s": float(err[~down].max())}


def run(args: argparse.Namespace) -> dict:
    """The whole field day; returns the figures."""
    tuktuk = Path(sys.executable).with_name("tuktuk")
    work = Path(tempfile.mkdtemp(prefix="field-day-"))
    link = work / "ttyTUK"
    recordings = work / "recordings"
    sim = subprocess.Popen(
        [str(tuktuk), "simulate", "--plan", "--corrupt", "1e-3", "--link-loss",
         f"{LOSS_S:g}@{LOSS_START_S:g}/{LOSS_PERIOD_S:g}", "--seed", str(args.seed),
         "--link", str(link)], stdout=subprocess.PIPE, stderr=subprocess.DEVNULL, text=True)
    term = None
    try:
        first = sim.stdout.readline().strip()
        t0 = time.monotonic()  # the simulator's stream clock starts as it prints its port
        if first != str(link):
            raise SystemExit(f"field_day: the simulator printed {first!r}, not {link}")
        term = Terminal(f"field-day-{os.getpid()}",
                        f"{tuktuk} --recordings {recordings} --port {link}")
        term.wait_for(lambda s: "link streaming" in s, 60, "live screen streaming")
        if "● REC" not in term.screen():
            term.keys("r")
            term.wait_for(lambda s: "● REC" in s, 30, "recording to start")
        term.wait_for(lambda s: _SPECTRUM.search(s), 60, "first spectrum")
        t_ready = time.monotonic() - t0 + 0.5
        events = schedule(args.laps, t_ready, np.random.default_rng([args.seed, 2631]))
        presses, reads = drive(term, t0, events, args.read_s)
        term.wait_for(lambda s: "ended:" in s, 30, "end of the last lap")
        term.keys("C-q")
        deadline = time.monotonic() + 30
        while (subprocess.run(term.tmux + ["has-session", "-t", term.name],
                              capture_output=True).returncode == 0
               and time.monotonic() < deadline):
            time.sleep(0.2)
    finally:
        if term is not None:
            term.close()
        sim.terminate()
        sim.wait(10)
    (folder,) = [p for p in recordings.iterdir() if p.is_dir()]
    manifest = json.loads((folder / "manifest.json").read_text())
    figures = {"load_average": os.getloadavg(), "t_ready_s": round(t_ready, 2),
               "laps": [(DEMO_PLAN[lap][0], DEMO_PLAN[lap][1], round(share * 100, 1), n)
                        for lap, share, n in spectrum_share(presses, reads)],
               **mark_errors(presses, manifest), "recording": str(folder)}
    if not args.keep:
        shutil.rmtree(work, ignore_errors=True)
    return figures


def main(argv=None) -> int:
    """Run the field day and print its figures."""
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--laps", type=int, default=len(DEMO_PLAN),
                        help=f"laps of the plan to drive (1-{len(DEMO_PLAN)}; default all)")
    parser.add_argument("--seed", type=int, default=7)
    parser.add_argument("--read-s", type=float, default=0.25, help="screen read period, s")
    parser.add_argument("--keep", action="store_true", help="keep the recording folder")
    args = parser.parse_args(argv)
    if shutil.which("tmux") is None:
        print("field_day: tmux is not installed (apt-get install tmux)", file=sys.stderr)
        return 2
    if not 1 <= args.laps <= len(DEMO_PLAN):
        print(f"field_day: --laps {args.laps}: give 1-{len(DEMO_PLAN)}", file=sys.stderr)
        return 2
    before = os.getloadavg()
    f = run(args)
    print(f"load average before {before[0]:.1f}, after {f['load_average'][0]:.1f} "
          f"(1 min); app streaming {f['t_ready_s']} s after the simulator started")
    print("spectrum shown from 10 s into each lap (target >= 90 %):")
    for speed, run_no, share, n in f["laps"]:
        print(f"  {speed:.0f} km/h run {run_no}: {share:5.1f} % of {n} screen reads")
    print(f"marks: {f['marks']}, pressed during an outage: {f['during_outage']} "
          f"(flagged 'marked during a gap' in the manifest: {f['flagged_in_gap']})")
    print(f"  outage marks, |manifest - pressed| (target <= 0.3 s): {f['outage_err_s']}"
          f"  max {f['outage_err_max_s']}")
    print(f"  marks with the link up: p95 {f['up_err_p95_s']:.3f} s, max "
          f"{f['up_err_max_s']:.3f} s")
    if args.keep:
        print(f"recording: {f['recording']}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
