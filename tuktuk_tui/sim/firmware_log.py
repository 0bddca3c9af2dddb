"""The simavr harness's event log (``tuktuk_sim --log``), parsed.

One line per event (firmware/sim/tuktuk_sim.c): ``write ADDR REG VALUE CYCLE`` (a register
written), ``latch ADDR ROW CYCLE`` (a burst read latched the data registers with feed row
ROW), ``clock ADDR K SAMPLE_CYCLE`` (a sensor on its own clock: its sample number K and when
that sample was taken), ``fault ...``, ``profile NAME key value ...`` and a closing
``summary key value ...``. Cycles are of the 16 MHz ATmega328P.

Examples
--------
>>> log = parse_log("latch 0x68 0 1000\\nclock 0x68 3 900\\nsummary frames 1")
>>> log.latches[0x68].tolist(), log.clocks[0x68].tolist(), log.summary
([[0, 1000]], [[3, 900]], {'frames': 1.0})
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

__all__ = ["SimLog", "parse_log"]


@dataclass(frozen=True)
class SimLog:
    """The harness's event log, parsed (cycles at 16 MHz)."""

    writes: tuple[tuple[int, int, int, int], ...]  # (addr, reg, value, cycle)
    latches: dict[int, np.ndarray]                 # addr -> (n, 2) [row, cycle]
    faults: tuple[str, ...]
    profile: dict[str, dict[str, float]]
    summary: dict[str, float] = field(default_factory=dict)
    #: Sensors on their own clock: addr -> (n, 2) [sample number, cycle of that sample], one
    #: row per latch (sample number -1: none yet since the clock started).
    clocks: dict[int, np.ndarray] = field(default_factory=dict)


def parse_log(text: str) -> SimLog:
    """Parse the ``--log`` output of ``tuktuk_sim`` (see firmware/sim/tuktuk_sim.c)."""
    writes: list[tuple[int, int, int, int]] = []
    latches: dict[int, list[tuple[int, int]]] = {0x68: [], 0x69: []}
    clocks: dict[int, list[tuple[int, int]]] = {0x68: [], 0x69: []}
    faults: list[str] = []
    profile: dict[str, dict[str, float]] = {}
    summary: dict[str, float] = {}
    for line in text.splitlines():
        parts = line.split()
        if not parts:
            continue
        if parts[0] == "write":
            writes.append((int(parts[1], 16), int(parts[2], 16), int(parts[3], 16), int(parts[4])))
        elif parts[0] == "latch":
            latches[int(parts[1], 16)].append((int(parts[2]), int(parts[3])))
        elif parts[0] == "clock":
            clocks[int(parts[1], 16)].append((int(parts[2]), int(parts[3])))
        elif parts[0] == "fault":
            faults.append(" ".join(parts[1:]))
        elif parts[0] == "profile":
            profile[parts[1]] = {parts[i]: float(parts[i + 1]) for i in range(2, len(parts) - 1, 2)}
        elif parts[0] == "summary":
            summary = {parts[i]: float(parts[i + 1]) for i in range(1, len(parts) - 1, 2)}
    return SimLog(
        tuple(writes),
        {a: np.array(v, dtype=np.int64).reshape(-1, 2) for a, v in latches.items()},
        tuple(faults), profile, summary,
        {a: np.array(v, dtype=np.int64).reshape(-1, 2) for a, v in clocks.items()},
    )
