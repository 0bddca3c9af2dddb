"""The bundle is whole or absent: a full disk leaves the previous bundle as it was, the
output is never written through a link, and a recording's links out of it are refused.

The full disk is a real one: a 3 MB ext4 image mounted on a loop device (needs root; skipped
only where it cannot be mounted and CI is unset).
"""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import pytest

from tests.support.synth_report import write_session

REPO = Path(__file__).resolve().parents[2]


def _cli(*args):
    env = dict(os.environ)
    env.pop("TUKTUK_DEBUG", None)
    env["SOURCE_DATE_EPOCH"] = "1767614400"
    return subprocess.run([sys.executable, "-m", "tuktuk_tui", "report", *args], cwd=REPO,
                          capture_output=True, text=True, env=env, timeout=600)


def _files(root: Path) -> dict[str, bytes]:
    return {str(p.relative_to(root)): p.read_bytes() for p in sorted(root.rglob("*")) if p.is_file()}


@pytest.fixture(scope="module")
def recording(tmp_path_factory):
    return write_session(tmp_path_factory.mktemp("rec") / "2026-01-05_tuk-tuk_synth",
                         lap_s=25.0, speeds=(20, 30), runs=(1, 2))


@pytest.fixture
def small_disk(tmp_path):
    """A mounted 3 MB ext4 filesystem; unmounted afterwards."""
    image, mount = tmp_path / "disk.img", tmp_path / "disk"
    mount.mkdir()
    made = subprocess.run(f"truncate -s 3M {image} && mkfs.ext4 -q {image} && "
                          f"mount -o loop {image} {mount}", shell=True, capture_output=True,
                          text=True)
    if made.returncode != 0:
        if os.environ.get("CI"):
            pytest.fail(f"cannot mount a small filesystem in CI: {made.stderr.strip()}")
        pytest.skip(f"cannot mount a loop filesystem here: {made.stderr.strip()}")
    try:
        yield mount
    finally:
        subprocess.run(["umount", str(mount)], check=True)


def test_a_full_disk_leaves_the_previous_bundle_intact(recording, small_disk):
    out = small_disk / "report"
    first = _cli(str(recording), "--out", str(out), "--format", "json")
    assert first.returncode == 0, first.stderr
    before = _files(out)
    assert "report.json" in before
    # The full bundle (figures at 300 dpi, HTML with them embedded) does not fit.
    res = _cli(str(recording), "--out", str(out), "--format", "md,html,json")
    assert res.returncode == 1, res.stderr
    lines = res.stderr.strip().splitlines()
    assert len(lines) == 1 and "disk full" in lines[0], res.stderr
    assert "internal error" not in res.stderr and "Traceback" not in res.stderr
    assert "previous bundle is intact" in lines[0]
    assert _files(out) == before
    assert sorted(p.name for p in small_disk.iterdir()) == ["lost+found", "report"]


def test_a_bundle_replaces_the_previous_one_whole(recording, tmp_path):
    out = tmp_path / "report"
    assert _cli(str(recording), "--out", str(out), "--format", "md").returncode == 0
    assert (out / "report.md").is_file()
    res = _cli(str(recording), "--out", str(out), "--format", "json")
    assert res.returncode == 0, res.stderr
    names = set(_files(out))
    assert "report.json" in names and "report.md" not in names  # no mix of two runs
    assert sorted(p.name for p in tmp_path.iterdir()) == ["report"]  # nothing left beside


def test_a_folder_that_is_not_a_bundle_is_never_replaced(recording, tmp_path):
    (tmp_path / "thesis.tex").write_text("mine", encoding="utf-8")
    res = _cli(str(recording), "--out", str(tmp_path))
    assert res.returncode == 2
    assert "not a report bundle (thesis.tex)" in res.stderr and len(res.stderr.splitlines()) == 1
    assert (tmp_path / "thesis.tex").read_text(encoding="utf-8") == "mine"


def test_the_bundle_is_never_written_through_a_link(recording, tmp_path):
    elsewhere = tmp_path / "elsewhere"
    elsewhere.mkdir()
    (tmp_path / "report").symlink_to(elsewhere)
    res = _cli(str(recording), "--out", str(tmp_path / "report"))
    assert res.returncode == 2 and "symbolic link" in res.stderr
    assert list(elsewhere.iterdir()) == []


def test_a_recording_file_linking_out_of_the_recording_is_refused(recording, tmp_path):
    rec = tmp_path / "linked"
    rec.mkdir()
    (rec / "manifest.json").write_bytes((recording / "manifest.json").read_bytes())
    (rec / "samples.csv").symlink_to(recording / "samples.csv")
    res = _cli(str(rec), "--out", str(tmp_path / "out"))
    assert res.returncode == 2
    assert "samples.csv links outside the recording" in res.stderr
    assert len(res.stderr.strip().splitlines()) == 1
    assert not (tmp_path / "out").exists()
