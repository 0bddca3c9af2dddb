"""The bundle: reproducible byte for byte, self-contained HTML, clean PNG, JSON and CSV."""

from __future__ import annotations

import base64
import csv
import io
import json
import os
import re
import struct
import subprocess
import sys
from pathlib import Path

import pytest

from tests.support.synth_report import write_session

from tuktuk_tui.errors import InputError  # noqa: E402
from tuktuk_tui.bundle.tables import report_tables  # noqa: E402
from tuktuk_tui.bundle.writer import make_report, write_bundle  # noqa: E402

REPO = Path(__file__).resolve().parents[2]


@pytest.fixture(scope="module")
def session(tmp_path_factory):
    return write_session(tmp_path_factory.mktemp("rec") / "2026-01-05_tuk-tuk_synth",
                         lap_s=25.0, speeds=(20, 30), runs=(1, 2))


@pytest.fixture(scope="module")
def report(session):
    return make_report(session, generated_at="2026-01-05T12:00:00Z")


@pytest.fixture(scope="module")
def bundle(report, tmp_path_factory):
    out = tmp_path_factory.mktemp("bundle")
    write_bundle(report, out, ("md", "html", "json"))
    return out


def _cli(args, env_extra=None):
    env = dict(os.environ)
    env.pop("SOURCE_DATE_EPOCH", None)
    env.update(env_extra or {})
    return subprocess.run([sys.executable, "-m", "tuktuk_tui", "report", *args], cwd=REPO,
                          capture_output=True, text=True, env=env, timeout=300)


def _files(root: Path) -> dict[str, bytes]:
    return {str(p.relative_to(root)): p.read_bytes() for p in sorted(root.rglob("*")) if p.is_file()}


def test_two_runs_give_the_same_bundle_but_one_timestamp(session, tmp_path):
    # Two separate processes, like two users on two days (the clock is 1 s apart at least).
    a, b = tmp_path / "a", tmp_path / "b"
    r1 = _cli([str(session), "--out", str(a)])
    assert r1.returncode == 0, r1.stderr
    r2 = _cli([str(session), "--out", str(b)], {"SOURCE_DATE_EPOCH": "86400"})
    assert r2.returncode == 0, r2.stderr
    fa, fb = _files(a), _files(b)
    assert sorted(fa) == sorted(fb)
    assert {"report.md", "report.html", "report.json", "figures/comfort.png",
            "figures/psd.png", "figures/transmissibility.png", "figures/modal.png",
            "figures/tuning.png", "figures/segments.png", "tables/comfort.csv"} <= set(fa)
    differing = [name for name in fa if fa[name] != fb[name]]
    assert differing == ["report.json"]
    ja, jb = json.loads(fa["report.json"]), json.loads(fb["report.json"])
    assert jb["report"]["provenance"]["generated_at"] == "1970-01-02T00:00:00Z"
    assert ja["report"]["provenance"]["generated_at"] != "1970-01-02T00:00:00Z"
    # Apart from that one field, the JSON text is identical line for line.
    lines_a = fa["report.json"].decode().splitlines()
    lines_b = fb["report.json"].decode().splitlines()
    diff = [(x, y) for x, y in zip(lines_a, lines_b) if x != y]
    assert len(lines_a) == len(lines_b) and len(diff) == 1 and '"generated_at"' in diff[0][0]


def test_source_date_epoch_makes_the_bundle_fully_identical(report, session, tmp_path):
    os.environ["SOURCE_DATE_EPOCH"] = "1767614400"
    try:
        r1 = make_report(session)
        r2 = make_report(session)
    finally:
        del os.environ["SOURCE_DATE_EPOCH"]
    write_bundle(r1, tmp_path / "a")
    write_bundle(r2, tmp_path / "b")
    assert _files(tmp_path / "a") == _files(tmp_path / "b")
    assert r1.provenance.generated_at == "2026-01-05T12:00:00Z"


def _png_chunks(data: bytes) -> list[bytes]:
    assert data[:8] == b"\x89PNG\r\n\x1a\n"
    pos, kinds = 8, []
    while pos < len(data):
        (length,) = struct.unpack(">I", data[pos:pos + 4])
        kinds.append(data[pos + 4:pos + 8])
        if data[pos + 4:pos + 8] in (b"tEXt", b"iTXt"):
            kinds.append(data[pos + 8:pos + 8 + length].split(b"\0")[0])
        pos += 12 + length
    return kinds


