"""MCC ("Marine Craft Characteristics", ENSTA Bretagne) added-mass matrices, as pasted.

MCC documents no output format (shared reference ``cfd_exports.md`` §3), so the reader
accepts the two layouts engineers paste and tells them apart by their rows:

* a 6N x 6N block: whitespace, comma or semicolon separated (decimal commas only with
  semicolons), optional row and column labels, comment lines (``#``, ``%``, ``!``, ``//``),
  Fortran ``D`` exponents;
* an ``I J value`` list (1-based, missing off-diagonal entries are zero).

Nothing physical is assumed.  Units come from a comment or text line that states them
(``# kg / kg.m / kg.m^2``, ``Mass : kg, Inertia : kg · m2``, ``A/rho [m^3, m^4, m^5]``) or
from the ``units`` option; ``negative`` says the values are hydrodynamic derivatives
(X_udot < 0, as seed 002 eq. 11 prints them, Fossen's M_A = -[X_udot ...]); the axes and the
reference point are unknown unless given.
"""
from __future__ import annotations

import math
import re
from pathlib import Path
from typing import Literal

import numpy as np

from .errors import ConventionError, ParseError, UnitError
from .plausibility import LARGEST
from .matrix import (ADDED_MASS, FRAME_UNSTATED, FRAMES, POINT_UNSTATED, SI, SIGN_DERIVATIVE,
                     SIGN_POSITIVE, Matrix6, check_positive)
from .registry import register_format
from .table import parse_number
from .textfile import read_text

Units = Literal["si", "per-rho"]
#: the unit systems an MCC matrix may be in; ``per-rho`` values are A / rho and are
#: multiplied by rho [kg/m^3].
UNIT_SYSTEMS = {"si": "kg / kg.m / kg.m^2", "per-rho": "m^3 / m^4 / m^5 (A / rho)"}
_COMMENTS = ("#", "%", "!", "//")
_DENSITY = re.compile(r"(?i)kg\s*(?:/|\.|·|\*|\s)\s*m\s*(?:\^?\s*-\s*3|\^?\s*3|³)")
_SI = re.compile(r"(?i)\bkg\b")
_PER_RHO = re.compile(r"(?i)/\s*(?:rho|ρ)\b|\bm\s*\^?\s*3\b|m³|\bper[- ]rho\b")
_NONDIM = re.compile(r"(?i)\bnon-?dimensional|(?:rho|ρ)\s*\.?\s*L\s*\^?\s*k")
_INT = re.compile(r"[+-]?\d+")
_DOF = {name: k for k, names in enumerate((
    ("surge", "x", "u", "1"), ("sway", "y", "v", "2"), ("heave", "z", "w", "3"),
    ("roll", "k", "p", "4"), ("pitch", "m", "q", "5"), ("yaw", "n", "r", "6")))
    for name in names}


def _units_stated(text: str) -> str | None:
    s = _DENSITY.sub(" ", text)            # "rho = 1025 kg/m^3" states no matrix unit
    if _NONDIM.search(s):
        return "nondimensional"
    si, per = bool(_SI.search(s)), bool(_PER_RHO.search(s))
    return "ambiguous" if si and per else "si" if si else "per-rho" if per else None


def _code(line: str) -> tuple[str, str]:
    """Split a line into its data part and its comment."""
    s = line.strip()
    cut = min((i for i in (s.find(m) for m in _COMMENTS) if i >= 0), default=len(s))
    return s[:cut].strip(), s[cut:]


def _fields(code: str, sep: str | None, decimal: str) -> list[str]:
    fields = [f.strip() for f in (code.split(sep) if sep else code.split())]
    return [f.replace(",", ".") if decimal == "," else f for f in fields if f]


def _is_row(fields: list[str]) -> bool:
    numeric = [_is_number(f) for f in fields]
    return sum(numeric) >= 3 and all(numeric[1:])


