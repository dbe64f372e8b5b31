"""Thrust schedules for a simulation: rows ``t, X, Y, Z, K, M, N``, each held from its t on.

::

    t (s),X (N),Y (N),Z (N),K (N m),M (N m),N (N m)
    0.0,5.0,0,0,0,0,0
    10.0,0,0,0,0,0,0.5

Comma-separated, times [s] and forces [N] / moments [N·m] in SI (the file's numbers are
taken in those units).  Blank lines, ``#`` comments and header lines (a line that starts
with a letter) are skipped; every row keeps its 1-based file line.  Times must increase.
"""
from __future__ import annotations

import math

from dataclasses import dataclass
from pathlib import Path

import numpy as np

from .errors import ParseError
from .records import frozen_array
from .registry import register_format
from .table import parse_number
from .textfile import first_content, numbered_lines, read_text

COLUMNS = ("t", "x", "y", "z", "k", "m", "n")


@dataclass(frozen=True, eq=False)
class ThrustSchedule:
    """A piecewise-constant thrust τ(t): ``thrust[k]`` [N, N·m] holds from ``times[k]`` [s]."""
    path: str
    times: np.ndarray             # (n,) [s], increasing
    thrust: np.ndarray            # (n, 6) X, Y, Z [N], K, M, N [N·m]
    lines: np.ndarray             # (n,) 1-based file line of each row
    format: str = "thrust-schedule"

    def __post_init__(self):
        object.__setattr__(self, "times", frozen_array(self.times))
        object.__setattr__(self, "thrust", frozen_array(self.thrust).reshape(-1, 6))
        object.__setattr__(self, "lines", frozen_array(self.lines, np.int64))

    def isclose(self, other: "ThrustSchedule", rtol: float = 1e-9, atol: float = 0.0) -> bool:
        return bool(self.times.shape == other.times.shape
                    and np.allclose(self.times, other.times, rtol=rtol, atol=atol)
                    and np.allclose(self.thrust, other.thrust, rtol=rtol, atol=atol))


MAX_VALUE = 1e9         # [s | N | N m]: beyond it a value is damaged, not a schedule


def read_thrust_schedule(path: str | Path) -> ThrustSchedule:
    """Read a thrust schedule (see the module docstring).

    Raises
    ------
    ParseError : a row without 7 fields, a value that is not a number, no rows, times that
        do not increase; ``path:line``.
    """
    path = str(path)
    rows, lines = [], []
    for lineno, line in numbered_lines(read_text(path)):
        if not line.strip() or line.lstrip().startswith("#") or line[:1].isalpha():
            continue
        fields = line.split(",")
        if len(fields) != 7:
            raise ParseError(f"{len(fields)} fields, expected t, X, Y, Z, K, M, N", path, lineno)
        try:
            rows.append([parse_number(f) for f in fields])
        except ValueError:
            raise ParseError("not a number", path, lineno, text=line) from None
        bad = [k for k, v in enumerate(rows[-1]) if not math.isfinite(v)]
        if bad:                   # a NaN thrust would be held for the whole step, silently
            raise ParseError(f"{COLUMNS[bad[0]]} is '{fields[bad[0]].strip() or 'empty'}', "
                             "not a finite number", path, lineno, text=line,
                             hint="write every value of the row (0 for no thrust)")
        big = [k for k, v in enumerate(rows[-1]) if abs(v) > MAX_VALUE]
        if big:                   # no thruster gives that; a simulation of it never ends
            raise ParseError(f"{COLUMNS[big[0]]} = {fields[big[0]].strip()[:20]} is beyond any "
                             f"vehicle (|value| > {MAX_VALUE:.0e})", path, lineno, text=line,
                             hint="check the units of the column")
        if len(rows) > 1 and rows[-1][0] <= rows[-2][0]:
            raise ParseError("schedule times must increase", path, lineno, text=line,
                             hint=f"the previous row (line {lines[-1]}) is at t = "
                                  f"{rows[-2][0]:g} s")
        lines.append(lineno)
    if not rows:
        raise ParseError("the schedule has no rows", path, 1)
    a = np.array(rows, float)
    return ThrustSchedule(path, a[:, 0], a[:, 1:], np.array(lines))


def _sniff(lines: list[str]) -> float:
    i = first_content(lines)
    if i < 0:
        return 0.0
    names = tuple(f.split("(")[0].split("[")[0].strip().lower() for f in lines[i].split(","))
    return 0.9 if names == COLUMNS else 0.0


register_format("thrust-schedule", (".csv",), read_thrust_schedule, _sniff,
                description="simulation thrust schedule: t, X, Y, Z, K, M, N rows (SI), "
                            "each held from its t", family="thrust-schedule")
