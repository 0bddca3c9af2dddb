"""The Markdown and HTML report show how the spectra were estimated, per gap-free stretch.

report.json carries the spectra's method (each speed's trace clause) and, in each peak's note,
the Welch segments: how many, their length in samples and seconds, the resolution, the segments
of each gap-free stretch of each lap, and the stretches left out as shorter than one segment.
The bundle's spectra caption and the notes under the table must show the same, in both
documents. The recording is a real session folder (manifest.json + samples.csv) with 100 frames
lost inside lap 2 and a 6 s lap 4; the expected counts are worked out from its samples here.
"""

from __future__ import annotations

import html
import json
import re
from pathlib import Path

import numpy as np
import pytest

from tests.support.synth_report import synth_arrays

from analysis.report import Lap  # noqa: E402
from tuktuk_tui.bundle.tables import spectra_notes  # noqa: E402
from tuktuk_tui.bundle.writer import make_report, write_bundle  # noqa: E402

FS = 250.0
METHOD = "segments lie inside one gap-free stretch"


def _count(n: int, nper: int) -> int:
    """Welch segments of nper (50 % overlap) inside n samples."""
    return 0 if n < nper else 1 + (n - nper) // (nper - nper // 2)


def _write_session(folder: Path):
    """20 and 30 km/h, two 45 s runs each; frames lost in lap 2, lap 4 cut to 6 s.

    45 s laps hold 8 PSD segments of 10 s each, so no speed needs shorter segments.
    """
    t, seat, diff, seq, laps = synth_arrays(lap_s=45.0, speeds=(20, 30), runs=(1, 2))
    i_end = int(np.searchsorted(t, laps[1].t_end))
    keep = np.ones(t.size, bool)
    keep[i_end - 850:i_end - 750] = False  # 100 frames (0.4 s) lost 3 s before lap 2 ends
    lap4 = laps[3]
    laps = (*laps[:3], Lap(lap4.id, lap4.speed_kmh, lap4.run, lap4.distance_m, lap4.t_start,
                           lap4.t_start + 6.0, lap4.segments[:1]))
    t, seat, diff, seq = t[keep], seat[keep], diff[keep], seq[keep]
    folder.mkdir(parents=True)
    manifest = {
        "format": "tuktuk-session", "version": 1, "name": folder.name, "vehicle": "tuk-tuk",
        "created": "2026-01-05T10:00:00Z", "status": "closed",
        "device": {"rate_hz": FS, "range_g": 4, "range_diff_g": 16},  # the wheel reaches 6.4 g
        "laps": [{"id": lap.id, "speed_kmh": lap.speed_kmh, "run": lap.run,
                  "distance_m": lap.distance_m, "t_start": lap.t_start, "t_end": lap.t_end,
                  "segments": [{"name": s.name, "t": s.t_start} for s in lap.segments]}
                 for lap in laps],
        "gaps": [], "notes": "synthetic, 100 frames lost in lap 2",
        "files": {"samples": "samples.csv"},
    }
    (folder / "manifest.json").write_text(json.dumps(manifest, indent=1), encoding="utf-8")
    table = np.column_stack([seq, t, seat, diff, np.full(t.size, 3)])
    np.savetxt(folder / "samples.csv", table, delimiter=",",
               fmt="%d,%.6f,%.5f,%.5f,%.5f,%.5f,%.5f,%.5f,%d",
               header="seq,t_s,seat_x,seat_y,seat_z,diff_x,diff_y,diff_z,flags", comments="")
    # Rows of each lap's gap-free stretches, from the samples as written (t_start <= t < t_end).
    t_w = np.round(t, 6)
    cut = int(np.flatnonzero(np.diff(seq) > 1)[0]) + 1
    pieces = {}
    for lap in laps:
        a, b = (int(np.searchsorted(t_w, v, side="left")) for v in (lap.t_start, lap.t_end))
        pieces[lap.id] = [(a, cut), (cut, b)] if a < cut < b else [(a, b)]
    return folder, t_w, pieces


@pytest.fixture(scope="module")
def bundle(tmp_path_factory):
    root = tmp_path_factory.mktemp("rec")
    folder, t, pieces = _write_session(root / "2026-01-05_tuk-tuk_gap")
    report = make_report(folder, generated_at="2026-01-05T12:00:00Z")
    out = root / "bundle"
    write_bundle(report, out, ("md", "html", "json"))
    return report, out, t, pieces