def _layout(codes: list[str]) -> tuple[str | None, str]:
    """The separator that makes the most rows (ties: ';', ',', white space) and the
    decimal mark (a comma only with semicolons and no point anywhere)."""
    best, count = (None, "."), -1
    for sep in (";", ",", None):
        decimal = "," if sep == ";" and not any("." in c for c in codes) else "."
        n = sum(_is_row(_fields(c, sep, decimal)) for c in codes)
        if n > count:
            best, count = (sep, decimal), n
    return best


def _scan(lines: list[str]):
    """(rows, text lines, unit statements): rows are (line, label or None, numeric tokens),
    text lines (line, fields), statements (line, unit system)."""
    coded = [(n, *_code(line)) for n, line in enumerate(lines, start=1)]
    sep, decimal = _layout([c for _, c, _ in coded if c])
    rows, texts, units = [], [], []
    for n, code, comment in coded:
        fields = _fields(code, sep, decimal)
        row = _is_row(fields)
        if row:
            label = None if _is_number(fields[0]) else fields[0]
            rows.append((n, label, fields[1:] if label else fields))
        elif code:
            texts.append((n, fields))
        for part in (comment, "" if row else code):
            stated = _units_stated(part) if part else None
            if stated:
                units.append((n, stated))
    return rows, texts, units


def _is_number(tok: str) -> bool:
    try:
        parse_number(tok)
    except ValueError:
        return False
    return bool(tok)


def _value(tok: str, path: str, line: int, text: str) -> float:
    v = parse_number(tok)
    if not math.isfinite(v) or abs(v) > LARGEST:
        raise ParseError(f"'{tok[:20]}' is not a finite number of a plausible size", path, line,
                         text=text,
                         hint="the computation failed for this entry; re-run MCC or repair it")
    return v


def _check_labels(names, path, line, what):
    idx = [_DOF.get(str(x).strip().strip('"').lower()) for x in names]
    if all(i is not None for i in idx) and idx != [k % 6 for k in range(len(idx))]:
        raise ParseError(f"the {what} labels are in the order {', '.join(names)}, not "
                         "surge, sway, heave, roll, pitch, yaw", path, line,
                         hint="reorder the matrix to the standard DOF order")


def _block(rows, texts, path, text_of):
    if len(rows) >= 2 and all(r[1] is None for r in rows) and \
            [t for t in rows[0][2]] == [str(k) for k in range(1, len(rows[0][2]) + 1)] and \
            len(rows) == len(rows[0][2]) + 1:          # a numeric column-label row 1 2 ... n
        rows = rows[1:]
    if all(r[1] is None for r in rows) and all(
            len(r[2]) == len(rows[0][2]) and r[2][0] == str(k + 1) for k, r in enumerate(rows)) \
            and len(rows) == len(rows[0][2]) - 1:      # numeric row labels
        rows = [(n, t[0], t[1:]) for n, _, t in rows]
    n = len(rows[0][2])
    for line, _, toks in rows:
        if len(toks) != n:
            raise ParseError(f"{len(toks)} values where the first row has {n}", path, line,
                             text=text_of(line), hint="repair the row (a 6x6 block has 6 "
                                                      "numbers a row)")
    if len(rows) != n:
        line = rows[min(n, len(rows) - 1)][0]
        raise ParseError(f"the block is not square: {len(rows)} rows of {n} values", path,
                         line, text=text_of(line),
                         hint="paste the whole 6x6 (6N x 6N) matrix, one row a line")
    labels = [r[1] for r in rows if r[1] is not None]
    if labels:
        _check_labels(labels, path, rows[0][0], "row")
    head = [t for t in texts if t[0] < rows[0][0]]
    if head and len(head[-1][1]) in (n, n + 1):
        _check_labels(head[-1][1][-n:], path, head[-1][0], "column")
    values = np.array([[_value(t, path, line, text_of(line)) for t in toks]
                       for line, _, toks in rows])
    lines = np.repeat(np.array([r[0] for r in rows])[:, None], n, axis=1)
    return values, lines, np.ones((n, n), bool)


MAX_DOF = 600       # 100 bodies: a larger index is a damaged row, not a matrix to allocate


