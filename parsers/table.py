"""The one numeric-table reader behind every CFD export dialect.

A dialect (``dialects.py``) only says where the header is, how to split it into names and
units, and how fields are delimited.  Everything else is shared: the fast path through
pandas' C parser, the line-by-line re-scan that names ``path:line`` when the fast path
fails or looks wrong, number syntax (Java ``E`` exponents, Fortran ``D`` exponents,
``Infinity``/``NaN``), unit resolution and classification of the x column.
"""
from __future__ import annotations

import re
import warnings
from dataclasses import dataclass, field
from pathlib import Path
from typing import Callable, Mapping

import numpy as np

from .errors import ParseError, UnitError
from .records import Column, Table, XKind
from .textfile import decode, ends_with_newline, read_bytes
from .units import Unit, lookup

UnitsOption = Mapping[str, str] | str | None
SI_ASSUMED = Unit("SI", None, 1.0)  # type: ignore[arg-type]  # dimension taken from use

_NUMBER_FIXES = {"infinity": "inf", "+infinity": "inf", "-infinity": "-inf", "nan": "nan",
                 "-nan": "nan", "+nan": "nan", "inf": "inf", "-inf": "-inf", "+inf": "inf",
                 "1.#inf": "inf", "-1.#inf": "-inf", "1.#qnan": "nan", "-1.#ind": "nan"}


@dataclass(frozen=True)
class HeaderLayout:
    """Where a dialect found the header and how its data rows are written."""
    headers: tuple[str, ...]
    header_line: int                  # 1-based file line of the column names
    data_start: int                   # 0-based index of the first line after the header
    sep: str                          # ",", ";", "\t" or "ws" (runs of white space)
    decimal: str = "."
    trailing_sep: bool = False        # every row ends with the delimiter
    stop_at_section: bool = False     # data ends at a blank line or a "[Section]" line
    meta: Mapping[str, str] = field(default_factory=dict)


def parse_number(field_text: str) -> float:
    """One numeric field: ``1.0E-4``, ``0.1234D+02``, ``Infinity``, ``NaN``; empty → NaN."""
    s = field_text.strip()
    if not s:
        return float("nan")
    fixed = _NUMBER_FIXES.get(s.lower())
    if fixed is not None:
        return float(fixed)
    if "d" in s or "D" in s:
        s = re.sub(r"(?<=[0-9.])[dD](?=[+-]?[0-9])", "e", s)
    if "_" in s:                     # float() accepts 1_000; a CFD export never means that
        raise ValueError(s)
    return float(s)


def split_unit(header: str, brackets: str = "()[]") -> tuple[str, str | None]:
    """Split ``"Drag Monitor: Drag Monitor (N)"`` into name and unit text (last group).

    Only a bracket group at the very end counts as the unit, so ``Direction [1,0,0] (m)``
    keeps its ``[1,0,0]`` in the name.
    """
    h = header.strip()
    for open_, close in zip(brackets[::2], brackets[1::2]):
        if h.endswith(close):
            depth, i = 0, len(h) - 1
            while i >= 0:
                if h[i] == close:
                    depth += 1
                elif h[i] == open_:
                    depth -= 1
                    if depth == 0:
                        break
                i -= 1
            if i > 0 or (i == 0 and len(h) > 2):
                name, unit = h[:i].strip(), h[i + 1:-1].strip()
                if name:
                    return name, unit
    return h, None


_ITERATION = re.compile(r"(?i)^(iteration|iterations|iter|accumulated\s+time\s*step|"
                        r"outer\s+iteration|step|n)$")
_TIME_STEP = re.compile(r"(?i)^(time\s*step|timestep|time-step)$")
_TIME = re.compile(r"(?i)(physical\s+time|flow[\s-]*time|^time$|^t$|^zeit$|^temps$|"
                   r"^tiempo$|^tempo$|^время$|^时间$|^時間$|^시간$|^solution\s+time$)")
_ANGULAR = re.compile(r"(?i)(angular|yaw\s*rate|roll\s*rate|pitch\s*rate|rotation\s*rate|"
                      r"omega|^rate$|^[pqr]$)")
_SPEED = re.compile(r"(?i)(speed|velocity|^u$|^v$|^w$|^vel)")


def classify_x(column: Column, path: str, line: int) -> XKind:
    """What the first column holds: an iteration, time step, time, speed or angular rate."""
    dim = column.dimension
    if dim == "time":
        return "time"
    if dim == "velocity":
        return "speed"
    if dim == "angular_velocity":
        return "angular_rate"
    if dim == "length":
        return "position"
    name = column.name.strip()
    last = name.split(": ")[-1].strip()
    if _TIME_STEP.search(last):
        return "time_step"
    if _ITERATION.search(last):
        return "iteration"
    if _TIME.search(name):
        return "time"
    if _ANGULAR.search(name):
        return "angular_rate"
    if _SPEED.search(name):
        return "speed"
    raise ParseError(f"cannot tell what the first column '{column.header}' holds "
                     "(not an iteration, time, speed or angular rate)", path, line,
                     hint="rename it (e.g. 'Iteration', 'speed (m/s)') or give --x-kind")


