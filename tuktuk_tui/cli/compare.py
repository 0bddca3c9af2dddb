"""Compare suspension setups: is B better than A, by how much, and are we sure?

REC_A is the reference; every further recording is compared with it. Each is a session folder
of one setup driven through a test plan (speeds × runs over a route of named segments). Per
speed and overall: the seat's a_v, a_w per axis, VDV, MTVV and crest factor (ISO 2631-1
clauses 6.1-6.5), the body and wheel peaks, each as B − A with a 95 % interval from a
hierarchical bootstrap over runs and segments (method and n printed) and a verdict: better /
worse / not distinguishable (peaks: higher / lower), or "too few runs" with the runs needed at
the observed spread. The identified k_s, C_s, k_t are compared with their fit uncertainty.
The test itself is checked: other speeds, other segment names, other sensor rate or range, and
a different road (the differential's 1.5-4 Hz input). --segments adds a_v per speed × segment.
--predicted takes the JSON of `tuktuk tune --json` for A and sets the change it predicted for
--design (default "ζ = 0.3") beside the change measured.

examples:
  tuktuk compare recordings/stock recordings/soft-dampers
  tuktuk compare A B C --json
  tuktuk tune field --recording A --json > tune.json; tuktuk compare A B --predicted tune.json
"""

from __future__ import annotations

import argparse
import json
import math
import re
import sys

__all__ = ["add_arguments", "run", "compare_paths", "printable"]

_CONTROL = re.compile(r"[\x00-\x1f\x7f-\x9f]")


def printable(text) -> str:
    """Text from a manifest with control characters removed (it goes to a terminal)."""
    return _CONTROL.sub("", str(text))


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """Options of ``tuktuk compare``."""
    parser.add_argument("recordings", nargs="+", metavar="REC",
                        help="session folders: the reference first, then the setups to compare")
    parser.add_argument("--boot", type=int, default=2000, metavar="N",
                        help="bootstrap resamples (default 2000)")
    parser.add_argument("--seed", type=int, default=0, help="seed of the resampling (default 0)")
    parser.add_argument("--segments", action="store_true",
                        help="also a_v per speed × segment (Welch t interval over runs)")
    parser.add_argument("--predicted", metavar="TUNE_JSON", default=None,
                        help="JSON of `tuktuk tune --json` for the reference recording")
    parser.add_argument("--design", default="ζ = 0.3",
                        help="the tuning report's candidate the others follow (default ζ = 0.3)")
    parser.add_argument("--json", action="store_true", help="print JSON with every number")


def _check_args(args) -> None:
    from tuktuk_tui.errors import InputError

    if len(args.recordings) < 2:
        raise InputError("give at least two recordings: the reference and one to compare")
    if args.boot < 100:
        raise InputError(f"--boot {args.boot}: use at least 100 resamples (2000 recommended)")
    if len(set(args.recordings)) != len(args.recordings):
        raise InputError("the same recording is given twice; give different recordings")


def _tuning(path: str | None, design: str):
    """The original and design rows of a tuning report JSON (or None without --predicted)."""
    from tuktuk_tui.errors import InputError

    if path is None:
        return None
    try:
        data = json.loads(open(path, encoding="utf-8").read())
    except OSError as exc:
        raise InputError(f"--predicted {path}: cannot read it ({exc.strerror})") from exc
    except ValueError as exc:
        raise InputError(f"--predicted {path}: not JSON ({exc}); give the output of "
                         "`tuktuk tune --json`") from exc
    try:
        cands = data["tables"][0]["candidates"]
    except (KeyError, IndexError, TypeError):
        raise InputError(f"--predicted {path}: no candidate table; give the output of "
                         "`tuktuk tune --json`") from None
    by_name = {c.get("name"): c for c in cands if isinstance(c, dict)}
    if "original" not in by_name or design not in by_name:
        raise InputError(f"--design {design!r} is not in {path}; candidates: "
                         + ", ".join(map(str, by_name)))

    def row(c):
        """weighted_rms and the parameters of one candidate."""
        out = {"weighted_rms": float(c["weighted_rms"])}
        out.update({k: float(v) for k, v in (c.get("params") or {}).items()
                    if k in ("k_s", "C_s", "k_t")})
        return out

    return row(by_name["original"]), row(by_name[design])


def compare_paths(paths, *, n_boot: int = 2000, seed: int = 0, segments: bool = False,
                  predicted: str | None = None, design: str = "ζ = 0.3") -> dict:
    """Compare every recording with the first; return a JSON-ready dict of every number."""
    from analysis.compare import compare_setups, segment_differences
    from analysis.compare_checks import (check_conditions, parameter_differences,
                                         predicted_vs_measured)
    from tuktuk_tui.cli.analyze import to_jsonable
    from tuktuk_tui.recording.lap_metrics import (identified_parameters, lap_metrics,
                                                  setup_table, field_conditions)

    tuning = _tuning(predicted, design)
    metrics = [lap_metrics(p) for p in paths]
    tables = [setup_table(m) for m in metrics]
    ref = metrics[0]
    out = {"tool": "tuktuk compare", "reference": _describe(ref), "comparisons": []}
    for m, table in zip(metrics[1:], tables[1:]):
        c = compare_setups(tables[0], table, n_boot=n_boot, seed=seed)
        params = parameter_differences(identified_parameters(ref), identified_parameters(m))
        entry = {
            "recording": _describe(m), "method": c.method, "n_boot": c.n_boot,
            "confidence": c.confidence, "speeds_kmh": list(c.speeds_kmh), "notes": list(c.notes),
            "differences": [dict(to_jsonable(d), text=d.text) for d in c.differences],
            "parameters": to_jsonable(params),
            "checks": to_jsonable(check_conditions(field_conditions(ref), field_conditions(m))),
            "peak_warnings": _edge_warnings(ref) + _edge_warnings(m),
        }
        if segments:
            entry["segments"] = [dict(to_jsonable(d), text=d.text)
                                 for d in segment_differences(tables[0], table)]
        if tuning is not None:
            entry["predicted"] = to_jsonable(predicted_vs_measured(
                design, tuning[0], tuning[1], c.difference("a_w_z", None), params))
        out["comparisons"].append(entry)
    return out


