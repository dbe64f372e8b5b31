"""WAMIT run files other than ``.1``: the ``.out`` run summary, ``.hst`` hydrostatics and
low-order ``.gdf`` geometry (shared reference ``wamit.md`` §2.3–2.5).  Split from
``wamit.py``, which re-exports these readers."""
from __future__ import annotations

import math
import re
from pathlib import Path
from typing import Literal

import numpy as np

from .errors import ConventionError, ParseError
from .matrix import (HYDROSTATIC_RESTORING, NONDIMENSIONAL, SI, WAMIT_ORIGIN, WAMIT_ZUP,
                     Matrix6, check_positive, scale)
from .registry import register_format
from .table import parse_number
from .textfile import numbered_lines, read_text
from .wamit_records import PanelMesh, WamitRun
from .wamit_common import (_INT, _NUMS, NUM, _index, _number, _rows_after_header,
                           unit_of_gravity)

_ROW3 = re.compile(rf"^\s*\d+\s+\d+\s+{NUM}\s*$")

# --- .hst ----------------------------------------------------------------------------------

def read_wamit_hst(path: str | Path, *, rho: float | None = None, gravity: float | None = None,
                   length: float | None = None, out: str | Path | None = None,
                   nondimensional: bool = False) -> Matrix6:
    """Read a ``.hst`` file (rows ``I J Cbar``, wamit.md §2.3): C = rho g L^k Cbar [N/m, N,
    N.m], k = 2/3/4.  Not symmetrised (C46 != C64 is real).  ``gravity`` [m/s^2], rho and
    ULEN come from the user or ``out``; none is defaulted."""
    from .wamit import _physical   # wamit.py uses these readers too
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
    from .wamit import _omega, assemble   # wamit.py uses these readers too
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
    if not t4 or not _INT.fullmatch(t4[0]) or len(t4[0]) > 9 or int(t4[0]) < 1:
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


register_format("wamit-out", (".out",), read_wamit_out, _sniff_out, family="wamit-out",
                description="WAMIT .out run summary (ULEN, g, rho, symmetry, hydrostatics, "
                            "added-mass tables)")
register_format("wamit-hst", (".hst",), read_wamit_hst, _sniff_hst, family="hydrostatics",
                description="WAMIT .hst hydrostatic restoring coefficients")
register_format("wamit-gdf", (".gdf",), read_wamit_gdf, _sniff_gdf, family="mesh",
                description="WAMIT low-order panel geometry (.gdf)")

