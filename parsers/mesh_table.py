"""Mesh-independence tables: one quantity (drag) against mesh size, one row per mesh.

::

    face size (m),cells (-),drag (N)
    0.02,5062880,2108.3
    0.1,abnormal,/

A CSV (comma, semicolon or tab: the first of ``;``, tab, ``,`` found in the header) with
units in the headers.  The mesh size is a face size with a length unit [m after conversion],
a cell count (a dimensionless column, or one named ``cells``, ``mesh scale``, ``elements``…),
or both; the remaining column is the quantity, converted to SI by its header unit.  A blank
value or a marker (``failed``, ``abnormal``, ``/``, ``NaN``) records a failed run: the row is
kept with its marker and no value.  Blank lines and ``#`` comment lines are skipped; every
row keeps its 1-based file line.  The study itself (Celik et al. 2008) is the pipeline's.
"""
from __future__ import annotations

import math
import re
from dataclasses import dataclass
from pathlib import Path

from .errors import ParseError, UnitError
from .registry import register_format
from .textfile import first_content, numbered_lines, read_text, split_line
from .units import Unit, lookup

MARKERS = ("failed", "fail", "abnormal", "abnormal grid", "/", "nan", "-", "--", "n/a", "na",
           "error", "diverged")
_CELL_WORDS = ("cell", "mesh scale", "element", "count", "grid number", "mesh number")
#: column names (unit removed, lower case) that only a mesh-size column has, for the sniffer
_MESH_NAMES = ("face size", "mesh size", "cell size", "base size", "grid size", "element size",
               "grid spacing", "mesh spacing", "cells", "cell count", "number of cells",
               "mesh scale", "elements", "grid number", "mesh number")
_HEADER = re.compile(r"^(.*?)\s*[\(\[]\s*(.*?)\s*[\)\]]\s*$")
_THOUSANDS = re.compile(r"^[+-]?\d{1,3}(,\d{3})+(\.\d*)?$")


@dataclass(frozen=True)
class MeshRow:
    """One mesh of the table: its sizes and the quantity in SI (None: a failed run)."""
    line: int
    face_size: float | None       # [m]
    cells: float | None           # [-]
    value: float | None           # the quantity [SI]; None for a failed run
    marker: str | None = None     # text of a failed run ("abnormal", "/", "" for a blank)

    @property
    def failed(self) -> bool:
        return self.value is None


@dataclass(frozen=True)
class MeshTable:
    """A mesh-independence table: the chosen columns and every row, in file order."""
    path: str
    quantity: str                 # the quantity column's name
    unit: str | None              # its unit as written in the header
    face_size_column: str | None  # the face-size column's name, None when absent
    cells_column: str | None      # the cell-count column's name, None when absent
    rows: tuple[MeshRow, ...]
    header_line: int
    format: str = "mesh-study"


@dataclass(frozen=True)
class _Column:
    name: str
    unit_text: str | None
    unit: Unit | None
    header: str


def read_mesh_table(path: str | Path, *, quantity: str | None = None,
                    face_size: str | None = None, cells: str | None = None) -> MeshTable:
    """Read a mesh-independence table (see the module docstring).

    Parameters
    ----------
    quantity, face_size, cells : column selectors (name or header substring); by default the
        length column is the face size, a dimensionless or ``cells``/``mesh scale`` column the
        cell count, and the remaining column the quantity.

    Raises
    ------
    ParseError : an empty table, a number where the header belongs, a row with more values
        than columns, a value that is neither a number nor a failed-run marker, a run
        without a mesh size, a selector that matches no column or several.
    UnitError : no mesh-size column, a face size without a length unit, an unknown unit of
        the quantity.
    """
    path = str(path)
    raw = read_text(path)
    text = raw.splitlines()
    body = [(n, t) for n, t in numbered_lines(raw) if t.strip() and not t.lstrip().startswith("#")]
    if not body:
        raise ParseError("empty table", path, 1, hint="write a header line and one row per mesh")
    hline, htext = body[0]
    delim = _delimiter(htext)
    parsed = [(n, split_line(t, delim)) for n, t in body]
    cols = []
    for cell in parsed[0][1]:
        header = cell.strip()
        name, utext = _name_and_unit(header)
        cols.append(_Column(name, utext, None if utext is None else lookup(utext), header))
    if _is_number(cols[0].header):
        raise ParseError("the first line is a number, not a header", path, hline,
                         hint="start the table with a header such as "
                              "'face size (m),cells (-),drag (N)'")
    i_h, i_n, i_q = _pick_columns(path, hline, cols, quantity, face_size, cells)
    rows = []
    for n, fields in parsed[1:]:
        if len(fields) > len(cols):
            raise ParseError(f"{len(fields)} values in a table of {len(cols)} columns", path, n,
                             text=text[n - 1], hint="quote values containing the delimiter")
        fields = fields + [""] * (len(cols) - len(fields))
        rows.append(_row(path, n, fields, cols, i_h, i_n, i_q))
    q = cols[i_q]
    return MeshTable(path, q.name, q.unit_text, None if i_h is None else cols[i_h].name,
                     None if i_n is None else cols[i_n].name, tuple(rows), hline)


def _delimiter(header: str) -> str:
    return next((d for d in (";", "\t", ",") if d in header), ",")


