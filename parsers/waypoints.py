"""Waypoint files of a mission: a CSV with the header ``x (m),y (m)``, one waypoint a row.

::

    # a lawnmower leg
    x (m),y (m)
    0,0
    20,0

Coordinates are NED north and east in metres.  Blank lines and ``#`` comment lines are
skipped; every waypoint keeps its 1-based file line.  A waypoint that repeats the previous
one is refused (a leg needs a length), and a mission needs two waypoints.
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from .errors import ParseError
from .registry import register_format
from .textfile import first_content, numbered_lines, read_text, split_line

HEADER = ("x (m)", "y (m)")


@dataclass(frozen=True)
class Waypoints:
    """Waypoints (x north, y east) [m], the file line of each, and the file."""
    points: tuple[tuple[float, float], ...]
    lines: tuple[int, ...]              # 1-based file line of each point
    path: str
    format: str = "waypoints"

    @property
    def array(self) -> np.ndarray:
        """The points as an (n, 2) array [m]."""
        return np.array(self.points, float)


MAX_DISTANCE = 1e6      # [m] 1000 km: beyond any mission of an underwater vehicle

def read_waypoints(path: str | Path) -> Waypoints:
    """Waypoints from a CSV with header ``x (m),y (m)`` (NED, metres), one per row.

    Raises
    ------
    ParseError : no header or another header, a row that is not two finite numbers, a
        waypoint that repeats the previous one, fewer than two waypoints; ``path:line``.
    """
    path = str(path)
    text = read_text(path)
    n_lines = len(text.splitlines())
    rows = [(n, t) for n, t in numbered_lines(text)
            if t.strip() and not t.lstrip().startswith("#")]
    if not rows:
        raise ParseError("no header and no waypoints", path, max(n_lines, 1),
                         hint="write a header 'x (m),y (m)' and one waypoint per row")
    n0, head = rows[0]
    cells = tuple(c.strip() for c in split_line(head))
    if cells != HEADER:
        raise ParseError(f"header must be 'x (m),y (m)', found {head.strip()!r}", path, n0,
                         text=head, hint="waypoints are NED north, east in metres")
    points, where = [], []
    for n, t in rows[1:]:
        cells = [c.strip() for c in split_line(t)]
        if len(cells) != 2:
            raise ParseError(f"expected 2 values (x, y), found {len(cells)}", path, n, text=t)
        try:
            x, y = float(cells[0]), float(cells[1])
        except ValueError:
            raise ParseError("waypoint is not a pair of numbers", path, n, text=t) from None
        if not (math.isfinite(x) and math.isfinite(y)):
            raise ParseError("waypoint is not finite", path, n, text=t)
        if max(abs(x), abs(y)) > MAX_DISTANCE:   # a mission to it would never end
            raise ParseError(f"waypoint is more than {MAX_DISTANCE / 1e3:g} km from the "
                             "origin", path, n, text=t, hint="check the units (metres)")
        if points and (x, y) == points[-1]:
            raise ParseError(f"waypoint repeats the previous one (line {where[-1]})", path, n,
                             text=t, hint="delete the repeated row: a leg needs a length")
        points.append((x, y))
        where.append(n)
    if len(points) < 2:
        last = rows[-1][0] if len(rows) > 1 else max(n_lines, n0)
        raise ParseError(f"a mission needs at least two waypoints, found {len(points)}",
                         path, last, hint="add waypoints, one 'x,y' per row")
    return Waypoints(tuple(points), tuple(where), path)


def _sniff(lines: list[str]) -> float:
    i = first_content(lines)
    if i < 0:
        return 0.0
    return 0.9 if tuple(c.strip() for c in split_line(lines[i])) == HEADER else 0.0


register_format("waypoints", (".csv",), read_waypoints, _sniff,
                description="mission waypoints: 'x (m),y (m)' CSV, NED metres, one per row",
                family="waypoints")
