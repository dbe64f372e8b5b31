"""WAMIT files: ``.1`` added mass and damping (reader and writer); the ``.out`` run summary,
``.hst`` hydrostatics and low-order ``.gdf`` geometry live in ``wamit_files.py`` and are
re-exported here.

Format facts and reader rules are those of the shared reference ``wamit.md`` (§2.1 ``.1``,
§2.3 ``.hst``, §2.4 ``.out``, §2.5 ``.gdf``, §4 "Derived parser rules"); the
nondimensionalisation (§3) is :data:`auvmodel.parsers.matrix.SCALING`.  Records keep
WAMIT's axes (:data:`~.matrix.WAMIT_ZUP`, z up) and origin (XBODY): the change to Fossen's
frame belongs to the pipeline.  rho and ULEN are never defaulted (bemio and WEC-Sim default
rho to 1000 and ignore L, wrongly whenever L != 1).
"""
from __future__ import annotations

import math
import re
from pathlib import Path
from typing import Literal, Sequence

import numpy as np

from .errors import ConventionError, ParseError
from .matrix import NONDIMENSIONAL, PER_INFINITE_FREQUENCY, PER_ZERO_FREQUENCY
from .registry import register_format
from .table import parse_number
from .textfile import numbered_lines, read_text
from .wamit_records import Block, HydroCoefficients

Column1 = Literal["period", "frequency"]
Limit = Literal["zero", "infinite"]
from .wamit_common import NUM, _index, _number, _rows_after_header


def _omega(x: float, column1: Column1) -> float:
    if x < 0.0:                     # any negative PER: zero frequency (wamit.md §2.1)
        return 0.0
    if x == PER_INFINITE_FREQUENCY:
        return math.inf
    return 2.0 * math.pi / x if column1 == "period" else x


Row = tuple[float, int, int, float, "float | None", int]     # omega, I, J, A, B, line


def _rows_1(path: str, text: str, column1: Column1, n_dof: int | None):
    rows: list[Row] = []
    header = None
    for lineno, line in numbered_lines(text):
        tokens = line.split()
        if not tokens:
            continue
        if not rows and header is None:
            try:
                parse_number(tokens[0])
            except ValueError:      # NUMHDR text header (wamit.md §4 rule 1)
                header = line.strip()
                continue
        per = _number(tokens[0], "PER", path, lineno, line)
        need = 4 if per <= 0 else 5
        if len(tokens) != need and not (need == 4 and len(tokens) == 5):
            what = "limit row (PER <= 0) has 4 (PER I J A)" if need == 4 else \
                "period row has 5 (PER I J A B)"
            raise ParseError(f"{len(tokens)} fields where a {what}", path, lineno, text=line,
                             hint="repair the row or re-export the file")
        i = _index(tokens[1], "I", n_dof, path, lineno, line)
        j = _index(tokens[2], "J", n_dof, path, lineno, line)
        a = _number(tokens[3], "A", path, lineno, line)
        b = _number(tokens[4], "B", path, lineno, line) if len(tokens) == 5 else None
        rows.append((_omega(per, column1), i, j, a, b, lineno))
    return rows, header


def _check_diagonal(path: str, blk: Block) -> None:
    n = blk.present.shape[0]
    for k in np.nonzero(~np.diag(blk.present))[0][:1]:
        ii, jj = np.nonzero(blk.present)
        after = blk.lines[ii, jj][(ii > k) | ((ii == k) & (jj > k))]
        line = int(after.min()) if after.size else int(blk.lines.max())
        body = k // 6 + 1
        raise ParseError(
            f"the {blk.label()} block has no diagonal entry A({k + 1},{k + 1}) (body {body} "
            f"of {n // 6}, modes {6 * body - 5}-{6 * body})", path, line,
            hint="WAMIT writes the diagonal of every solved mode: check IMODE in the POT "
                 "file and the bodies option, or repair the file")


