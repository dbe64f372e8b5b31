"""WAMIT files: ``.1`` added mass and damping (reader and writer), ``.out`` run summary,
``.hst`` hydrostatics and low-order ``.gdf`` geometry.

Format facts and reader rules are those of the shared reference ``wamit.md`` (§2.1 ``.1``,
§2.3 ``.hst``, §2.4 ``.out``, §2.5 ``.gdf``, §4 "Derived parser rules"); the
nondimensionalisation (§3) is :data:`auvmodel.parsers.matrix.SCALING`.  Records keep
WAMIT's axes (:data:`~.matrix.WAMIT_ZUP`, z up) and origin (XBODY): the change to Fossen's
frame belongs to the pipeline.  rho and ULEN are never defaulted (bemio and WEC-Sim default
rho to 1000 and ignore L, wrongly whenever L != 1).
"""
from __future__ import annotations

import math
import os
import re
import tempfile
from pathlib import Path
from typing import Literal, Sequence

import numpy as np

from .errors import ConventionError, ParseError
from .matrix import (HYDROSTATIC_RESTORING, NONDIMENSIONAL, PER_INFINITE_FREQUENCY,
                     PER_ZERO_FREQUENCY, SI, WAMIT_ORIGIN, WAMIT_ZUP, Block,
                     HydroCoefficients, Matrix6, PanelMesh, WamitRun, check_positive,
                     scale)
from .registry import register_format
from .table import parse_number
from .textfile import numbered_lines, read_text

Column1 = Literal["period", "frequency"]
Limit = Literal["zero", "infinite"]
NUM = r"[+-]?(?:\d+\.?\d*|\.\d+)(?:[EeDd][+-]?\d+)?"
_NUMS = re.compile(NUM)
_INT = re.compile(r"[+-]?\d+")
#: GRAV of a GDF or ``.out`` -> the length unit of its coordinates and ULEN (issue item 1).
GRAVITY_UNITS = ((9.80665, 0.1, "m", 1.0), (32.174, 0.2, "ft", 0.3048))
_OVERFLOW = "(asterisks mean the value overflowed WAMIT's E14.6 field)"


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
    if not math.isfinite(v):
        raise ParseError(f"{what} is {tok}: WAMIT never writes a non-finite value", path,
                         lineno, text=line, hint="the solve failed there; re-run WAMIT or "
                                                 "delete the block")
    return v


def _index(tok: str, what: str, n_dof: int | None, path: str, lineno: int, line: str) -> int:
    if not _INT.fullmatch(tok):
        raise ParseError(f"{what} '{tok}' is not a mode number", path, lineno, text=line,
                         hint="modes are integers 1 ... 6N")
    v = int(tok)
    if v < 1:
        raise ParseError(f"{what} = {v}: WAMIT numbers modes from 1", path, lineno, text=line,
                         hint="repair the row (modes are 1 ... 6N)")
    if n_dof and v > n_dof:
        raise ParseError(f"{what} = {v} is beyond mode {n_dof} of {n_dof // 6} "
                         f"bod{'y' if n_dof == 6 else 'ies'}", path, lineno, text=line,
                         hint="check the bodies option (or the .out) against the file")
    return v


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
                                      s_path, s_lines.get(key), hint=f"drop one of them")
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
        SI coefficients (:meth:`~.matrix.HydroCoefficients.dimensional`): A = rho L^k Abar,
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