def _describe(m) -> dict:
    s = m.session
    laps = [r for r in m.laps if r["error"] is None]
    plan = {}
    for r in laps:
        plan[r["speed_kmh"]] = plan.get(r["speed_kmh"], 0) + 1
    return {"path": s["path"], "setup": s["setup"], "vehicle": s["vehicle"], "date": s["date"],
            "laps": len(laps), "runs_per_speed": {f"{k:g}": v for k, v in sorted(plan.items())},
            "laps_not_evaluated": [{"lap": r["lap"], "error": r["error"]}
                                   for r in m.laps if r["error"] is not None],
            "identification": {k: (None if isinstance(v, float) and not math.isfinite(v) else v)
                               for k, v in m.identification.items()},
            "warnings": list(s["warnings"])}


def _edge_warnings(m) -> list[str]:
    out = []
    for r in m.laps:
        for key in ("body", "wheel"):
            if r.get(f"{key}_at_band_edge"):
                out.append(f"{m.session['setup']} lap {r['lap']}: the {key} peak lies at its "
                           "band's edge (a slope, not a resonance): its difference may be wrong")
    return out


def _fmt(v, digits=4) -> str:
    if v is None or (isinstance(v, float) and not math.isfinite(v)):
        return "-"
    return f"{v:+.{digits}g}"


def _table(res: dict) -> str:
    ref = res["reference"]
    lines = [f"tuktuk compare: reference {printable(ref['setup'])} ({printable(ref['path'])})"]
    for c in res["comparisons"]:
        rec = c["recording"]
        a, b = printable(ref["setup"]), printable(rec["setup"])
        lines += ["", f"{b} − {a} ({printable(rec['path'])})",
                  f"  runs per speed: {a} {ref['runs_per_speed']}, {b} {rec['runs_per_speed']}",
                  f"  method: {c['method']}"] + [f"  note: {n}" for n in c["notes"]]
        for w in ref["warnings"] + rec["warnings"] + c["peak_warnings"]:
            lines.append(f"  WARNING: {printable(w)}")
        if c["checks"]:
            lines.append("  the test differs:")
            lines += [f"    {printable(k['text'])}" for k in c["checks"]]
        else:
            lines.append("  test checks: same speeds, segments, sensor rate and range, road input")
        lines.append(f"  {'metric':<15}{'km/h':>8}{'A':>10}{'B':>10}{'B−A':>11}"
                     f"{'95 % interval':>24}  verdict")
        for d in c["differences"]:
            speed = "all" if d["speed_kmh"] is None else f"{d['speed_kmh']:g}"
            interval = f"[{_fmt(d['low'])}, {_fmt(d['high'])}]"
            verdict = d["verdict"]
            if d["runs_needed"] is not None:
                verdict += f" (~{d['runs_needed']} runs needed)"
            lines.append(f"  {d['metric']:<15}{speed:>8}{_fmt(d['a']).lstrip('+'):>10}"
                         f"{_fmt(d['b']).lstrip('+'):>10}{_fmt(d['difference']):>11}"
                         f"{interval:>24}  {verdict}")
        lines.append("  identified suspension (m_s assumed; ± standard uncertainty):")
        for p in c["parameters"]:
            if p["difference"] is None:
                lines.append(f"    {p['name']}: not identified in both")
                continue
            lines.append(f"    {p['name']}: {p['a']:.4g} ± {p['a_std']:.2g} → {p['b']:.4g} ± "
                         f"{p['b_std']:.2g} {p['unit']}; B−A {_fmt(p['difference'])} "
                         f"[{_fmt(p['low'])}, {_fmt(p['high'])}], {p['verdict']}")
        if c.get("segments"):
            lines.append("  a_v per speed × segment (Welch t interval over runs):")
        for s in c.get("segments", []):
            lines.append(f"    {printable(s['text'])}")
        for p in c.get("predicted", []):
            lines.append(f"  predicted vs measured: {printable(p['text'])}")
    return "\n".join(lines)


def run(args) -> int:
    """Run ``tuktuk compare``."""
    _check_args(args)
    res = compare_paths(args.recordings, n_boot=args.boot, seed=args.seed,
                        segments=args.segments, predicted=args.predicted, design=args.design)
    if args.json:
        json.dump(res, sys.stdout, indent=1, ensure_ascii=False, allow_nan=False)
        sys.stdout.write("\n")
    else:
        print(_table(res))
    return 0