def _expected_psd(t, pieces, laps, nper):
    """'N Welch segments of nper samples (... s, resolution ... Hz) within k gap-free ...'."""
    used, skipped, total = [], [], 0
    for lap in laps:
        runs = pieces[lap]
        for a, b in runs:
            label = f"lap {lap}" if len(runs) == 1 else f"lap {lap} {t[a]:.1f}–{t[b - 1]:.1f} s"
            k = _count(b - a, nper)
            total += k
            (used if k else skipped).append((label, k, b - a))
    head = (f"{total} Welch segments of {nper} samples ({nper / FS:.3g} s, resolution "
            f"{FS / nper:.3g} Hz) within {len(used)} gap-free stretch"
            f"{'es' if len(used) != 1 else ''} ("
            + ", ".join(f"{label}: {k}" for label, k, _ in used) + ")")
    if skipped:
        head += (f"; {len(skipped)} shorter than a segment left out ("
                 + ", ".join(f"{label}, {n} samples" for label, _, n in skipped) + ")")
    return head


def _spectra_section_md(md: str) -> str:
    return md.split("## Spectra", 1)[1].split("\n## ", 1)[0]


def _spectra_section_html(doc: str) -> str:
    part = doc.split("<h2>Spectra</h2>", 1)[1].split("<h2>", 1)[0]
    return html.unescape(part)


def test_markdown_and_html_show_the_method_and_segments_per_stretch(bundle):
    report, out, t, pieces = bundle
    md = _spectra_section_md((out / "report.md").read_text("utf-8"))
    doc = _spectra_section_html((out / "report.html").read_text("utf-8"))
    caption_md = re.search(r"^\*(Spectral peaks per speed.*)\* \(`tables/spectra\.csv`\)$", md,
                           re.M)
    caption_html = re.search(r'<p class="caption" id="cap-spectra">(Spectral peaks per speed.*?)'
                             r" \(<code>tables/spectra\.csv</code>\)</p>", doc)
    assert caption_md and caption_html
    # Markdown escapes punctuation with a backslash, HTML as entities: compare the text.
    md_text = re.sub(r"\\(.)", r"\1", caption_md.group(1))
    for caption in (md_text, html.unescape(caption_html.group(1))):
        assert "Method: Welch, Hann, 50 % overlap" in caption
        assert METHOD in caption and "never cross a lap junction or a gap" in caption
        # The caption is the report's own method text (report.json), not a paraphrase.
        assert report.spectra.speeds[0].trace.clause in caption
    # Per speed: PSD 2500-sample segments (10 s, 0.1 Hz), H1 1000 (4 s, 0.25 Hz), counted
    # from the samples written: 20 km/h lap 1 8, lap 2 before the gap 7, its 750-sample tail
    # left out; 30 km/h lap 3 8, the 6 s lap 4 (1500 samples) left out of the PSD only.
    want = {20: (1, 2), 30: (3, 4)}
    for speed, laps in want.items():
        psd = _expected_psd(t, pieces, laps, 2500)
        h1 = _expected_psd(t, pieces, laps, 1000)
        lines_md = [ln for ln in md.splitlines() if ln.startswith(f"- {speed} km/h (laps ")]
        lines_html = re.findall(rf"<li>({speed} km/h \(laps .*?)</li>", doc)
        assert len(lines_md) == 1 and len(lines_html) == 1, (lines_md, lines_html)
        for line in (lines_md[0][2:], lines_html[0]):
            assert line.startswith(f"{speed} km/h (laps {laps[0]}, {laps[1]}): ")
            assert psd in line, (psd, line)
            assert "transmissibility at the sprung peak: coherence " in line and h1 in line
    line20 = next(ln for ln in spectra_notes(report) if ln.startswith("20 km/h"))
    assert "15 Welch segments of 2500 samples (10 s, resolution 0.1 Hz)" in line20
    assert "lap 1: 8, lap 2 " in line20 and ", 750 samples)" in line20
    line30 = next(ln for ln in spectra_notes(report) if ln.startswith("30 km/h"))
    assert "(lap 3: 8); 1 shorter than a segment left out (lap 4, 1500 samples)" in line30
    assert "23 Welch segments of 1000 samples (4 s, resolution 0.25 Hz)" in line30  # 21 + 2
    # The notes repeat report.json's own notes: the document and the JSON say the same.
    js = json.loads((out / "report.json").read_text("utf-8"))["report"]["spectra"]["speeds"]
    for s in js:
        line = next(ln for ln in spectra_notes(report) if ln.startswith(f"{s['speed_kmh']:g} km/h"))
        assert s["transmissibility_at_sprung"]["note"] in line
        assert s["sprung_peak_hz"]["note"].split("; ", 1)[1] in line


def test_a_recording_without_laps_names_the_recording(tmp_path):
    folder, _, _ = _write_session(tmp_path / "2026-01-05_tuk-tuk_nolaps")
    manifest = json.loads((folder / "manifest.json").read_text("utf-8"))
    manifest["laps"] = []
    (folder / "manifest.json").write_text(json.dumps(manifest), encoding="utf-8")
    report = make_report(folder, generated_at="2026-01-05T12:00:00Z")
    (line,) = spectra_notes(report)
    # The whole recording, cut at the gap into two gap-free stretches, none left out.
    assert line.startswith("the recording: ")
    assert "within 2 gap-free stretches (the recording " in line and "left out" not in line
