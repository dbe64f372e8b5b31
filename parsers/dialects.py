"""Dialects of the one table reader: STAR-CCM+, ANSYS CFX, ANSYS Fluent and plain tables.

Each dialect knows where its header is and how it spells names and units; the reading of
numbers, units and lines is shared (``table.py``).  Format facts: shared reference
``cfd_exports.md`` §1–2, checked against the real files of the corpus.
"""
from __future__ import annotations

import math
import re
from functools import partial
from pathlib import Path

from .errors import ParseError
from .records import ReportEntry, ReportTable, Table, XKind
from .registry import register_format
from .table import HeaderLayout, UnitsOption, parse_number, read_numeric_table, split_unit
from .textfile import decode, first_content, head_lines, read_bytes, sniff_sep, split_line
from .units import lookup

_QUOTED = re.compile(r'"((?:[^"]|"")*)"')


def _csv_fields(line: str, sep: str = ",") -> list[str]:
    return split_line(line, sep, skipinitialspace=True)


def _is_numeric_row(line: str, sep: str) -> bool:
    fields = line.split() if sep == "ws" else line.split(sep)
    fields = [f for f in fields if f.strip()]
    if not fields:
        return False
    try:
        for f in fields:
            parse_number(f.replace(",", ".") if sep == ";" else f)
    except ValueError:
        return False
    return True


def _need_header(lines: list[str], path) -> int:
    i = first_content(lines, comments=False)
    if i < 0:
        raise ParseError("the file is empty", path, 1, hint="re-export it from the solver")
    return i


def _reader(layout_fn, splitter=split_unit, dimensionless_when_absent=False, name=""):
    def read(path: str | Path, units: UnitsOption = None, x_kind: XKind | None = None) -> Table:
        lines = head_lines(path)
        layout = layout_fn(lines, str(path))
        text = None
        if layout.data_start >= len(lines):      # header longer than the sniffed head
            text = decode(read_bytes(path), path)[0]
        return read_numeric_table(path, layout, name, splitter, units, x_kind,
                                  dimensionless_when_absent, text)
    return read


# --- STAR-CCM+ monitor and plot exports ---------------------------------------------------

def _starccm_sniff(lines: list[str]) -> float:
    i = first_content(lines, comments=False)
    if i < 0 or not lines[i].lstrip("\ufeff").startswith('"'):
        return 0.0
    fields = _csv_fields(lines[i])
    if len(fields) < 2 or fields[0].upper().startswith("ACCUMULATED TIMESTEP"):
        return 0.0
    if any(": " in f for f in fields) or fields[0] in ("Iteration", "Time Step"):
        return 0.9
    return 0.5 if '","' in lines[i] else 0.0


def _starccm_layout(lines: list[str], path: str) -> HeaderLayout:
    i = _need_header(lines, path)
    headers = tuple(_csv_fields(lines[i]))
    return HeaderLayout(headers, i + 1, i + 1, ",")


def _starccm_split(header: str) -> tuple[str, str | None]:
    # "<Monitor>: <Report> (<unit>)": split on the first ": " only (names hold colons);
    # the unit is the last parenthesised group; no group means a dimensionless quantity.
    return split_unit(header, "()")


# --- STAR-CCM+ report table written by user macros ----------------------------------------

_REPORT_HEADER = re.compile(r"(?i)^\s*report\s*name\s*,\s*value\s*,\s*unit")


def _report_sniff(lines: list[str]) -> float:
    i = first_content(lines, comments=False)
    return 1.0 if i >= 0 and _REPORT_HEADER.match(lines[i]) else 0.0