def write_wamit_1(path: str | Path, coefficients: HydroCoefficients, *, digits: int = 7,
                  header: str | None = None, newline: str = "\n") -> None:
    """Write coefficients as a WAMIT ``.1`` file, atomically (temporary file + rename).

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
    target = Path(path)
    fd, tmp = tempfile.mkstemp(prefix=target.name, suffix=".tmp", dir=target.parent)
    try:
        with os.fdopen(fd, "w", encoding="utf-8", newline="") as fh:
            fh.write(newline.join(out) + newline)
        os.replace(tmp, target)
    except BaseException:
        os.unlink(tmp)
        raise


def write_wamit_1_matrix(path: str | Path, abar, *, digits: int = 7,
                         header: str | None = None, newline: str = "\n") -> None:
    """Write one nondimensional 6N x 6N added-mass matrix Abar = A / rho L^k as a ``.1``
    with both limit blocks (PER = -1 and PER = 0 equal: a body in an unbounded fluid),
    all entries, in WAMIT's axes; see :func:`write_wamit_1`."""
    abar = np.asarray(abar, dtype=float)
    write_wamit_1(path, HydroCoefficients.from_arrays(zero=abar, infinite=abar,
                                                      units=NONDIMENSIONAL),
                  digits=digits, header=header, newline=newline)


# --- .hst ----------------------------------------------------------------------------------

def read_wamit_hst(path: str | Path, *, rho: float | None = None, gravity: float | None = None,
                   length: float | None = None, out: str | Path | None = None,
                   nondimensional: bool = False) -> Matrix6:
    """Read a ``.hst`` file (rows ``I J Cbar``, wamit.md §2.3): C = rho g L^k Cbar [N/m, N,
    N.m], k = 2/3/4.  Not symmetrised (C46 != C64 is real).  ``gravity`` [m/s^2], rho and
    ULEN come from the user or ``out``; none is defaulted."""
    path = str(path)
    values, lines = {}, {}
    header = None
    for lineno, line in numbered_lines(read_text(path)):
        tokens = line.split()
        if not tokens:
            continue
        if not values and header is None and not _INT.fullmatch(tokens[0]):
            header = line.strip()
            continue
        if len(tokens) != 3:
            raise ParseError(f"{len(tokens)} fields where a row has 3 (I J C)", path, lineno,
                             text=line, hint="repair the row or re-export the file")
        key = (_index(tokens[0], "I", None, path, lineno, line),
               _index(tokens[1], "J", None, path, lineno, line))
        if key in values:
            raise ParseError(f"C{key} is given twice", path, lineno, text=line)
        values[key], lines[key] = _number(tokens[2], "C", path, lineno, line), lineno
    if not values:
        raise ParseError("no rows 'I J C'", path, 1, hint="is this a WAMIT .hst file?")
    n = 6 * math.ceil(max(max(k) for k in values) / 6)
    c, ln, present = np.zeros((n, n)), np.zeros((n, n), np.int64), np.zeros((n, n), bool)
    for (i, j), v in values.items():
        c[i - 1, j - 1], ln[i - 1, j - 1], present[i - 1, j - 1] = v, lines[(i, j)], True
    prov: dict[str, str] = {}
    units = NONDIMENSIONAL
    if not nondimensional:
        rho, length, _, prov, run = _physical(path, rho, length, out, None, None, True)
        gravity = gravity if gravity is not None else (run.gravity if run else None)
        hint = "give rho [kg/m^3], gravity [m/s^2] and length (ULEN) [m], or out=RUN.out"
        for name, v in (("rho", rho), ("gravity", gravity), ("length (ULEN)", length)):
            if v is None:
                raise ConventionError(f"{name} is unknown: a .hst file is nondimensional",
                                      path, hint=hint)
            check_positive(v, name, path, hint)
        c = c * scale(HYDROSTATIC_RESTORING, n, float(rho), float(length),
                      gravity=float(gravity))
        units = SI
    return Matrix6(c, HYDROSTATIC_RESTORING, WAMIT_ZUP, WAMIT_ORIGIN, units, path,
                   "wamit-hst", ln, present, None, provenance=prov)

# --- .out ----------------------------------------------------------------------------------

