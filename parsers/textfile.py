"""Reading text files the way every parser needs: BOM stripped, any line ending, 1-based lines.

numpy and pandas report data rows, not file lines; this module is where the file line is
kept so that every error can say ``path:line``.
"""
from __future__ import annotations

import warnings
from pathlib import Path
from typing import Iterator

from .errors import AssumptionWarning, ParseError

SNIFF_BYTES = 16384


def decode(raw: bytes, path: str | Path) -> tuple[str, str]:
    """Decode bytes as UTF-8 (BOM stripped); fall back to cp1252 with a warning.

    Returns the text and the encoding used.
    """
    try:
        return raw.decode("utf-8-sig"), "utf-8"
    except UnicodeDecodeError as exc:
        line = raw[:exc.start].count(b"\n") + 1
        warnings.warn(f"{path}:{line}: not UTF-8; read as cp1252", AssumptionWarning,
                      stacklevel=3)
        return raw.decode("cp1252", errors="replace"), "cp1252"


def read_bytes(path: str | Path) -> bytes:
    try:
        return Path(path).read_bytes()
    except FileNotFoundError:
        raise ParseError("file not found", path, hint="check the path") from None
    except IsADirectoryError:
        raise ParseError("is a directory, not a file", path) from None
    except PermissionError:
        raise ParseError("permission denied", path) from None


def read_text(path: str | Path) -> str:
    """The whole file as text with its line endings kept."""
    return decode(read_bytes(path), path)[0]


def head_lines(path: str | Path, n_bytes: int = SNIFF_BYTES) -> list[str]:
    """The first lines of a file (only the first ``n_bytes`` are read), for sniffers.

    The last line is dropped when the read stopped inside it.
    """
    try:
        with open(path, "rb") as fh:
            raw = fh.read(n_bytes + 1)
    except OSError:
        read_bytes(path)        # raises the ParseError with the reason
        raise
    cut = len(raw) > n_bytes
    if cut:                       # drop the partial last line (and any split character)
        raw = raw[:raw.rfind(b"\n", 0, n_bytes) + 1] or raw[:n_bytes]
    return decode(raw, path)[0].splitlines()


def numbered_lines(text: str, start: int = 0) -> Iterator[tuple[int, str]]:
    """``(line_number, text)`` pairs, 1-based, from the ``start``-th (0-based) line on."""
    for i, line in enumerate(text.splitlines()[start:], start=start + 1):
        yield i, line


def ends_with_newline(text: str) -> bool:
    return text.endswith(("\n", "\r"))


def first_content(lines: list[str], start: int = 0, comments: bool = True) -> int:
    """Index of the first non-blank line (skipping ``#`` comments when asked), or -1."""
    for i in range(start, len(lines)):
        s = lines[i].strip()
        if s and not (comments and s.startswith("#")):
            return i
    return -1


def sniff_sep(header: str, whitespace: str = " ") -> str:
    """The delimiter of a header line: tab, ``;`` or ``,`` (most frequent), else *whitespace*."""
    counts = {sep: header.count(sep) for sep in ("\t", ";", ",")}
    best = max(counts, key=counts.get)
    return best if counts[best] else whitespace
