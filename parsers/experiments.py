"""Pieces shared by the experiment readers: bollard-thrust tables (``thrust.py``), pool
camera-timing logs (``timing.py``), marker tracks (``tracks.py``) and free-decay rig files
(``decay_setup.py``).

Every helper keeps the 1-based file line so that each error can say ``path:line``; comment
lines (``#``) may carry ``key=value`` or ``key: value`` metadata, which the readers record.
"""
from __future__ import annotations

import csv
import math
import re
from dataclasses import dataclass
from pathlib import Path
from typing import Callable, Iterable, Iterator

from .errors import ParseError, UnitError
from .records import DOFS, ROTATIONAL
from .table import parse_number, split_unit
from .textfile import first_content, read_text, sniff_sep
from .units import Dimension, lookup

_PAIR = re.compile(r"([A-Za-z_][\w.]*)\s*=\s*(\"[^\"]*\"|\S+)")
_ONE = re.compile(r"^([A-Za-z_][\w.]*)\s*:\s*(\S.*?)\s*$")
_TIMECODE = re.compile(r"^(\d{1,2}):([0-5]\d):([0-5]\d)([:;])(\d{1,3})$")
_DIRECTIONS = {"+1": 1, "1": 1, "+": 1, "+1.0": 1, "1.0": 1, "-1": -1, "-": -1, "-1.0": -1,
               "\u22121": -1, "\u2212": -1}


def file_lines(path: str | Path) -> list[str]:
    """The lines of a text file (BOM stripped, any line ending); line ``i`` is ``lines[i-1]``."""
    return read_text(path).splitlines()


def split_fields(line: str, sep: str, n: int | None = None) -> list[str]:
    """Fields of one delimited line; quoted fields (CSV notes with commas) are honoured.

    A space delimiter is one space when that gives ``n`` fields (Tracker writes one between
    cells, so empty cells survive), else runs of white space (aligned columns).
    """
    if sep == " ":
        single = line.strip("\r\n").split(" ")
        return single if n is not None and len(single) == n else line.split()
    if '"' in line:
        try:
            return next(csv.reader([line], delimiter=sep), [])
        except csv.Error:       # a field beyond csv's size limit: the caller names the line
            pass
    return line.split(sep)


def metadata(line: str) -> dict[str, str]:
    """``key=value`` pairs (or one ``key: value``) of a ``#`` comment line, keys lower-cased.

    A line is metadata only when it holds nothing else, so prose comments ("# surge runs:
    see the notes") are never read as values.
    """
    body = line.strip().lstrip("#").strip()
    m = _ONE.match(body)
    if m:
        return {m.group(1).lower(): m.group(2).strip().strip('"')}
    pairs = _PAIR.findall(body)
    if pairs and _PAIR.sub("", body).strip() == "":
        return {k.lower(): v.strip('"') for k, v in pairs}
    return {}


def number(text: str, path: str, line: int, what: str, row: str | None = None,
           decimal: str = ".") -> float:
    """One numeric cell (parsers/table.py syntax); empty → NaN, ``Infinity`` → inf."""
    s = text.strip()
    if decimal == ",":
        s = s.replace(",", ".")
    try:
        return parse_number(s)
    except ValueError:
        raise ParseError(f"{what}: '{text.strip()}' is not a number", path, line, text=row,
                         hint="fix or delete the row") from None


def frame_number(text: str, fps: float | None, path: str, line: int, row: str | None,
                 column: str) -> int:
    """A frame: a whole number ≥ 0, or a timecode ``HH:MM:SS:FF`` counted at the nominal
    rate (FF < fps; frames = (3600·HH + 60·MM + SS)·round(fps) + FF, non-drop-frame)."""
    s = text.strip()
    m = _TIMECODE.match(s)
    if m:
        if m.group(4) == ";":
            raise ParseError(f"drop-frame timecode '{s}' is not supported", path, line,
                             text=row, hint="write frame numbers or a non-drop timecode "
                                            "HH:MM:SS:FF")
        if fps is None:
            raise ParseError(f"timecode '{s}' needs the nominal fps", path, line, text=row,
                             hint="add the fps column")
        base = round(fps)
        hh, mm, ss, ff = (int(m.group(k)) for k in (1, 2, 3, 5))
        if ff >= base:
            raise ParseError(f"timecode '{s}': frame {ff} is not below the fps {fps:g}", path,
                             line, text=row, hint="write HH:MM:SS:FF with FF < fps")
        return (hh * 3600 + mm * 60 + ss) * base + ff
    v = number(s, path, line, f"'{column}'", row)
    if not (math.isfinite(v) and v >= 0 and v == int(v)):
        raise ParseError(f"'{column}' must be a whole frame number ≥ 0, not {s}", path, line,
                         text=row, hint="write frames as integers or HH:MM:SS:FF timecodes")
    return int(v)