_OUT = {
    "version": re.compile(r"WAMIT\s+Version\s+(\S+)"),
    "method": re.compile(r"(Low|High)-order panel method"),
    "gdf": re.compile(r"Input from Geometric Data Files?:\s*(\S*)"),
    "gravity": re.compile(rf"Gravity:\s*({NUM})"),
    "length": re.compile(rf"Length scale:\s*({NUM})"),
    "depth": re.compile(rf"Water depth:\s*(infinite|{NUM})", re.I),
    "rho": re.compile(rf"Water density:\s*({NUM})"),
    "symmetry": re.compile(r"Symmetr(?:y|ies):\s*(.*?)\s*$"),
    "xbody": re.compile(rf"XBODY\s*=\s*({NUM})\s*YBODY\s*=\s*({NUM})\s*ZBODY\s*=\s*({NUM})"
                        rf"\s*PHIBODY\s*=\s*({NUM})"),
    "volumes": re.compile(r"Volumes \(VOLX,VOLY,VOLZ\):(.*)"),
    "cb": re.compile(r"Center of Buoyancy \(Xb,Yb,Zb\):(.*)"),
    "cg": re.compile(r"Center of Gravity\s*\(Xg,Yg,Zg\):(.*)"),
    "c": re.compile(r"^\s*((?:C\(\d+,\d+\),?)+):(.*)"),
    "period": re.compile(rf"Wave period\s*(?:\(sec\))?\s*=\s*(infinite|zero|{NUM})"),
}
_BODY_GDF = re.compile(r"^\s*N=\s*\d+\s+(\S+)")
_TABLE_ROW = re.compile(r"^\s*(\d+)\s+(\d+)\s+(\S.*?)\s*$")


def _floats(text: str, count: int, path: str, lineno: int, line: str) -> list[float]:
    # numbers may be glued ("0.28E+06-0.12"): split at signs not after an exponent
    found = _NUMS.findall(text)
    if len(found) != count or "".join(found) != "".join(text.split()):
        raise ParseError(f"expected {count} numbers", path, lineno, text=line,
                         hint="the .out may be truncated or edited; re-run WAMIT")
    return [_number(t, "value", path, lineno, line) for t in found]


def read_wamit_out(path: str | Path) -> WamitRun:
    """Read a WAMIT ``.out`` summary: version, method, bodies, g, ULEN, depth, rho when
    printed, symmetry planes, XBODY, volumes, centres of buoyancy and gravity, restoring
    coefficients and the added-mass / damping tables (wamit.md §2.4)."""
    path = str(path)
    got: dict[str, object] = {}
    lines: dict[str, int] = {}
    gdfs, symmetry, bodies, rows = [], [], [], []
    in_gdf_list = False
    omega, in_table, table_rows = None, False, False
    text = read_text(path)
    for lineno, line in numbered_lines(text):
        if in_table:
            m = _TABLE_ROW.match(line)
            if m:
                table_rows = True
                nums = _NUMS.findall(m.group(3))
                ab = _floats(m.group(3), len(nums) if len(nums) in (1, 2) else 2, path,
                             lineno, line)
                i = _index(m.group(1), "I", None, path, lineno, line)
                j = _index(m.group(2), "J", None, path, lineno, line)
                rows.append((omega, i, j, ab[0], ab[1] if len(ab) == 2 else None, lineno))
                continue
            in_table = not table_rows and (not line.strip() or "I" in line)
            continue
        if in_gdf_list:
            m = _BODY_GDF.match(line)
            if m:
                gdfs.append(m.group(1))
                continue
            in_gdf_list = False
        if "ADDED-MASS" in line and omega is not None:
            in_table, table_rows = True, False
            continue
        for key, rx in _OUT.items():
            m = rx.search(line)
            if not m:
                continue
            if key == "gdf":
                gdfs += [m.group(1)] if m.group(1) else []
                in_gdf_list = not m.group(1)
            elif key == "period":
                v = m.group(1)
                omega = 0.0 if v == "infinite" else math.inf if v == "zero" else _omega(
                    _number(v, "period", path, lineno, line), "period")
            elif key == "symmetry":
                symmetry.append(m.group(1))
            elif key == "xbody":
                bodies.append({"xbody": [_number(g, "XBODY", path, lineno, line)
                                         for g in m.groups()]})
            elif key in ("volumes", "cb", "cg", "c"):
                if not bodies:
                    bodies.append({})
                body = bodies[-1]
                if key == "c":
                    keys = [(int(a), int(b)) for a, b in re.findall(r"C\((\d+),(\d+)\)",
                                                                    m.group(1))]
                    body.setdefault("c", {}).update(zip(keys, _floats(
                        m.group(2), len(keys), path, lineno, line)))
                else:
                    body[key] = _floats(m.group(1), 3, path, lineno, line)
            elif key in ("version", "method"):
                got.setdefault(key, m.group(1).lower() + "-order" if key == "method"
                               else m.group(1))
            else:
                v = m.group(1)
                got[key] = math.inf if v.lower() == "infinite" else _number(
                    v, key, path, lineno, line)
                lines[key] = lineno
    unit, f = (None, 1.0)
    if "gravity" in got:
        unit, f = unit_of_gravity(float(got["gravity"]), path, lines["gravity"])
    n_dof = 6 * len(gdfs) if gdfs else None
    coeffs = assemble(path, "wamit-out", rows, n_dof=n_dof,
                      text=text.splitlines()) if rows else None

    def per_body(key, factor):
        return tuple(tuple(v * factor for v in b[key]) for b in bodies if key in b)

    scaled = {k: got[k] * f for k in ("gravity", "length", "depth") if k in got}
    xbody = tuple(tuple(v * f for v in b["xbody"][:3]) + (b["xbody"][3],) for b in bodies
                  if "xbody" in b)
    return WamitRun(path, got.get("version"), got.get("method"), tuple(gdfs),
                    scaled.get("gravity"), scaled.get("length"), unit, scaled.get("depth"),
                    got.get("rho"), tuple(symmetry), xbody, per_body("volumes", f ** 3),
                    per_body("cb", f), per_body("cg", f),
                    tuple(dict(b.get("c", {})) for b in bodies), coeffs, lines)