def read_report_table(path: str | Path, units: UnitsOption = None) -> ReportTable:
    text = decode(read_bytes(path), path)[0]
    lines = text.splitlines()
    i = _need_header(lines, path)
    if not _REPORT_HEADER.match(lines[i]):
        raise ParseError("expected the header 'Report Name, Value, Unit'", path, i + 1,
                         text=lines[i])
    entries = []
    for lineno, line in enumerate(lines[i + 1:], start=i + 2):
        if not line.strip():
            continue
        fields = [f.strip() for f in line.split(",")]
        while len(fields) > 3 and not fields[-1]:
            fields.pop()                          # the macro ends every row with ", "
        if len(fields) not in (2, 3):
            raise ParseError(f"{len(fields)} fields, expected name, value, unit", path,
                             lineno, text=line)
        try:
            value = parse_number(fields[1])
        except ValueError:
            raise ParseError(f"'{fields[1]}' is not a number", path, lineno, text=line,
                             hint="fix or delete the row") from None
        if not math.isfinite(value):
            raise ParseError(f"report '{fields[0][:40]}' is {fields[1][:20]}: the run diverged "
                             "or the export is damaged", path, lineno, text=line,
                             hint="re-run it, or leave the run out of the sweep")
        unit_text = fields[2] if len(fields) == 3 and fields[2] else None
        unit = lookup(unit_text) if unit_text else lookup("-")
        entries.append(ReportEntry(fields[0], value, unit_text, unit, lineno))
    if not entries:
        raise ParseError("the report table has no rows", path, i + 2)
    return ReportTable(str(path), "starccm-report", tuple(entries))


# --- ANSYS CFX: cfx5mondata CSV and CFD-Post exports --------------------------------------

def _mondata_header_index(lines: list[str]) -> int:
    for i, line in enumerate(lines[:8]):
        fields = _csv_fields(line)
        if fields and fields[0].strip().upper() == "ACCUMULATED TIMESTEP":
            return i
    return -1


def _mondata_sniff(lines: list[str]) -> float:
    return 1.0 if _mondata_header_index(lines) >= 0 else 0.0


def _mondata_layout(lines: list[str], path: str) -> HeaderLayout:
    i = _mondata_header_index(lines)
    if i < 0:
        raise ParseError("no 'ACCUMULATED TIMESTEP' header", path, 1)
    # csv handles the quoted "CATEGORY,name" headers and their doubled inner quotes
    return HeaderLayout(tuple(_csv_fields(lines[i])), i + 1, i + 1, ",")


def _mondata_split(header: str) -> tuple[str, str | None]:
    name, unit = split_unit(header, "[]")   # `cfx5mondata -units` appends " [unit]"
    return name, unit


def _post_sniff(lines: list[str]) -> float:
    i = first_content(lines, comments=False)
    if i >= 0 and lines[i].strip() == "[Name]":
        return 1.0
    return 0.8 if any(line.strip() == "[Data]" for line in lines[:50]) else 0.0


def _post_layout(lines: list[str], path: str) -> HeaderLayout:
    meta, name_lines, section = {}, [], None
    for i, line in enumerate(lines):
        s = line.strip()
        if s == "[Data]":
            j = i + 1
            while j < len(lines) and not lines[j].strip():
                j += 1
            if j >= len(lines):
                raise ParseError("no header after [Data]", path, i + 1)
            headers = tuple(f.strip() for f in lines[j].split(","))
            meta["name"] = " ".join(name_lines)
            return HeaderLayout(headers, j + 1, j + 1, ",", stop_at_section=True, meta=meta)
        if s.startswith("[") and s.endswith("]"):
            section = s
        elif s and section == "[Name]":
            name_lines.append(s)
    raise ParseError("no [Data] section in the first lines", path, 1,
                     hint="export the table from CFD-Post with its [Name]/[Data] preamble")


def _post_split(header: str) -> tuple[str, str | None]:
    return split_unit(header, "[]")


# --- ANSYS Fluent report files and legacy monitors ----------------------------------------

def _fluent_report_sniff(lines: list[str]) -> float:
    i = first_content(lines, comments=False)
    if i < 0 or len(lines) < i + 3 or not lines[i].strip().startswith('"'):
        return 0.0
    return 1.0 if lines[i + 2].strip().startswith('("') else 0.0


def _fluent_report_layout(lines: list[str], path: str) -> HeaderLayout:
    i = _need_header(lines, path)
    # line 2 is cosmetic and often truncated with "etc.."; line 3 is the full column list
    if len(lines) < i + 3 or not lines[i + 2].strip().startswith("("):
        raise ParseError("expected the parenthesised column list on the third line", path,
                         i + 3, hint="a Fluent report file starts with 3 header lines")
    names = tuple(m.replace('""', '"') for m in _QUOTED.findall(lines[i + 2]))
    if not names:
        raise ParseError("no column names in the parenthesised list", path, i + 3,
                         text=lines[i + 2])
    meta = {"report_file": lines[i].strip().strip('"')}
    return HeaderLayout(names, i + 3, i + 3, "ws", meta=meta)