def assemble(path: str, fmt: str, rows: list[Row], *, n_dof: int | None = None,
             require: Sequence[Limit] = (), column1: Column1 = "period",
             header: str | None = None, text: Sequence[str] | None = None
             ) -> HydroCoefficients:
    """Nondimensional coefficients from ``(omega, I, J, A, B, line)`` rows, any order.

    Entries not written are zero with ``present`` False; a repeated (period, I, J) and a
    diagonal entry missing from a block are errors naming the line (quoted from ``text``,
    the file's lines, when given).
    """
    if not rows:
        raise ParseError("no coefficient rows ('PER I J A [B]')", path, 1,
                         hint="is this a WAMIT .1 file? re-export it")
    n = n_dof or 6 * math.ceil(max(max(r[1], r[2]) for r in rows) / 6)
    groups: dict[float, list[Row]] = {}
    for r in rows:
        groups.setdefault(r[0], []).append(r)
    blocks = []
    for omega, rs in groups.items():
        a, b = np.zeros((n, n)), np.zeros((n, n))
        present, lines = np.zeros((n, n), bool), np.zeros((n, n), np.int64)
        with_b = all(r[4] is not None for r in rs)
        for _, i, j, av, bv, ln in rs:
            if not (1 <= i <= n and 1 <= j <= n):     # rows of a .out's table, unchecked
                raise ParseError(f"({i},{j}) is beyond mode {n} of {n // 6} "
                                 f"bod{'y' if n == 6 else 'ies'}", path, ln,
                                 text=text[ln - 1] if text else None,
                                 hint="repair the row (modes are 1 ... 6N)")
            if present[i - 1, j - 1]:
                label = Block(omega, a, None, present, lines).label()
                raise ParseError(f"({i},{j}) is given twice in the {label} block (first at "
                                 f"line {lines[i - 1, j - 1]})", path, ln,
                                 text=text[ln - 1] if text else None,
                                 hint="delete one of the rows (two runs pasted together?)")
            present[i - 1, j - 1], lines[i - 1, j - 1], a[i - 1, j - 1] = True, ln, av
            b[i - 1, j - 1] = bv if bv is not None else 0.0
        blk = Block(omega, a, b if with_b else None, present, lines)
        _check_diagonal(path, blk)
        blocks.append(blk)
    rec = HydroCoefficients(path, fmt, n, NONDIMENSIONAL, None, None, (), column1=column1,
                            header=header)._with_blocks(tuple(blocks))
    wanted = ("zero", "infinite") if require == "both" else (
        (require,) if isinstance(require, str) else tuple(require))
    for limit in wanted:
        if getattr(rec, limit) is None:
            per = "PER = -1 (zero-frequency" if limit == "zero" else "PER = 0 (infinite-frequency"
            raise ParseError(f"the file has no {per} limit) block, which was asked for", path,
                             max(r[5] for r in rows),
                             hint=f"add {per.split(' (')[0]} to the POT period list and "
                                  "re-run WAMIT, or do not require that limit")
    return rec


def _physical(path, rho, length, out, gdf, bodies, need: bool):
    """rho [kg/m^3], ULEN [m], number of bodies, their provenance and the ``.out`` record:
    the user's values, else those of the run's ``.out``/``.gdf``; disagreements are errors."""
    prov = {k: "user" for k, v in (("rho", rho), ("length", length)) if v is not None}
    sources, run = [], None
    if out is not None:
        run = read_wamit_out(out)
        sources.append((run.rho, run.length, run.n_bodies, run.path, run.lines))
        if run.rho is None and rho is None and need:
            raise ConventionError(
                "the water density is unknown: this .out prints no 'Water density' (WAMIT "
                "prints it only when the FRC file gives RHO)", run.path, run.lines.get("depth"),
                hint="give it: rho=1025 [kg/m^3] (CLI --rho 1025)")
    if gdf is not None:
        mesh = read_wamit_gdf(gdf)
        sources.append((None, mesh.ulen, None, mesh.path, {"length": 2}))
    for s_rho, s_len, s_bodies, s_path, s_lines in sources:
        for key, mine, theirs in (("rho", rho, s_rho), ("length", length, s_len),
                                  ("bodies", bodies, s_bodies)):
            if theirs is None:
                continue
            if mine is not None and not math.isclose(float(mine), theirs, rel_tol=1e-6):
                raise ConventionError(f"{key} = {mine} disagrees with {theirs} in {s_path}",
                                      s_path, s_lines.get(key), hint="drop one of them")
            if mine is None and key != "bodies":
                prov[key] = f"{s_path}:{s_lines.get(key)}"
        rho = rho if rho is not None else s_rho
        length = length if length is not None else s_len
        bodies = bodies if bodies is not None else s_bodies
    return rho, length, bodies, prov, run