def _resolve_unit(unit_text: str | None, override: str | None, units: UnitsOption,
                  dimensionless_when_absent: bool):
    if override is not None:
        if str(override).lower() == "si":
            return SI_ASSUMED, override, "si-assumed"
        return lookup(override), override, "user"
    if unit_text is not None:
        return lookup(unit_text), unit_text, "file"
    default = units.get("*") if isinstance(units, Mapping) else units
    if isinstance(default, str) and default.lower() == "si":
        return SI_ASSUMED, None, "si-assumed"
    if dimensionless_when_absent:
        return lookup("-"), None, "file-dimensionless"
    return None, None, "none"


def _overrides(names: list[str], headers, units: UnitsOption, path: str, line: int) -> dict:
    """Which column each ``--units`` key names: its exact name or header, else the one
    column (not the x column) whose header contains it.  A key that names nothing here is
    left unused (one option may serve several files)."""
    if not isinstance(units, Mapping):
        return {}
    out: dict[int, str] = {}
    for key, value in units.items():
        if key == "*":
            continue
        exact = [i for i, (n, h) in enumerate(zip(names, headers)) if key in (n, h)]
        hits = exact or [i for i, h in enumerate(headers) if i > 0 and key.lower() in h.lower()]
        if len(hits) > 1:
            raise UnitError(f"--units key '{key}' matches several columns "
                            f"({', '.join(headers[i] for i in hits)})", path, line,
                            hint="give the column's full name")
        if hits and hits[0] not in out:
            out[hits[0]] = value
    return out


def build_columns(headers, data: np.ndarray, splitter: Callable[[str], tuple[str, str | None]],
                  units: UnitsOption, dimensionless_when_absent: bool, path: str,
                  header_line: int) -> tuple[Column, ...]:
    """Columns from ``data`` of shape (n_columns, n_rows), units resolved."""
    cols = []
    split = [splitter(h) for h in headers]
    overrides = _overrides([n for n, _ in split], list(headers), units, path, header_line)
    for i, (header, (name, unit_text)) in enumerate(zip(headers, split)):
        # an x column without a unit is never silently dimensionless (a localised "时间")
        unit, text, source = _resolve_unit(unit_text, overrides.get(i), units,
                                           dimensionless_when_absent and i > 0)
        if source == "user" and unit is None:
            raise UnitError(f"--units gives '{text}' for column '{name}', an unknown unit",
                            path, header_line)
        cols.append(Column(i, header, name, text, unit, source, data[i], header_line))
    return tuple(cols)


def read_numeric_table(path: str | Path, layout: HeaderLayout, format_name: str,
                       splitter: Callable[[str], tuple[str, str | None]],
                       units: UnitsOption = None, x_kind: XKind | None = None,
                       dimensionless_when_absent: bool = False, text: str | None = None,
                       ) -> Table:
    """Read the data rows below a header into a :class:`Table`."""
    path = str(path)
    n = len(layout.headers)
    data, lines = None, None
    if not layout.stop_at_section and not layout.trailing_sep and layout.decimal == ".":
        data, lines = _fast_path(path, layout, n)
    if data is None:
        if text is None:
            text = decode(read_bytes(path), path)[0]
        data, lines = _scan(path, text, layout, n)
    if len(lines) == 0:
        raise ParseError("the header has no data rows below it", path, layout.header_line + 1,
                         hint="the run may not have started writing; re-export it")
    # one contiguous, read-only array per column: the records keep views, not copies
    by_column = np.ascontiguousarray(data.T)
    by_column.setflags(write=False)
    lines = np.asarray(lines, dtype=np.int64)
    lines.setflags(write=False)
    columns = build_columns(layout.headers, by_column, splitter, units,
                            dimensionless_when_absent, path, layout.header_line)
    kind = x_kind or classify_x(columns[0], path, layout.header_line)
    return Table(path, format_name, columns, lines, layout.header_line, kind, dict(layout.meta))