def _name_and_unit(header: str) -> tuple[str, str | None]:
    """``'drag (N)'`` -> ``('drag', 'N')``; a header without a unit group -> ``(header, None)``."""
    m = _HEADER.match(header)
    return (m.group(1).strip(), m.group(2)) if m else (header, None)


def _row(path, line, fields, cols, i_h, i_n, i_q) -> MeshRow:
    hs = None if i_h is None else _num(path, line, fields, i_h, cols)
    ns = None if i_n is None else _num(path, line, fields, i_n, cols)
    q = _num(path, line, fields, i_q, cols)
    for v, i, what in ((hs, i_h, "a mesh size"), (ns, i_n, "a cell count")):
        if isinstance(v, float) and not (math.isfinite(v) and v > 0):
            raise ParseError(f"column '{cols[i].name}': {v:g} is not {what} (a finite "
                             "positive number)", path, line, text=",".join(fields),
                             hint="repair the value, or leave it blank for a failed run")
    if isinstance(q, float) and not math.isfinite(q):
        raise ParseError(f"column '{cols[i_q].name}': {q:g} is not a result", path, line,
                         text=",".join(fields),
                         hint="repair the value, or leave it blank for a failed run")
    hv = None if hs is None or isinstance(hs, str) else hs * cols[i_h].unit.factor
    nv = None if ns is None or isinstance(ns, str) else ns
    if hv is None and nv is None and not isinstance(q, str):
        raise ParseError("a run without a mesh size", path, line, text=",".join(fields),
                         hint="give its face size or cell count")
    markers = [m for m in (hs, ns, q) if isinstance(m, str)]
    if markers:
        return MeshRow(line, hv, nv, None, markers[0])
    factor = cols[i_q].unit.factor if cols[i_q].unit is not None else 1.0
    return MeshRow(line, hv, nv, q * factor)


def _is_number(text: str) -> bool:
    try:
        float(text.replace(",", ""))
    except ValueError:
        return False
    return True


def _num(path, line, fields, i, cols) -> float | str:
    """A number, or a failure marker (str, '' for blank); anything else is a ParseError."""
    text = fields[i].strip() if i < len(fields) else ""
    if text == "" or text.lower() in MARKERS:
        return text
    t = text.replace(",", "") if _THOUSANDS.match(text) else text
    try:
        v = float(t)
    except ValueError:
        raise ParseError(f"column '{cols[i].name}': '{text}' is neither a number nor a "
                         "failed-run marker", path, line, text=",".join(fields),
                         hint="write the value, or leave it blank / 'failed' for a failed run"
                         ) from None
    if math.isnan(v):
        return text
    return v


def _pick_columns(path, hline, cols, quantity, face_size, cells):
    """Indices of the (face size, cells, quantity) columns."""
    def find(sel, what):
        hits = [i for i, c in enumerate(cols) if sel in (c.name, c.header)]
        if not hits:
            hits = [i for i, c in enumerate(cols) if sel.lower() in c.header.lower()]
        if len(hits) != 1:
            raise ParseError(f"{what} '{sel}' matches {len(hits)} columns", path, hline,
                             hint="the columns are " + ", ".join(f"'{c.name}'" for c in cols))
        return hits[0]

    def is_cells(c):
        return (c.unit is not None and c.unit.dimension == "dimensionless") or (
            c.unit_text is None and any(w in c.name.lower() for w in _CELL_WORDS))
    i_h = find(face_size, "face size") if face_size else next(
        (i for i, c in enumerate(cols) if c.unit is not None and c.unit.dimension == "length"),
        None)
    i_n = find(cells, "cell count") if cells else next(
        (i for i, c in enumerate(cols) if i != i_h and is_cells(c)), None)
    if i_h is None and i_n is None:
        raise UnitError("no mesh-size column: expected a face size with a length unit or a "
                        "cell count", path, hline,
                        hint="write the header as 'face size (m)' or 'cells (-)'")
    if i_h is not None and (cols[i_h].unit is None or cols[i_h].unit.dimension != "length"):
        raise UnitError(f"column '{cols[i_h].name}' is not a length", path, hline,
                        hint="write the unit in the header, e.g. 'face size (m)'")
    if quantity:
        i_q = find(quantity, "quantity")
    else:
        rest = [i for i in range(len(cols)) if i not in (i_h, i_n)]
        if len(rest) != 1:
            raise ParseError(f"{len(rest)} candidate quantity columns", path, hline,
                             hint="choose one with the quantity option; the columns are "
                                  + ", ".join(f"'{cols[i].name}'" for i in rest))
        i_q = rest[0]
    if cols[i_q].unit_text is not None and cols[i_q].unit is None:
        raise UnitError(f"column '{cols[i_q].name}': unknown unit '{cols[i_q].unit_text}'",
                        path, hline, hint="use e.g. N, kN, N.m")
    return i_h, i_n, i_q


def _sniff(lines: list[str]) -> float:
    """A header naming a mesh size (face size with a length unit, or a cell count)."""
    i = first_content(lines)
    if i < 0:
        return 0.0
    names = [_name_and_unit(f.strip())[0].lower()
             for f in split_line(lines[i], _delimiter(lines[i]))]
    return 0.8 if len(names) >= 2 and any(n in _MESH_NAMES for n in names) else 0.0


register_format("mesh-study", (".csv", ".tsv"), read_mesh_table, _sniff,
                description="mesh-independence table: face size and/or cell count, one "
                            "quantity (Celik et al. 2008)", family="mesh-study")
