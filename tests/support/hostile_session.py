"""A recording whose segment names are hostile, and whose laps mark different segments.

Not a test module: the report tests import it. Lap 1 misses "left curve 2" and "straight 3"
(the segment grid must keep route order and mark those cells "no data"); the other names are
the markup, link, formula and mathtext attacks a shared report must show as plain text.
"""

from __future__ import annotations

import json
from pathlib import Path

from tests.support.synth_report import write_session

__all__ = ["HOSTILE_NAMES", "ROUTE", "write_hostile_session"]

ROUTE = ("straight 1", "left curve 2", "right curve 1", "straight 2", "straight 3")
HOSTILE_NAMES = (
    "<script>alert(1)</script>", "<img src=x onerror=alert(1)>",
    "<iframe src=javascript:alert(1)>", "![i](http://example.com/x.png)",
    "[link](javascript:alert(1))", "=cmd|'/c calc'!A1", "@SUM(A1)", "+SUM(1;2)",
    '=HYPERLINK("http://x";"y")', "-2+3", "\tTAB", "toll road $5 to $10", "$\\invalidcmd{$",
)


def write_hostile_session(folder: Path) -> Path:
    """Four laps (20 and 30 km/h, two runs): the route's segments, then the hostile names."""
    rec = write_session(Path(folder), lap_s=25.0, speeds=(20, 30), runs=(1, 2))
    manifest = json.loads((rec / "manifest.json").read_text(encoding="utf-8"))
    for k, lap in enumerate(manifest["laps"]):
        names = [n for n in ROUTE if k or n not in ("left curve 2", "straight 3")]
        names += HOSTILE_NAMES[k::4]  # each lap a different part: every name in one lap
        t0, t1 = lap["t_start"], lap["t_end"]
        lap["segments"] = [{"name": n, "t": t0 + i * (t1 - t0) / len(names)}
                           for i, n in enumerate(names)]
    (rec / "manifest.json").write_text(json.dumps(manifest, indent=1), encoding="utf-8")
    return rec