def _fast_path(path: str, layout: HeaderLayout, n: int):
    """pandas' C parser with its default float converter; ``None`` when anything looks off,
    so that the re-scan decides.

    Numbers: pandas 3's converter is correctly rounded, as ``float()`` is (which the re-scan
    uses).  pandas 2's default is not for long numbers: numbers of up to about 6 significant
    digits (what an experiment prints) come out identical, CFD's 15–17-digit ones may differ
    from ``float()`` in the last bits, at most 1e-12 relative (measured: 9.9e-13 worst on
    600,000 random doubles; ``tests/test_parsers_contract.py`` holds it to 2e-12).  That is
    nine orders below any drag measurement and below the goldens' tolerance; the exact
    readers available with pandas 2 (its round-trip converter, ``numpy.loadtxt``) cost 2.3–4.4x
    this one on a million rows, so they are not used.
    Blank lines are kept as rows (``skip_blank_lines=False``) so that row i is file line
    ``data_start + 1 + i``; a blank line, a short (truncated) row or a literal NaN shows up
    as NaN, an extra field as a ParserWarning: each sends the file to the line-by-line
    re-scan, which names the line.
    """
    import pandas as pd
    if _extra_fields(path, layout, n):
        return None, None
    try:
        with warnings.catch_warnings():
            # a row with more fields than the header: pandas drops the extra with a
            # ParserWarning under index_col=False; as an error it sends us to the re-scan
            warnings.simplefilter("error", pd.errors.ParserWarning)
            frame = pd.read_csv(path, sep=r"\s+" if layout.sep == "ws" else layout.sep,
                                header=None, skiprows=layout.data_start, dtype=np.float64,
                                engine="c", encoding="utf-8", skip_blank_lines=False,
                                names=range(n), index_col=False)
    except Exception:            # any failure: the line-by-line scan gives the real cause
        return None, None
    data = frame.to_numpy(dtype=np.float64, copy=False)
    if data.shape[1] != n or np.isnan(data).any():
        return None, None
    lines = np.arange(layout.data_start + 1, layout.data_start + 1 + data.shape[0])
    return data, lines


def _extra_fields(path: str, layout: HeaderLayout, n: int) -> bool:
    """Whether the first data row holds more delimiters than ``n`` columns allow.

    pandas' C parser sizes its columns from the first row: one of 10^5 extra fields there
    costs it seconds to minutes before it warns, which the re-scan refuses at once, naming
    the line.  A long row further down fails fast inside pandas ("Expected n fields"), so
    only the first row is counted — reading the whole file again would cost a third of the
    parse."""
    if layout.sep == "ws" or len(layout.sep) != 1:
        return False
    limit = 1 << 20
    try:
        with open(path, "rb") as fh:
            for _ in range(layout.data_start):
                if not fh.readline(limit).endswith(b"\n"):
                    return False
            row = fh.readline(limit)
    except OSError:
        return True
    return len(row) >= limit or row.count(layout.sep.encode()) > n - 1


def _split(line: str, layout: HeaderLayout) -> list[str]:
    if layout.sep == "ws":
        return line.split()
    if '"' in line:
        import csv
        try:
            return next(csv.reader([line], delimiter=layout.sep))
        except csv.Error:       # a field beyond csv's size limit: the caller names the line
            pass
    return line.split(layout.sep)


def _scan(path: str, text: str, layout: HeaderLayout, n: int):
    rows, lines = [], []
    all_lines = text.splitlines()
    last_index = len(all_lines) - 1
    while last_index >= 0 and not all_lines[last_index].strip():
        last_index -= 1
    for index in range(layout.data_start, last_index + 1):
        line = all_lines[index]
        lineno = index + 1
        stripped = line.strip()
        if not stripped:
            if layout.stop_at_section:
                break
            continue
        if layout.stop_at_section and stripped.startswith("["):
            break
        fields = _split(line, layout)
        if layout.trailing_sep and fields and not fields[-1].strip():
            fields = fields[:-1]
        cut = index == last_index and not ends_with_newline(text)
        if cut and len(fields) == n and not fields[-1].strip() and layout.sep != "ws":
            raise ParseError("the last line is truncated (its last field is empty and the "
                             "file has no final newline)", path, lineno, text=line,
                             hint="the solver was probably still writing; delete the line or "
                                  "re-export the file")
        if len(fields) != n:
            if len(fields) < n and cut:
                raise ParseError(f"the last line is truncated ({len(fields)} of {n} fields, "
                                 "no final newline)", path, lineno, text=line,
                                 hint="the solver was probably still writing; delete the "
                                      "line or re-export the file")
            raise ParseError(f"{len(fields)} fields where the header has {n}", path, lineno,
                             text=line, hint="check the delimiter or repair the row")
        values = []
        for j, f in enumerate(fields):
            if layout.decimal == ",":
                f = f.replace(",", ".")
            try:
                values.append(parse_number(f))
            except ValueError:
                raise ParseError(f"column {j + 1} ('{layout.headers[j]}'): '{f.strip()}' is "
                                 "not a number", path, lineno, text=line,
                                 hint="fix or delete the row, or re-export the file") from None
        rows.append(values)
        lines.append(lineno)
    data = np.array(rows, dtype=float).reshape(len(rows), n)
    return data, np.array(lines, dtype=np.int64)