def read_wamit_1(path: str | Path, *, rho: float | None = None, length: float | None = None,
                 out: str | Path | None = None, gdf: str | Path | None = None,
                 column1: Column1 = "period", bodies: int | None = None,
                 require: Sequence[Limit] | Literal["both"] = (),
                 nondimensional: bool = False) -> HydroCoefficients:
    """Read a WAMIT ``.1`` file (rows ``PER I J Abar [Bbar]``, wamit.md §2.1).

    Parameters
    ----------
    path : str or Path
        The ``.1`` file; a NUMHDR text header, CRLF, blank lines, tabs and Fortran ``D``
        exponents are accepted, blocks may come in any order and omit entries.
    rho : float, optional
        Water density [kg/m^3]; else taken from ``out`` when it prints it, else refused.
    length : float, optional
        ULEN [m]; else from ``out`` ("Length scale") or ``gdf`` (line 2), else refused.
    out, gdf : str or Path, optional
        The run's ``.out`` (rho, ULEN, number of bodies) and geometry (ULEN).
    column1 : {"period", "frequency"}
        What column 1 holds: period [s] (IPEROUT = 1, the default) or frequency [rad/s]
        (IPEROUT = 2).  PER < 0 and PER = 0 are the two limits either way.
    bodies : int, optional
        Number of bodies N (I, J <= 6N); else from ``out``, else ceil(max(I, J) / 6).
    require : {"zero", "infinite", "both"} or sequence, optional
        Refuse a file without that limit block.
    nondimensional : bool
        Return the file's numbers without redimensionalising (no rho or ULEN needed).

    Returns
    -------
    HydroCoefficients
        SI coefficients (:meth:`~.wamit_records.HydroCoefficients.dimensional`): A = rho L^k Abar,
        B = rho omega L^k Bbar (WAMIT manual Ch. 3), in WAMIT's axes about XBODY.
    """
    path = str(path)
    if column1 not in ("period", "frequency"):
        raise ParseError(f"column1 '{column1}' is not 'period' or 'frequency'", path,
                         hint="IPEROUT 3/4 (wavenumbers) are not supported")
    rho, length, bodies, prov, _ = _physical(path, rho, length, out, gdf, bodies,
                                             not nondimensional)
    n_dof = None if bodies is None else 6 * int(bodies)
    from .wamit_fast import read_fast
    rec = read_fast(path, column1, n_dof, require)
    if rec is None:             # anything unusual: the line-by-line reader names the line
        text = read_text(path)
        rows, header = _rows_1(path, text, column1, n_dof)
        rec = assemble(path, "wamit-1", rows, n_dof=n_dof, require=require, column1=column1,
                       header=header, text=text.splitlines())
    return rec if nondimensional else rec.dimensional(rho, length, prov)


def _fmt(x: float, digits: int) -> str:
    s = f"{x:.{digits - 1}E}"          # E14.6 for 7 digits; always one blank before
    return " " * max(1, digits + 7 - len(s)) + s


def format_wamit_1(coefficients: HydroCoefficients, *, digits: int = 7,
                   header: str | None = None, newline: str = "\n") -> str:
    """The text of a WAMIT ``.1`` file for these coefficients (the pipeline writes it).

    SI records are first made nondimensional with their own rho and L.  Blocks: PER = -1,
    PER = 0, then periods ascending (column 1 in the record's ``column1`` meaning); rows
    I, J row-major, only the ``present`` entries.  ``digits`` significant digits per number
    (WAMIT writes 7, i.e. E14.6; 17 round-trips a float exactly).
    """
    nd = coefficients.nondimensional()
    out = [header] if header else []
    for blk in nd.all_blocks()[:2] + tuple(reversed(nd.blocks)):
        per = {"zero": PER_ZERO_FREQUENCY, "infinite": PER_INFINITE_FREQUENCY}.get(
            blk.kind, blk.period if nd.column1 == "period" else blk.omega)
        for i, j in zip(*np.nonzero(blk.present)):
            row = f"{_fmt(per, digits)}{i + 1:6d}{j + 1:6d}{_fmt(blk.a[i, j], digits)}"
            if blk.b is not None:
                row += _fmt(blk.b[i, j], digits)
            out.append(row)
    return newline.join(out) + newline


def format_wamit_1_matrix(abar, *, digits: int = 7, header: str | None = None,
                          newline: str = "\n") -> str:
    """The ``.1`` text of one nondimensional 6N x 6N added-mass matrix Abar = A / rho L^k as a ``.1``
    with both limit blocks (PER = -1 and PER = 0 equal: a body in an unbounded fluid),
    all entries, in WAMIT's axes; see :func:`format_wamit_1`."""
    abar = np.asarray(abar, dtype=float)
    return format_wamit_1(HydroCoefficients.from_arrays(zero=abar, infinite=abar,
                                                        units=NONDIMENSIONAL),
                          digits=digits, header=header, newline=newline)


# --- detection -----------------------------------------------------------------------------

_ROW1 = re.compile(rf"^\s*{NUM}\s+\d+\s+\d+\s+{NUM}(\s+{NUM})?\s*$")


def _sniff_1(lines: list[str]) -> float:
    header, body = _rows_after_header(lines, _ROW1)
    return 0.8 if len(body) >= 2 and all(_ROW1.match(r) for r in body) else 0.0


register_format("wamit-1", (".1",), read_wamit_1, _sniff_1, family="added-mass",
                description="WAMIT .1 added mass and radiation damping (needs rho and ULEN)")

# the .out, .hst and .gdf readers (wamit_files.py), used above and re-exported here
from .wamit_files import read_wamit_gdf, read_wamit_hst, read_wamit_out  # noqa: E402,F401