def dof(text: str, path: str, line: int, row: str | None = None) -> str:
    """A DOF name (``surge`` … ``yaw``, any case)."""
    d = text.strip().lower()
    if d not in DOFS:
        raise ParseError(f"unknown DOF '{text.strip()}'", path, line, text=row,
                         hint=f"use one of {', '.join(DOFS)}")
    return d


def direction(text: str, path: str, line: int, row: str | None = None) -> int:
    """+1 or -1 (also ``+``, ``-``)."""
    d = _DIRECTIONS.get(text.strip())
    if d is None:
        raise ParseError(f"direction must be +1 or -1, not '{text.strip()}'", path, line,
                         text=row, hint="write +1 for the positive Fossen direction, -1 for "
                                        "the reverse")
    return d


def dimension_of(dof_name: str, linear: Dimension, angular: Dimension) -> Dimension:
    """The dimension a DOF's quantity has: ``linear`` for surge/sway/heave, else ``angular``."""
    return angular if dof_name in ROTATIONAL else linear


def header_unit(header: str) -> tuple[str, str | None]:
    """``"thrust (N)"`` → ``("thrust", "N")``; units in ``()`` or ``[]``."""
    return split_unit(header.strip().strip('"'), "()[]")


def unit_factor(unit_text: str, dims: tuple[Dimension, ...], path: str, line: int,
                column: str) -> tuple[float, Dimension]:
    """SI factor and dimension of a header's unit; refuses unknown units and wrong dimensions."""
    unit = lookup(unit_text)
    if unit is None:
        raise UnitError(f"column '{column}': unknown unit '{unit_text}'", path, line,
                        hint=f"write the column in one of the {' or '.join(dims)} units "
                             "(e.g. N, N.m, m, rad, s) or in SI without a unit")
    if unit.dimension not in dims:
        raise UnitError(f"column '{column}' is a {unit.dimension} ({unit_text}), expected a "
                        f"{' or '.join(dims)}", path, line, hint="fix the unit in the header")
    return unit.factor, unit.dimension


@dataclass(frozen=True)
class Cell:
    """One value as written, with where it was written (a row or a ``#`` metadata line)."""
    text: str
    line: int
    row: str | None
    column: str
    unit: tuple[float, str] | None = None     # (SI factor, dimension) from the header


def header(lines: list[str], path: str, want: str) -> tuple[int, str, list[str]]:
    """Index, delimiter and fields of the first non-comment line (a CSV header)."""
    h = first_content(lines)
    if h < 0:
        raise ParseError("the file is empty", path, 1, hint=f"write the header '{want}' "
                         "and one row per run")
    sep = sniff_sep(lines[h])
    sep = "," if sep == " " else sep
    return h, sep, [f.strip().strip('"') for f in split_fields(lines[h], sep)]


def comment_cells(lines: list[str], key: Callable[[str], str], allowed: Iterable[str],
                  group_keys: tuple[str, ...]):
    """Metadata of the ``#`` lines as cells: those for every row, those of one group (a
    line with ``run=<id>``) and the raw ``key: value`` pairs of the first kind."""
    allowed = set(allowed)
    glob: dict[str, Cell] = {}
    groups: dict[str, dict[str, Cell]] = {}
    meta: dict[str, str] = {}
    for i, text in enumerate(lines):
        if not text.lstrip().startswith("#"):
            continue
        pairs = metadata(text)
        group = next((pairs.pop(k) for k in group_keys if k in pairs), None)
        target = glob if group is None else groups.setdefault(group, {})
        if group is None:
            meta.update(pairs)
        for k, v in pairs.items():
            if key(k) in allowed:
                target[key(k)] = Cell(v, i + 1, text, k)
    return glob, groups, meta


def data_rows(lines: list[str], start: int, sep: str, n: int, path: str,
              ) -> Iterator[tuple[int, str, list[str]]]:
    """``(line_number, text, fields)`` for each non-blank, non-comment line from ``start``
    (0-based index); a row with another number of fields than ``n`` is an error."""
    for index in range(start, len(lines)):
        text = lines[index]
        if not text.strip() or text.lstrip().startswith("#"):
            continue
        fields = split_fields(text, sep, n)
        if len(fields) == n + 1 and not fields[-1].strip():
            fields = fields[:-1]                      # a trailing delimiter
        if len(fields) != n:
            hint = "check the delimiter or repair the row"
            if sep == "," and len(fields) > n:
                hint += ("; a decimal comma with a comma delimiter is ambiguous: re-export "
                         "with tab or semicolon delimiters, or quote the fields")
            raise ParseError(f"{len(fields)} fields where the header has {n}", path,
                             index + 1, text=text, hint=hint)
        yield index + 1, text, fields


def decimal_of(lines: list[str], start: int, sep: str) -> str:
    """``","`` when the data rows write decimal commas (only possible without a comma
    delimiter), else ``"."``."""
    if sep == ",":
        return "."
    rows = [r for r in lines[start:start + 200] if r.strip() and not r.startswith("#")]
    if any("," in r for r in rows) and not any("." in r for r in rows):
        return ","
    return "."