def _list(rows, path, text_of, n_dof):
    entries = {}
    for line, _, (ti, tj, tv) in rows:
        i, j = (int(t) if len(t) < 8 else MAX_DOF + 1 for t in (ti, tj))
        if min(i, j) < 1 or max(i, j) > (n_dof or MAX_DOF):
            raise ParseError(f"index ({ti[:12]},{tj[:12]}) is outside 1 ... "
                             f"{n_dof or '6N (N <= 100)'}",
                             path, line,
                             text=text_of(line), hint="indices are 1-based DOF numbers")
        if (i, j) in entries:
            raise ParseError(f"({i},{j}) is given twice (first at line {entries[(i, j)][1]})",
                             path, line, text=text_of(line), hint="delete one of the rows")
        entries[(i, j)] = (_value(tv, path, line, text_of(line)), line)
    n = n_dof or 6 * math.ceil(max(max(k) for k in entries) / 6)
    values, lines = np.zeros((n, n)), np.zeros((n, n), np.int64)
    for (i, j), (v, line) in entries.items():
        values[i - 1, j - 1], lines[i - 1, j - 1] = v, line
    for k in range(n):
        if not lines[k, k]:
            raise ParseError(f"the list has no diagonal entry ({k + 1},{k + 1})", path,
                             int(lines.max()), hint="every DOF needs its diagonal added mass")
    return values, lines, lines > 0


def _is_list(rows) -> bool:
    return all(r[1] is None and len(r[2]) == 3 and _INT.fullmatch(r[2][0])
               and _INT.fullmatch(r[2][1]) for r in rows)


def read_mcc(path: str | Path, *, units: Units | None = None, negative: bool = False,
             rho: float | None = None, bodies: int | None = None,
             frame: str = FRAME_UNSTATED, reference_point: str = POINT_UNSTATED) -> Matrix6:
    """Read an MCC added-mass matrix (6N x 6N block or ``I J value`` list, sniffed).

    Parameters
    ----------
    path : str or Path
        The pasted matrix.
    units : {"si", "per-rho"}, optional
        ``si``: kg, kg.m, kg.m^2; ``per-rho``: A / rho [m^3, m^4, m^5], multiplied by
        ``rho``.  Required unless the file states its units, and must agree with them.
    negative : bool
        The values are hydrodynamic derivatives (X_udot < 0): M_A = -values
        (Fossen 2021, M_A = -[X_udot ...]; seed 002 eq. 11).
    rho : float, optional
        Water density [kg/m^3], needed for ``per-rho``.
    bodies : int, optional
        Number of bodies N (indices up to 6N) when known.
    frame, reference_point : str
        What the user knows of the axes and the point, which MCC does not write:
        :data:`~.matrix.FOSSEN_BODY`, :data:`~.matrix.WAMIT_ZUP` or unstated.

    Returns
    -------
    Matrix6
        Positive added mass in SI units [kg, kg.m, kg.m^2], ``sign_in_file`` saying
        which form the file held.
    """
    path = str(path)
    raw = read_text(path).splitlines()
    rows, texts, stated = _scan(raw)
    text_of = lambda n: raw[n - 1]                       # noqa: E731
    if frame not in FRAMES:
        raise ConventionError(f"frame '{frame}' is not one of {', '.join(FRAMES)}", path)
    if not rows:
        raise ParseError("no matrix rows in the file", path, max(len(raw), 1),
                         hint="paste the 6x6 block or the 'I J value' list")
    late = next((t for t in texts if rows[0][0] < t[0] < rows[-1][0]), None)
    if late is not None:                # text after the last row is a note, and allowed
        raise ParseError("text inside the matrix", path, late[0], text=text_of(late[0]),
                         hint="comment it out with '#' or delete it")
    n_dof = None if bodies is None else 6 * int(bodies)
    layout = "list" if _is_list(rows) else "block"
    values, lines, present = (_list(rows, path, text_of, n_dof) if layout == "list"
                              else _block(rows, texts, path, text_of))
    if values.shape[0] % 6 or (n_dof and values.shape[0] != n_dof):
        raise ParseError(f"a {values.shape[0]}x{values.shape[0]} matrix: an added-mass "
                         f"matrix is 6N x 6N{f' (N = {bodies})' if bodies else ''}", path,
                         rows[-1][0], hint="paste the whole matrix")
    system, source = _resolve_units(path, units, stated, rows[0][0])
    prov = {"layout": layout, "units": f"{UNIT_SYSTEMS[system]} ({source})"}
    if system == "per-rho":
        if rho is None:
            raise ConventionError("the values are density-normalised (A / rho) and rho is "
                                  "unknown", path, hint="give rho=1025 [kg/m^3] (CLI --rho)")
        values = values * check_positive(rho, "rho", path, "give rho in kg/m^3")
        prov["rho"] = f"{float(rho)} kg/m^3 (user)"
    if negative:
        values = 0.0 - values          # 0.0 - x, not -x: no negative zeros
    _check_sign(path, values, lines, negative)
    return Matrix6(values, ADDED_MASS, frame, reference_point, SI, path, "mcc", lines,
                   present, None, SIGN_POSITIVE, SIGN_DERIVATIVE if negative else SIGN_POSITIVE,
                   prov)