def _fluent_legacy_sniff(lines: list[str]) -> float:
    i = first_content(lines, comments=False)
    if i < 0 or len(lines) < i + 3:
        return 0.0
    first, second = lines[i].strip(), lines[i + 1].strip()
    if not (first.startswith('"') and first.endswith('"') and second.startswith('"')):
        return 0.0
    if len(_QUOTED.findall(second)) >= 2 and _is_numeric_row(lines[i + 2], "ws"):
        return 0.9
    return 0.0


def _fluent_legacy_layout(lines: list[str], path: str) -> HeaderLayout:
    i = _need_header(lines, path)
    names = tuple(_QUOTED.findall(lines[i + 1])) if len(lines) > i + 1 else ()
    if len(names) < 2:
        raise ParseError("expected the quoted column names on the second line", path, i + 2)
    return HeaderLayout(names, i + 2, i + 2, "ws", meta={"title": lines[i].strip().strip('"')})


# --- plain sweep tables --------------------------------------------------------------------

def _plain_sniff(lines: list[str]) -> float:
    i = first_content(lines)
    if i < 0:
        return 0.0
    sep = sniff_sep(lines[i], whitespace="ws")
    if sep == "ws":
        return 0.0
    if i + 1 >= len(lines) or not lines[i + 1].strip():
        return 0.05                 # a header alone: let the reader say there is no data
    row = lines[i + 1].replace(",", ".") if sep == ";" else lines[i + 1]
    return 0.3 if _is_numeric_row(row, sep) else 0.0


def _plain_layout(lines: list[str], path: str) -> HeaderLayout:
    i = first_content(lines)
    if i < 0:
        raise ParseError("the file is empty", path, 1)
    sep = sniff_sep(lines[i], whitespace="ws")
    headers = tuple(f.strip().strip('"') for f in (_csv_fields(lines[i], sep)
                                                   if sep != "ws" else lines[i].split()))
    decimal = "."
    rows = [r for r in lines[i + 1:i + 50] if r.strip()]
    if sep == ";" and any("," in r for r in rows) and not any("." in r for r in rows):
        decimal = ","                 # European Excel: semicolons and decimal commas
    return HeaderLayout(headers, i + 1, i + 1, sep, decimal=decimal)


TABLE = "table"
register_format("starccm-csv", (".csv",), _reader(_starccm_layout, _starccm_split, True,
                                                  "starccm-csv"), _starccm_sniff,
                description="STAR-CCM+ monitor or XY-plot CSV export", family=TABLE)
register_format("starccm-report", (".csv",), read_report_table, _report_sniff,
                description="STAR-CCM+ report table 'Report Name, Value, Unit' (macro output)",
                family="report")
register_format("cfx-mondata", (".csv",), _reader(_mondata_layout, _mondata_split, False,
                                                  "cfx-mondata"), _mondata_sniff,
                description="ANSYS CFX cfx5mondata monitor CSV", family=TABLE)
register_format("cfx-post", (".csv",), _reader(_post_layout, _post_split, False, "cfx-post"),
                _post_sniff, description="ANSYS CFD-Post [Name]/[Data] table export",
                family=TABLE)
register_format("fluent-report", (".out",), _reader(_fluent_report_layout, partial(
    split_unit, brackets="()"), False, "fluent-report"), _fluent_report_sniff,
    description="ANSYS Fluent report file (.out, 3 header lines, no units)", family=TABLE)
register_format("fluent-legacy", (".txt", ""), _reader(_fluent_legacy_layout, partial(
    split_unit, brackets="()"), False, "fluent-legacy"), _fluent_legacy_sniff,
    description="ANSYS Fluent legacy force-monitor history (2 header lines, no units)",
    family=TABLE)
register_format("plain-table", (".csv", ".tsv", ".txt", ".dat"), _reader(
    _plain_layout, split_unit, False, "plain-table"), _plain_sniff,
    description="plain sweep table: a speed column and force or moment columns", family=TABLE)