# --- .gdf ----------------------------------------------------------------------------------

def read_wamit_gdf(path: str | Path, *, length_unit: Literal["m", "ft"] | None = None
                   ) -> PanelMesh:
    """Read a low-order GDF (wamit.md §2.5): header, ``ULEN GRAV``, ``ISX ISY``, ``NPAN``,
    then 4 vertices per panel, 3 or 12 numbers a line.  Coordinates are converted to metres
    from the unit GRAV implies (9.80665 -> m, 32.174 -> ft) unless ``length_unit`` says it.
    Higher-order files (``NPATCH IGDEF`` on line 4) are refused."""
    path = str(path)
    text = read_text(path).splitlines()
    hint = "a low-order GDF starts: header / ULEN GRAV / ISX ISY / NPAN"
    if len(text) < 5:
        raise ParseError("too short for a GDF", path, max(len(text), 1), hint=hint)

    def lead(k: int, what: str) -> list[float]:
        toks = text[k - 1].split()[:2]
        if len(toks) < 2 or not all(_NUMS.fullmatch(t) for t in toks):
            raise ParseError(f"line {k} must start with {what}", path, k, text=text[k - 1],
                             hint=hint)
        return [parse_number(t) for t in toks]

    ulen, grav = lead(2, "ULEN GRAV")
    isx, isy = lead(3, "ISX ISY")
    if {isx, isy} - {0.0, 1.0}:
        raise ParseError("ISX and ISY must be 0 or 1", path, 3, text=text[2], hint=hint)
    t4 = text[3].split()
    if len(t4) >= 2 and _INT.fullmatch(t4[0]) and _INT.fullmatch(t4[1]):
        raise ParseError(f"line 4 holds two integers (NPATCH IGDEF = {t4[0]} {t4[1]}): a "
                         "higher-order GDF (ILOWHI=1), whose patches are not panels", path, 4,
                         text=text[3], hint="export the body as low-order panels (ILOWHI=0, "
                                            "NPAN alone on line 4) or as another mesh format")
    if not t4 or not _INT.fullmatch(t4[0]) or int(t4[0]) < 1:
        raise ParseError("line 4 must hold NPAN, the number of panels", path, 4,
                         text=text[3], hint=hint)
    npan = int(t4[0])
    unit, factor = unit_of_gravity(grav, path, 2, length_unit)
    values: list[float] = []
    starts, per_line = [], None
    for idx in range(4, len(text)):
        toks = text[idx].split()
        if not toks:
            continue
        if len(values) == 12 * npan:
            raise ParseError(f"more numbers than NPAN = {npan} panels", path, idx + 1,
                             text=text[idx], hint="fix NPAN on line 4")
        per_line = per_line or len(toks)
        if len(toks) != per_line or per_line not in (3, 12):
            raise ParseError(f"{len(toks)} numbers where a vertex line has 3 (x y z) or a "
                             "panel line 12", path, idx + 1, text=text[idx],
                             hint="use one layout for the whole file")
        if len(values) % 12 == 0:
            starts.append(idx + 1)
        values += [_number(t, "coordinate", path, idx + 1, text[idx]) for t in toks]
    if len(values) < 12 * npan:
        raise ParseError(f"the file ends after {len(values) // 12} of NPAN = {npan} panels",
                         path, len(text), hint="the file is truncated or NPAN is wrong")
    return PanelMesh(path, text[0].strip(), ulen * factor, grav * factor, unit, int(isx),
                     int(isy), np.array(values) * factor, starts)