def _resolve_units(path, units, stated, first_line) -> tuple[str, str]:
    for line, s in stated:
        if s in ("ambiguous", "nondimensional"):
            raise UnitError(f"the units stated here are {s}", path, line,
                            hint="state one of " + "; ".join(UNIT_SYSTEMS.values()) +
                                 " (nondimensional WAMIT data: use the wamit-1 format)")
    systems = {s for _, s in stated}
    if len(systems) > 1:
        raise UnitError("the file states two different unit systems", path, stated[-1][0],
                        hint="keep one units line")
    if units is not None and units not in UNIT_SYSTEMS:
        raise UnitError(f"units '{units}' is not one of {', '.join(UNIT_SYSTEMS)}", path)
    if systems and units is not None and units not in systems:
        raise UnitError(f"the file states {UNIT_SYSTEMS[systems.pop()]} but units='{units}'",
                        path, stated[0][0], hint="drop the option or fix the file's units line")
    if systems:
        return systems.pop(), f"{path}:{stated[0][0]}"
    if units is None:
        raise UnitError("the units of the matrix are unknown: the file states none", path,
                        first_line, hint="add a line '# kg / kg.m / kg.m^2' or give units='si'"
                                         " (or units='per-rho' with rho=...); never assumed")
    return units, "user"


def _check_sign(path, values, lines, negative) -> None:
    diag = np.diag(values)
    tol = 1e-6 * float(np.max(np.abs(diag))) if diag.size else 0.0
    for k in np.nonzero(diag < -tol)[0][:1]:
        written = -diag[k] if negative else diag[k]
        hint = ("drop negative: the file already holds positive added mass" if negative else
                "if the file holds hydrodynamic derivatives (X_udot < 0, 'M_A = -[...]'), "
                "pass negative=True (CLI --negative)")
        raise ConventionError(f"diagonal entry ({k + 1},{k + 1}) = {written:g} gives a "
                              f"negative added mass {diag[k]:g}", path, int(lines[k, k]),
                              hint=hint)


def _sniff(lines: list[str]) -> float:
    rows, texts, stated = _scan(lines)
    if len(rows) < 6 or any(rows[0][0] < t[0] < rows[-1][0] for t in texts):
        return 0.0
    bonus = 0.2 if any(s in ("si", "per-rho") for _, s in stated) else 0.0
    if _is_list(rows):
        return 0.4 + bonus
    widths = {len(r[2]) for r in rows}
    n = widths.pop() if len(widths) == 1 else 0
    labels_only = all(all(f.strip('"').lower() in _DOF for f in t[1][-n:]) for t in texts)
    square = len(rows) in (n, n + 1)
    return 0.5 + bonus if n and n % 6 == 0 and square and labels_only else 0.0


register_format("mcc", (".mcc", ".txt"), read_mcc, _sniff, family="added-mass",
                description="MCC added-mass matrix (6N x 6N block or 'I J value' list)")