def test_png_figures_carry_no_software_or_time_metadata(bundle):
    pngs = sorted((bundle / "figures").glob("*.png"))
    assert [p.stem for p in pngs] == ["comfort", "modal", "psd", "segments", "transmissibility",
                                      "tuning"]
    for png in pngs:
        chunks = _png_chunks(png.read_bytes())
        assert b"IHDR" in chunks and b"IEND" in chunks
        assert b"tIME" not in chunks and b"Software" not in chunks
        data = png.read_bytes()
        width, height = struct.unpack(">II", data[16:24])
        # Print size: 8.5 cm wide at 300 dpi (the segment grid up to two columns, 17.8 cm).
        assert 1000 <= width <= 2103 and 600 <= height <= 2400, (png.name, width, height)
        at = data.index(b"pHYs")
        assert struct.unpack(">IIB", data[at + 4:at + 13]) == (11811, 11811, 1)  # 300 dpi
        svg = png.with_suffix(".svg").read_text(encoding="utf-8")
        assert svg.startswith("<?xml") and "<dc:date>" not in svg


def test_html_is_one_self_contained_file(bundle):
    text = (bundle / "report.html").read_text(encoding="utf-8")
    assert "<script" not in text and "<link" not in text
    assert not re.search(r"""(src|href)=["'](?!data:|#)""", text)
    images = re.findall(r'src="data:image/png;base64,([A-Za-z0-9+/=]+)"', text)
    assert len(images) == 6
    figures = {p.read_bytes() for p in (bundle / "figures").glob("*.png")}
    assert {base64.b64decode(i) for i in images} == figures
    for table in ("comfort", "agreement", "exposure", "spectra", "modal", "tuning",
                  "data_quality", "validity", "traceability", "provenance"):
        assert f'<table id="{table}">' in text


def test_markdown_names_every_figure_and_table(bundle):
    md = (bundle / "report.md").read_text(encoding="utf-8")
    for name in re.findall(r"\(figures/([a-z_]+)\.png\)", md):
        assert (bundle / "figures" / f"{name}.png").is_file()
    assert len(re.findall(r"!\[", md)) == 6
    for table in ("comfort", "exposure", "modal", "tuning", "data_quality"):
        assert f"`tables/{table}.csv`" in md
    assert "## Modal check" in md and "**Verdict:**" in md


def test_json_is_strict_and_holds_everything(bundle, report):
    def no_nan(token):
        raise AssertionError(f"non-standard JSON constant {token}")

    doc = json.loads((bundle / "report.json").read_text(encoding="utf-8"), parse_constant=no_nan)
    r = doc["report"]
    assert doc["schema"] == "tuktuk-report/1"
    assert len(r["comfort"]["rows"]) == len(report.comfort.rows)
    first = r["comfort"]["rows"][1]["axes"][2]
    assert first["a_w"]["value"] == report.comfort.rows[1].axes[2].a_w.value
    assert first["a_w"]["trace"]["clause"].startswith("ISO 2631-1")
    assert len(r["spectra"]["speeds"][0]["psd_seat_z"]) == len(report.spectra.speeds[0].psd_seat_z)
    assert r["provenance"]["recording_sha256"] == report.provenance.recording_sha256
    # An invalid number is null, with its note.
    invalid = [c for c in r["tuning"]["original"] if c["value"] is None]
    assert all(c["valid"] is False for c in invalid)


def test_csv_tables_hold_full_precision(bundle, report):
    tables = {t.name: t for t in report_tables(report)}
    for name, table in tables.items():
        rows = list(csv.reader(io.StringIO((bundle / "tables" / f"{name}.csv").read_text("utf-8"))))
        assert tuple(rows[0]) == table.headers
        assert len(rows) - 1 == len(table.rows)
    rows = list(csv.DictReader(io.StringIO((bundle / "tables" / "comfort.csv").read_text("utf-8"))))
    assert float(rows[1]["a_wz"]) == report.comfort.rows[1].axis("z").a_w.value


def test_provenance_hashes_the_recordings_files(report, session):
    import hashlib

    files = {f.name: f for f in report.provenance.files}
    assert set(files) == {"manifest.json", "samples.csv"}
    assert files["samples.csv"].sha256 == hashlib.sha256((session / "samples.csv").read_bytes()).hexdigest()
    settings = dict(report.provenance.settings)
    assert settings["agreement_threshold"] == "0.1"
    assert dict(report.provenance.clauses)["vdv"].startswith("ISO 2631-1:1997 6.3.2")


def test_a_report_written_inside_the_recording_does_not_change_its_hash(session, report, tmp_path):
    write_bundle(report, session / "report", ("json",))
    again = make_report(session, generated_at="x")
    assert again.provenance.recording_sha256 == report.provenance.recording_sha256


def test_write_bundle_rejects_an_unknown_format(report, tmp_path):
    with pytest.raises(InputError, match="unknown report format pdf"):
        write_bundle(report, tmp_path, ("md", "pdf"))