# --- detection -----------------------------------------------------------------------------

_ROW1 = re.compile(rf"^\s*{NUM}\s+\d+\s+\d+\s+{NUM}(\s+{NUM})?\s*$")
_ROW3 = re.compile(rf"^\s*\d+\s+\d+\s+{NUM}\s*$")


def _rows_after_header(lines: list[str], rx) -> tuple[str | None, list[str]]:
    body = [line for line in lines if line.strip()]
    header = body[0] if body and not rx.match(body[0]) else None
    return header, body[1:] if header is not None else body


def _sniff_1(lines: list[str]) -> float:
    header, body = _rows_after_header(lines, _ROW1)
    return 0.8 if len(body) >= 2 and all(_ROW1.match(r) for r in body) else 0.0


def _sniff_hst(lines: list[str]) -> float:
    header, body = _rows_after_header(lines, _ROW3)
    if len(body) < 2 or not all(_ROW3.match(r) for r in body):
        return 0.0
    return 0.9 if header and "WAMIT" in header else 0.4


def _sniff_out(lines: list[str]) -> float:
    return 0.9 if any(_OUT["version"].search(line) for line in lines[:60]) else 0.0


def _sniff_gdf(lines: list[str]) -> float:
    if len(lines) < 5:
        return 0.0
    l2, l3, l4 = (lines[k].split() for k in (1, 2, 3))
    ok = (len(l2) >= 2 and all(_NUMS.fullmatch(t) for t in l2[:2]) and len(l3) >= 2
          and all(t in ("0", "1") for t in l3[:2]) and l4 and _INT.fullmatch(l4[0]))
    return (0.9 if "ULEN" in lines[1].upper() else 0.6) if ok else 0.0


register_format("wamit-1", (".1",), read_wamit_1, _sniff_1, family="added-mass",
                description="WAMIT .1 added mass and radiation damping (needs rho and ULEN)")
register_format("wamit-out", (".out",), read_wamit_out, _sniff_out, family="wamit-out",
                description="WAMIT .out run summary (ULEN, g, rho, symmetry, hydrostatics, "
                            "added-mass tables)")
register_format("wamit-hst", (".hst",), read_wamit_hst, _sniff_hst, family="hydrostatics",
                description="WAMIT .hst hydrostatic restoring coefficients")
register_format("wamit-gdf", (".gdf",), read_wamit_gdf, _sniff_gdf, family="mesh",
                description="WAMIT low-order panel geometry (.gdf)")
