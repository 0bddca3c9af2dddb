"""Open another tool's text file with bounded memory: sniff the first 64 KB, then stream lines.

Nothing is read whole. :func:`open_text` checks that the path is a regular file, finds the
compression (gzip, xz, bzip2: by magic bytes, not only by suffix) and the text encoding (UTF-8
with or without a BOM, UTF-16 with its BOM, Latin-1) from the first :data:`SNIFF_BYTES`, and
returns a :class:`TextSource` whose :attr:`~TextSource.head` holds the first lines (to recognise
the format) and whose :meth:`~TextSource.lines` streams every line from the start.

A compressed file is first decompressed into nothing, counting bytes, and refused as soon as
it expands more than :data:`MAX_EXPANSION` times its size (above a floor of
:data:`EXPANSION_FLOOR` bytes, which no file small enough to be harmless is refused for) or past
:data:`MAX_DECODED` bytes: a "zip bomb" is refused in the time it takes to decompress 50 times
its own size, before a single row is parsed (at once, from the gzip trailer's length, where
that already says so).
"""

from __future__ import annotations

import bz2
import gzip
import io
import lzma
import stat
from dataclasses import dataclass
from pathlib import Path

from tuktuk_tui.errors import InputError

__all__ = ["EXPANSION_FLOOR", "MAX_DECODED", "MAX_EXPANSION", "SNIFF_BYTES", "TextSource",
           "open_text"]

#: Bytes (after decompression) read to recognise the format.
SNIFF_BYTES = 64 * 1024
#: A compressed file may expand at most this many times its own size ...
MAX_EXPANSION = 50
#: ... unless it expands to fewer bytes than this (a small file cannot exhaust memory).
EXPANSION_FLOOR = 16 * 1024 * 1024
#: And never past this many bytes.
MAX_DECODED = 2 * 1024 ** 3

_MAGIC = ((b"\x1f\x8b", "gzip"), (b"\xfd7zXZ\x00", "xz"), (b"BZh", "bzip2"))
_OPENERS = {"gzip": gzip.open, "xz": lzma.open, "bzip2": bz2.open}
_CHUNK = 1024 * 1024


@dataclass(frozen=True)
class TextSource:
    """A text file ready to stream: its compression, encoding and first lines.

    head : the stripped lines of the first :data:`SNIFF_BYTES` (the last, possibly partial,
        line left out unless the file ends there).
    """

    path: Path
    compression: str | None
    encoding: str
    head: tuple[str, ...]
    decoded_bytes: int | None

    def _binary(self):
        if self.compression:
            return _OPENERS[self.compression](self.path, "rb")
        return open(self.path, "rb")

    def chunks(self):
        """Every line of the file, stripped, from the first, in lists of a few MB of text:
        read in blocks, never whole (a list per block is much faster than a line at a time)."""
        errors = "replace" if self.encoding.startswith("utf-8") else "strict"
        try:
            with self._binary() as raw, io.TextIOWrapper(
                    raw, encoding=self.encoding, errors=errors, newline=None) as text:
                rest = ""
                while True:
                    piece = text.read(_CHUNK)
                    if not piece:
                        break
                    piece = rest + piece
                    cut = piece.rfind("\n")
                    if cut < 0:
                        rest = piece
                        continue
                    rest = piece[cut + 1:]
                    yield [ln.strip() for ln in piece[:cut].split("\n")]
                if rest:
                    yield [rest.strip()]
        except (OSError, EOFError, lzma.LZMAError) as exc:
            raise InputError(f"{self.path}: damaged {self.compression or 'text'} file "
                             f"({exc}); copy it again from the source") from exc


def _regular(p: Path) -> int:
    try:
        st = p.stat()
    except OSError as exc:
        raise InputError(f"{p}: cannot read ({exc.strerror}); check the path and "
                         "permissions") from exc
    if not stat.S_ISREG(st.st_mode):
        # A FIFO or a device would block the read (or never end): not a recording.
        raise InputError(f"{p}: not a regular file (a pipe or a device); save the data to a "
                         "file first")
    return st.st_size


def _compression(p: Path) -> str | None:
    try:
        with open(p, "rb") as f:
            magic = f.read(6)
    except OSError as exc:
        raise InputError(f"{p}: cannot read ({exc.strerror}); check the path and "
                         "permissions") from exc
    return next((name for sig, name in _MAGIC if magic.startswith(sig)), None)


def _expanded_size(p: Path, kind: str, size: int) -> int:
    """Decompress into nothing, counting; refuse past the expansion limits."""
    limit = min(MAX_DECODED, max(EXPANSION_FLOOR, MAX_EXPANSION * size))
    what = (f"more than {MAX_DECODED / 1024 ** 3:g} GB" if limit == MAX_DECODED
            else f"more than {MAX_EXPANSION} times its {size:,} bytes")
    refusal = (f"{p}: this {kind} file expands to {what}: refused as unsafe to read; "
               "decompress it yourself if it is a real recording")
    if kind == "gzip" and size >= 18:
        # The trailer's ISIZE is the last member's length mod 2**32: never more than the
        # whole, so a trailer past the limit refuses at once, without decompressing.
        with open(p, "rb") as f:
            f.seek(-4, 2)
            if int.from_bytes(f.read(4), "little") > limit:
                raise InputError(refusal)
    total = 0
    try:
        with _OPENERS[kind](p, "rb") as f:
            while True:
                chunk = f.read(_CHUNK)
                if not chunk:
                    return total
                total += len(chunk)
                if total > limit:
                    raise InputError(refusal)
    except (OSError, EOFError, lzma.LZMAError) as exc:
        raise InputError(f"{p}: damaged {kind} file ({exc}); copy it again from the "
                         "source") from exc


def _encoding(p: Path, sniff: bytes) -> str:
    if sniff[:2] in (b"\xff\xfe", b"\xfe\xff"):
        return "utf-16"  # Windows "Unicode" text with its byte-order mark: not binary
    if b"\x00" in sniff[:4096]:
        raise InputError(f"{p}: looks binary, not a text file of numbers; export it as CSV "
                         "first")
    try:
        # A multi-byte character cut at the end of the sniff is not an encoding error.
        sniff.decode("utf-8-sig") if len(sniff) < SNIFF_BYTES else \
            sniff[:-4].decode("utf-8-sig")
        return "utf-8-sig"
    except UnicodeDecodeError:
        return "latin-1"


def open_text(path) -> TextSource:
    """Check, sniff and prepare a text file for streaming (see the module docstring)."""
    p = Path(path)
    size = _regular(p)
    kind = _compression(p)
    decoded = _expanded_size(p, kind, size) if kind else None
    try:
        with (_OPENERS[kind](p, "rb") if kind else open(p, "rb")) as f:
            sniff = f.read(SNIFF_BYTES)
    except (OSError, EOFError, lzma.LZMAError) as exc:
        raise InputError(f"{p}: damaged {kind or 'text'} file ({exc}); copy it again from the "
                         "source") from exc
    enc = _encoding(p, sniff)
    text = sniff.decode(enc, errors="replace")
    lines = text.splitlines()
    if len(sniff) == SNIFF_BYTES and lines:
        lines = lines[:-1]  # the last line may be cut by the sniff
    return TextSource(p, kind, enc, tuple(ln.strip() for ln in lines), decoded)
