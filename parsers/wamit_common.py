"""Number and unit rules shared by the WAMIT readers (shared reference ``wamit.md`` §4)."""
from __future__ import annotations

import math
import re

from .errors import ParseError
from .plausibility import LARGEST
from .table import parse_number

# one way to match each number (no "\d+\.?\d*", which backtracks quadratically on a long
# run of digits: the sniffers see every file)
NUM = r"[+-]?(?:\d+(?:\.\d*)?|\.\d+)(?:[EeDd][+-]?\d+)?"
_NUMS = re.compile(NUM)
_INT = re.compile(r"[+-]?\d+")
#: GRAV of a GDF or ``.out`` -> the length unit of its coordinates and ULEN (issue item 1).
GRAVITY_UNITS = ((9.80665, 0.1, "m", 1.0), (32.174, 0.2, "ft", 0.3048))
_OVERFLOW = "(asterisks mean the value overflowed WAMIT's E14.6 field)"
#: The largest mode number read: 100 bodies.  A larger index is a damaged row, and taking it
#: would size a (6N x 6N) matrix from it (an index of 1e20 overflows int64 outright).
MAX_MODE = 600


def unit_of_gravity(gravity: float, path: str, line: int, override: str | None = None
                    ) -> tuple[str, float]:
    """The length unit (``m`` or ``ft``) that GRAV implies, and its factor to metres."""
    for g, tol, unit, factor in GRAVITY_UNITS:
        if override == unit or (override is None and abs(gravity - g) <= tol):
            return unit, factor
    if override is not None:
        raise ParseError(f"length_unit '{override}' is not m or ft", path, line)
    raise ParseError(f"GRAV = {gravity} implies no known length unit (9.80665 -> m, "
                     "32.174 -> ft)", path, line, hint="give length_unit='m' or 'ft'")


def _number(tok: str, what: str, path: str, lineno: int, line: str) -> float:
    try:
        v = parse_number(tok)
    except ValueError:
        raise ParseError(f"{what} '{tok}' is not a number" + (
            f" {_OVERFLOW}" if "*" in tok else ""), path, lineno, text=line,
            hint="repair the row or re-run WAMIT") from None
    if not math.isfinite(v) or abs(v) > LARGEST:
        raise ParseError(f"{what} is {tok[:20]}: WAMIT never writes a non-finite value (nor "
                         f"one beyond {LARGEST:.0e})", path, lineno, text=line,
                         hint="the solve failed there; re-run WAMIT or delete the block")
    return v


def _rows_after_header(lines: list[str], rx) -> tuple[str | None, list[str]]:
    body = [line for line in lines if line.strip()]
    header = body[0] if body and not rx.match(body[0]) else None
    return header, body[1:] if header is not None else body


def _index(tok: str, what: str, n_dof: int | None, path: str, lineno: int, line: str) -> int:
    if not _INT.fullmatch(tok):
        raise ParseError(f"{what} '{tok}' is not a mode number", path, lineno, text=line,
                         hint="modes are integers 1 ... 6N")
    v = int(tok) if len(tok) < 8 else MAX_MODE + 1      # no 5000-digit int() either
    if v > MAX_MODE:
        raise ParseError(f"{what} = {tok[:20]} is not a plausible mode number (at most "
                         f"{MAX_MODE}, i.e. 100 bodies)", path, lineno, text=line,
                         hint="repair the row (modes are 1 ... 6N)")
    if v < 1:
        raise ParseError(f"{what} = {v}: WAMIT numbers modes from 1", path, lineno, text=line,
                         hint="repair the row (modes are 1 ... 6N)")
    if n_dof and v > n_dof:
        raise ParseError(f"{what} = {v} is beyond mode {n_dof} of {n_dof // 6} "
                         f"bod{'y' if n_dof == 6 else 'ies'}", path, lineno, text=line,
                         hint="check the bodies option (or the .out) against the file")
    return v
