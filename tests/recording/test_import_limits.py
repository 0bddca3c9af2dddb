"""Reading with bounded memory: files streamed in blocks (values exact across block edges,
compressed or not), compressed files that expand too far refused in one line (exit 2), and a
sparse file of zero bytes refused from its first bytes."""

from __future__ import annotations

import bz2
import gzip
import lzma

import numpy as np
import pytest

from tuktuk_tui.cli import main
from tuktuk_tui.errors import InputError
from tuktuk_tui.recording import text_stream
from tuktuk_tui.recording.importer import load_text
from tuktuk_tui.recording.text_table import BLOCK_ROWS

MB = 1024 * 1024


def _one_line_refusal(path, capsys, words):
    assert main(["analyze", str(path)]) == 2
    cap = capsys.readouterr()
    lines = cap.err.strip().splitlines()
    assert cap.out == "" and len(lines) == 1 and "Traceback" not in cap.err, cap.err
    assert words in lines[0], lines[0]


def _rows(n, start_s=23 * 3600 + 59 * 60):
    """A clock file of ``n`` rows at 100 Hz from 23:59:00, so it crosses midnight."""
    t = start_s + np.arange(n) / 100.0
    rng = np.random.default_rng(3)
    acc = rng.normal(0, 0.3, (n, 3)) + [0, 0, 9.80665]
    lines = ["time;x;y;z"]
    for ti, (a, b, c) in zip(t, acc):
        s = ti % 86400
        lines.append(f"{int(s // 3600):02d}:{int(s % 3600 // 60):02d}:{int(s % 60):02d}."
                     f"{round(s % 1 * 1000) % 1000:03d};{a:.5f};{b:.5f};{c:.5f}")
    return "\n".join(lines) + "\n", t - t[0], np.round(acc, 5)


def test_blocks_join_exactly_and_compression_is_transparent(tmp_path):
    n = BLOCK_ROWS + 123
    text, t, acc = _rows(n)
    plain = tmp_path / "plain.csv"
    plain.write_text(text)
    (tmp_path / "a.csv.gz").write_bytes(gzip.compress(text.encode()))
    (tmp_path / "a.csv.xz").write_bytes(lzma.compress(text.encode()))
    (tmp_path / "a.csv.bz2").write_bytes(bz2.compress(text.encode()))
    # A gzip file without its suffix is still found by its magic bytes.
    (tmp_path / "nosuffix.csv").write_bytes(gzip.compress(text.encode()))
    ref = load_text(plain)
    assert ref.metadata["rows"] == n and ref.metadata["compression"] is None
    np.testing.assert_allclose(ref.t - ref.t[0], t, atol=1e-6)  # through midnight, in blocks
    np.testing.assert_array_equal(ref.channels["accelerometer"], acc)
    for name, kind in (("a.csv.gz", "gzip"), ("a.csv.xz", "xz"), ("a.csv.bz2", "bzip2"),
                       ("nosuffix.csv", "gzip")):
        rec = load_text(tmp_path / name)
        assert rec.metadata["compression"] == kind
        np.testing.assert_array_equal(rec.channels["accelerometer"], acc)
        np.testing.assert_array_equal(rec.t, ref.t)


def test_bad_rows_after_the_first_block_are_named_by_row(tmp_path, capsys):
    text, _, _ = _rows(BLOCK_ROWS + 500)
    lines = text.splitlines()
    cut = tmp_path / "cut.csv"
    cut.write_text("\n".join(lines + [lines[-1][:14]]) + "\n")  # power lost mid-line
    rec = load_text(cut)
    assert rec.metadata["rows"] == BLOCK_ROWS + 500
    assert "the last row is incomplete and was dropped" in rec.notes
    ragged = tmp_path / "ragged.csv"
    lines[BLOCK_ROWS + 100] = "00:00:01.000;0,1"
    ragged.write_text("\n".join(lines) + "\n")
    _one_line_refusal(ragged, capsys, f"data row {BLOCK_ROWS + 100} has 2 fields")


def _bomb_rows(path, decoded_mb, *, tail_member=False):
    block = b"0.000,0.0,0.0,9.8\n" * (MB // 18)
    with open(path, "wb") as raw:
        with gzip.GzipFile(fileobj=raw, mode="wb", compresslevel=6) as f:
            f.write(b"t,x,y,z\n")
            for _ in range(decoded_mb):
                f.write(block)
        if tail_member:
            # A second, tiny member: the trailer's length no longer gives the bomb away,
            # so only counting while decompressing can.
            raw.write(gzip.compress(b"1.0,0.0,0.0,9.8\n"))
    return path


def test_a_compressed_file_that_expands_too_far_is_refused(tmp_path, capsys):
    # 100 MB of one repeated row compress to about 250 KB: over 50 times, over 16 MB.
    for name, tail in (("bomb.csv.gz", False), ("bomb2.csv.gz", True)):
        path = _bomb_rows(tmp_path / name, 100, tail_member=tail)
        _one_line_refusal(path, capsys, "expands to more than 50 times its")
    # Zero bytes: 200 MB in about 200 KB.
    zeros = tmp_path / "zeros.csv.gz"
    with gzip.open(zeros, "wb") as f:
        for _ in range(200):
            f.write(bytes(MB))
    _one_line_refusal(zeros, capsys, "refused as unsafe to read")


def test_the_decoded_size_is_capped(tmp_path, monkeypatch):
    # Ordinary numbers compress about 2-3 times: within 50x, refused only past the cap (2 GB;
    # lowered here to 1 MB so that the test writes a small file).
    text, _, _ = _rows(60_000)
    path = tmp_path / "big.csv.gz"
    path.write_bytes(gzip.compress(text.encode()))
    assert len(text) > MB and len(text) < 50 * path.stat().st_size
    monkeypatch.setattr(text_stream, "MAX_DECODED", MB)
    monkeypatch.setattr(text_stream, "EXPANSION_FLOOR", 0)
    with pytest.raises(InputError, match="expands to more than 0.000976562 GB"):
        load_text(path)


def test_a_small_compressed_file_is_never_refused_for_its_ratio(tmp_path):
    # 2 MB of one repeated row (a ratio of several hundred) stays under the 16 MB floor.
    path = _bomb_rows(tmp_path / "small.csv.gz", 2)
    assert path.stat().st_size * 50 < 2 * MB
    rec = load_text(path, fs=100.0)
    assert rec.metadata["rows"] > 100_000


def test_a_sparse_file_of_zero_bytes_is_refused_from_its_first_bytes(tmp_path, capsys):
    path = tmp_path / "sparse.csv"
    with open(path, "wb") as f:
        f.truncate(1024 * MB)  # 1 GB, no disk blocks
    _one_line_refusal(path, capsys, "looks binary")
