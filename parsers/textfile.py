"""Reading text files the way every parser needs: BOM stripped, any line ending, 1-based lines.

numpy and pandas report data rows, not file lines; this module is where the file line is
kept so that every error can say ``path:line``.
"""
from __future__ import annotations

import os
import stat
import warnings
from pathlib import Path
from typing import Iterator

from .errors import AssumptionWarning, ParseError, is_system_path

SNIFF_BYTES = 16384
# The largest input read whole: beyond it the file is refused before any memory is spent
# (a table of 10 M rows is about 400 MB).
MAX_BYTES = 2 << 30
_UTF16_BOMS = (b"\xff\xfe", b"\xfe\xff")


def check_regular(path: str | Path) -> None:
    """Refuse what is not a regular data file before it is opened: a directory, a FIFO
    (opening one blocks until a writer comes), a device (``/dev/zero`` never ends), a socket,
    and the kernel's pseudo-files under ``/proc`` and ``/sys`` (no data, and their content
    must never be quoted in a message)."""
    if is_system_path(path):
        raise ParseError("is a system pseudo-file (/proc, /sys), not a data file", path,
                         hint="give the path of an exported data file")
    try:
        st = os.stat(path)
    except FileNotFoundError:
        raise ParseError("file not found", path, hint="check the path") from None
    except PermissionError:
        raise ParseError("permission denied", path) from None
    except OSError as exc:
        raise ParseError(f"cannot be read ({exc.strerror or exc})", path) from None
    mode = st.st_mode
    if stat.S_ISREG(mode):
        if st.st_size > MAX_BYTES:
            raise ParseError(f"is {st.st_size / 2**30:.1f} GiB, more than the "
                             f"{MAX_BYTES / 2**30:.0f} GiB read at once", path,
                             hint="split the file or decimate its rows")
        return
    what = ("a directory" if stat.S_ISDIR(mode) else
            "a FIFO (named pipe)" if stat.S_ISFIFO(mode) else
            "a device" if stat.S_ISCHR(mode) or stat.S_ISBLK(mode) else
            "a socket" if stat.S_ISSOCK(mode) else "not a regular file")
    raise ParseError(f"is {what}, not a regular file", path,
                     hint="give the path of the data file itself")


def decode(raw: bytes, path: str | Path) -> tuple[str, str]:
    """Decode bytes as UTF-8 (BOM stripped) or, with its byte-order mark, UTF-16; fall back
    to cp1252 with a warning.  UTF-16 without a mark (NUL bytes in text) is refused.

    Returns the text and the encoding used.
    """
    if raw.startswith(_UTF16_BOMS):
        try:
            return raw.decode("utf-16"), "utf-16"
        except UnicodeDecodeError as exc:
            raise ParseError(f"starts with a UTF-16 byte-order mark but byte {exc.start} is "
                             "not UTF-16", path, hint="save the file as UTF-8") from None
    head = raw[:4096]
    if head.count(b"\x00") > len(head) // 4:     # ASCII in UTF-16 is "valid" UTF-8
        raise ParseError("looks like UTF-16 without a byte-order mark (or a binary file)",
                         path, 1, hint="save the file as UTF-8 text")
    try:
        return raw.decode("utf-8-sig"), "utf-8"
    except UnicodeDecodeError as exc:
        line = raw[:exc.start].count(b"\n") + 1
        warnings.warn(f"{path}:{line}: not UTF-8; read as cp1252", AssumptionWarning,
                      stacklevel=3)
        return raw.decode("cp1252", errors="replace"), "cp1252"


def read_bytes(path: str | Path) -> bytes:
    check_regular(path)
    try:
        return Path(path).read_bytes()
    except FileNotFoundError:
        raise ParseError("file not found", path, hint="check the path") from None
    except IsADirectoryError:
        raise ParseError("is a directory, not a file", path) from None
    except PermissionError:
        raise ParseError("permission denied", path) from None
    except MemoryError:
        raise ParseError("is too large to read into memory", path,
                         hint="split the file or decimate its rows") from None
    except OSError as exc:
        raise ParseError(f"cannot be read ({exc.strerror or exc})", path) from None


def read_text(path: str | Path) -> str:
    """The whole file as text with its line endings kept."""
    return decode(read_bytes(path), path)[0]


def head_lines(path: str | Path, n_bytes: int = SNIFF_BYTES) -> list[str]:
    """The first lines of a file (only the first ``n_bytes`` are read), for sniffers.

    The last line is dropped when the read stopped inside it.
    """
    check_regular(path)
    try:
        with open(path, "rb") as fh:
            raw = fh.read(n_bytes + 1)
    except OSError:
        read_bytes(path)        # raises the ParseError with the reason
        raise
    cut = len(raw) > n_bytes
    if cut and raw.startswith(_UTF16_BOMS):   # two bytes a character: cut between them
        lines = decode(raw[:n_bytes - n_bytes % 2], path)[0].splitlines()
        return lines[:-1] or lines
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


def split_line(line: str, sep: str = ",", skipinitialspace: bool = False) -> list[str]:
    """The fields of one delimited line, quotes honoured; a field beyond the csv module's
    size limit (131,072 characters) falls back to a plain split, so the caller's own check
    of the fields names the line instead of csv raising."""
    import csv
    try:
        return next(csv.reader([line], delimiter=sep, skipinitialspace=skipinitialspace), [])
    except csv.Error:
        fields = line.split(sep)
        return [f.lstrip() for f in fields] if skipinitialspace else fields


def sniff_sep(header: str, whitespace: str = " ") -> str:
    """The delimiter of a header line: tab, ``;`` or ``,`` (most frequent), else *whitespace*."""
    counts = {sep: header.count(sep) for sep in ("\t", ";", ",")}
    best = max(counts, key=counts.get)
    return best if counts[best] else whitespace
