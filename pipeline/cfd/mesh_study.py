"""Mesh-independence studies: relative changes, observed order, Richardson extrapolation, GCI.

Input is a table of one quantity (drag) against mesh size: a face size [m], a cell count
[-] or both, read by :mod:`auvmodel.parsers.mesh_table` (format ``mesh-study``).  The face
size defines the refinement ratio when both are given; with cell counts only the
representative size is h = (1/N)^(1/D), D = 3 by default (Celik et al. 2008, eq. 1).  A
failed run (a blank value or a marker such as ``failed``, ``abnormal``, ``/``) is reported
and left out.

The order, the extrapolated value and the grid convergence index follow the procedure of
Celik, Ghia, Roache, Freitas, Coleman and Raad, "Procedure for Estimation and Reporting of
Uncertainty Due to Discretization in CFD Applications", J. Fluids Eng. 130(7) 078001 (2008),
on which ASME V&V 20 builds, applied to the three finest valid meshes (1 finest, 3 coarsest):

* r21 = h2/h1, r32 = h3/h2; e21 = f2 − f1, e32 = f3 − f2; s = sign(e32/e21)   (eq. 3)
* p = |ln|e32/e21| + q(p)| / ln r21, q(p) = ln((r21^p − s)/(r32^p − s)), solved by
  fixed-point iteration (q = 0 when r21 = r32)                                (eq. 3a–c)
* f_ext = (r21^p·f1 − f2)/(r21^p − 1)                                          (eq. 4)
* e_a = |(f1 − f2)/f1|, e_ext = |(f_ext − f1)/f_ext|, GCI_fine = 1.25·e_a/(r21^p − 1)  (eq. 5)

Warnings (:class:`~auvmodel.parsers.errors.FitWarning`): a ratio below 1.3 (Celik's lower
bound), oscillatory (s < 0) or diverging convergence, and an observed order above 1.5 × the
formal order; the order is then capped at the formal order (safety factor 1.25) or kept
with a safety factor of 3 (Roache), by option.
"""
from __future__ import annotations

import math
import warnings
from dataclasses import dataclass
from typing import Any, Literal

from auvmodel.parsers import registry
from auvmodel.parsers.errors import FitError, FitWarning, ParseError
from auvmodel.parsers.mesh_table import MeshTable

HighOrder = Literal["cap", "safety-factor"]
MIN_RATIO = 1.3                 # Celik et al. (2008): r > 1.3 recommended
HIGH_ORDER_FACTOR = 1.5         # observed order above 1.5 x formal is not trusted


@dataclass(frozen=True)
class MeshRun:
    """One mesh of the study (one table row)."""
    line: int
    face_size: float | None       # [m]
    cells: float | None           # [-]
    h: float | None               # representative size used for the ratios [m or N^(-1/D)]
    value: float | None           # quantity in SI (None: failed run)
    marker: str | None = None     # text of a failed run ("abnormal", "/", "")

    @property
    def failed(self) -> bool:
        return self.value is None


@dataclass(frozen=True)
class Richardson:
    """Celik et al. (2008) estimate from three meshes (index 0 finest)."""
    lines: tuple[int, int, int]
    h: tuple[float, float, float]
    values: tuple[float, float, float]
    r21: float
    r32: float
    convergence: Literal["monotonic", "oscillatory", "diverging"]
    observed_order: float
    order_used: float
    formal_order: float
    safety_factor: float
    extrapolated: float
    e_a_percent: float
    e_ext_percent: float
    gci_fine_percent: float
    iterations: int
    measure: Literal["face size", "cell count"]

    def as_block(self) -> dict[str, Any]:
        return {"measure": self.measure, "lines": list(self.lines),
                "h": [float(v) for v in self.h], "values": [float(v) for v in self.values],
                "r21": self.r21, "r32": self.r32, "convergence": self.convergence,
                "observed_order": self.observed_order, "order_used": self.order_used,
                "formal_order": self.formal_order, "safety_factor": self.safety_factor,
                "extrapolated": self.extrapolated, "e_a_percent": self.e_a_percent,
                "e_ext_percent": self.e_ext_percent, "gci_fine_percent": self.gci_fine_percent,
                "iterations": self.iterations}


@dataclass(frozen=True)
class MeshStudy:
    """Result of :func:`mesh_study`; valid runs are sorted finest first."""
    path: str
    quantity: str
    unit: str | None
    runs: tuple[MeshRun, ...]                 # valid runs, finest first
    failed: tuple[MeshRun, ...]
    changes_percent: tuple[float, ...]        # run i vs the next finer run i-1, % of the finer
    richardson: Richardson
    richardson_cells: Richardson | None       # from cell counts when face sizes drive the main one
    tolerance_percent: float
    selected_line: int | None
    converged_lines: tuple[int, ...]          # finest runs within tolerance of the reference
    max_dev_finest_percent: float
    max_dev_selected_percent: float | None
    non_monotonic_lines: tuple[int, ...]      # runs at and beyond the first turning point
    warnings: tuple[str, ...]

    def _run(self, line: int) -> MeshRun:
        return next(r for r in self.runs if r.line == line)

    def as_block(self) -> dict[str, Any]:
        finest = self.runs[0].value
        sel = None if self.selected_line is None else self._run(self.selected_line).value
        runs = []
        for i, r in enumerate(self.runs):
            runs.append({"line": r.line, "face_size": r.face_size, "cells": r.cells,
                         "value": r.value,
                         "change_percent": None if i == 0 else self.changes_percent[i - 1],
                         "deviation_from_finest_percent": _dev(r.value, finest),
                         "deviation_from_selected_percent": None if sel is None
                         else _dev(r.value, sel),
                         "converged": r.line in self.converged_lines,
                         "monotonic": r.line not in self.non_monotonic_lines})
        conv = [self._run(n) for n in self.converged_lines]
        def span(attr):
            vals = [getattr(r, attr) for r in conv if getattr(r, attr) is not None]
            return [min(vals), max(vals)] if vals else None
        return {
            "file": self.path, "quantity": self.quantity, "unit": self.unit,
            "runs": runs,
            "failed": [{"line": r.line, "face_size": r.face_size, "cells": r.cells,
                        "marker": r.marker} for r in self.failed],
            "richardson": self.richardson.as_block(),
            "richardson_cells": None if self.richardson_cells is None
            else self.richardson_cells.as_block(),
            "converged_range": {"tolerance_percent": self.tolerance_percent,
                                "reference_line": self.selected_line or self.runs[0].line,
                                "lines": list(self.converged_lines),
                                "face_size": span("face_size"), "cells": span("cells"),
                                "max_deviation_from_finest_percent": self.max_dev_finest_percent,
                                "max_deviation_from_selected_percent":
                                    self.max_dev_selected_percent},
            "non_monotonic_lines": list(self.non_monotonic_lines),
            "warnings": list(self.warnings),
        }


def _dev(v: float, ref: float) -> float:
    if ref == 0:                        # relative to zero: none when equal, else unbounded
        return 0.0 if v == 0 else math.inf
    return abs(v - ref) / abs(ref) * 100.0


def celik(h: tuple[float, float, float], f: tuple[float, float, float], *,
          formal_order: float = 2.0, high_order: HighOrder = "cap",
          lines: tuple[int, int, int] = (0, 0, 0), measure: str = "face size",
          path: str | None = None, notes: list[str] | None = None,
          max_iter: int = 500, tol: float = 1e-12) -> Richardson:
    """Observed order, Richardson extrapolation and GCI_fine of three meshes, finest first.

    Celik et al. (2008) eq. 3–5.  Appends warning texts to ``notes`` (and issues them).
    """
    notes = [] if notes is None else notes
    def warn(msg):
        notes.append(msg)
        warnings.warn(msg, FitWarning, stacklevel=3)
    (h1, h2, h3), (f1, f2, f3) = h, f
    for k, (hk, fk) in enumerate(zip(h, f)):
        if not (math.isfinite(hk) and math.isfinite(fk) and hk > 0):
            raise FitError(f"mesh size {hk:g} and value {fk:g} must be finite (and the size "
                           "positive)", path, lines[k], hint="repair the row or drop it")
    r21, r32 = h2 / h1, h3 / h2
    if not (r21 > 1 and r32 > 1 and math.isfinite(r21) and math.isfinite(r32)):
        raise FitError(f"the three finest meshes are not refined in steps ({measure}: "
                       f"ratios {r21:.6g}, {r32:.6g})", path, lines[0],
                       hint="each mesh must be finer than the next")
    e21, e32 = f2 - f1, f3 - f2
    if e21 == 0 or e32 == 0:
        raise FitError(f"two of the three finest meshes give the same value ({measure}); "
                       "the observed order is undefined", path, lines[0],
                       hint="the result is mesh-independent to the printed digits, or "
                            "add a coarser mesh")
    s = math.copysign(1.0, e32 / e21)
    convergence = "oscillatory" if s < 0 else (
        "diverging" if abs(e21) > abs(e32) else "monotonic")
    for name, r in (("r21", r21), ("r32", r32)):
        if r < MIN_RATIO:
            warn(f"refinement ratio {name} = {r:.3f} by {measure} is below {MIN_RATIO} "
                 "(Celik et al. 2008): the meshes are too close for a reliable order")
    if convergence != "monotonic":
        warn(f"{convergence} convergence over the three finest meshes ({measure}, "
             f"e32/e21 = {e32 / e21:.3g}): Richardson extrapolation does not apply")
    ln21, ratio = math.log(r21), math.log(abs(e32 / e21))
    p, it = abs(ratio) / ln21, 0
    if not math.isclose(r21, r32, rel_tol=1e-12):
        for it in range(1, max_iter + 1):
            try:
                arg = (r21 ** p - s) / (r32 ** p - s)
            except (OverflowError, ZeroDivisionError):
                break                   # the order ran off: judged below
            if arg <= 0 or not math.isfinite(arg):
                break
            new = abs(ratio + math.log(arg)) / ln21
            if abs(new - p) < tol * max(1.0, p):
                p = new
                break
            p = new
        else:
            warn(f"the observed order did not converge in {max_iter} iterations ({measure})")
    observed, used, fs = p, p, 1.25
    if observed > HIGH_ORDER_FACTOR * formal_order:
        fix = ("capped at the formal order" if high_order == "cap"
               else "kept, with a safety factor of 3")
        warn(f"observed order {observed:.2f} by {measure} is above {HIGH_ORDER_FACTOR} x the "
             f"formal order {formal_order:g}: the meshes are not in the asymptotic range; "
             f"order {fix}")
        if high_order == "cap":
            used = formal_order
        else:
            fs = 3.0
    try:
        rp = r21 ** used
        f_ext = (rp * f1 - f2) / (rp - 1.0)
        e_a = abs((f1 - f2) / f1)
        e_ext = abs((f_ext - f1) / f_ext)
        gci = fs * e_a / (rp - 1.0)
    except (OverflowError, ZeroDivisionError):
        gci = math.nan
    if not (math.isfinite(gci) and math.isfinite(used) and used > 0):
        raise FitError(f"the Richardson extrapolation is undefined here ({measure}: observed "
                       f"order {observed:.3g}, values {f1:g}, {f2:g}, {f3:g})", path, lines[0],
                       hint="the three finest meshes do not converge (oscillation or a zero "
                            "value); add finer meshes, or report the spread instead")
    return Richardson(tuple(lines), (h1, h2, h3), (f1, f2, f3), r21, r32, convergence,
                      observed, used, formal_order, fs, f_ext, 100 * e_a, 100 * e_ext,
                      100 * gci, it, measure)


def mesh_study(path: str, *, quantity: str | None = None, face_size: str | None = None,
               cells: str | None = None, dimensions: int = 3, formal_order: float = 2.0,
               high_order: HighOrder = "cap", selected: float | None = None,
               tolerance_percent: float = 5.0) -> MeshStudy:
    """Mesh-independence study of a table of a quantity against mesh size.

    Parameters
    ----------
    path : CSV table (comma, semicolon or tab) with units in the headers, e.g.
        ``face size (m), cells (-), drag (N)``.
    quantity, face_size, cells : column selectors (name or header substring); by default
        the length column is the face size, a dimensionless or ``cells``/``mesh scale``
        column the cell count, and the remaining column the quantity.
    dimensions : D in h = (1/N)^(1/D) for cell counts.
    formal_order : formal order of the scheme (2).
    high_order : ``"cap"`` caps an order above 1.5 × formal at the formal order (Fs 1.25);
        ``"safety-factor"`` keeps it with Fs = 3.
    selected : the chosen mesh, by its face size [m] (or cell count when no face size is
        given); deviations are also reported against it.
    tolerance_percent : the converged range is the finest meshes, contiguous, whose value lies
        within this deviation of the reference (the selected mesh, or else the finest).
    """
    table: MeshTable = registry.read(path, format="mesh-study", quantity=quantity,
                                     face_size=face_size, cells=cells)
    notes: list[str] = []
    by_face = table.face_size_column is not None
    valid, failed = [], []
    for row in table.rows:
        nv = row.cells
        h_primary = row.face_size if by_face else (None if nv is None else nv ** (-1 / dimensions))
        if row.failed or h_primary is None:
            failed.append(MeshRun(row.line, row.face_size, nv, h_primary, None, row.marker or ""))
            continue
        valid.append(MeshRun(row.line, row.face_size, nv, h_primary, row.value))
    for r in failed:
        size = f"face size {r.face_size:g} m" if r.face_size is not None else (
            f"{r.cells:g} cells" if r.cells is not None else "unknown size")
        msg = f"{path}:{r.line}: run at {size} failed ('{r.marker}'); excluded"
        notes.append(msg)
        warnings.warn(msg, FitWarning, stacklevel=2)
    if len(valid) < 3:
        raise FitError(f"{len(valid)} valid mesh(es); Richardson extrapolation needs at least "
                       "three", path, table.rows[-1].line if table.rows else table.header_line,
                       hint=f"{len(failed)} run(s) failed; add meshes or fix the failed runs")
    valid.sort(key=lambda r: r.h)
    for a, b in zip(valid, valid[1:]):
        if a.h == b.h:
            raise ParseError("two meshes of the same size", path, b.line,
                             hint=f"line {a.line} has the same size; drop one")
    changes = tuple(_dev(b.value, a.value) for a, b in zip(valid, valid[1:]))
    triple = valid[:3]
    lines = tuple(r.line for r in triple)
    measure = "face size" if by_face else "cell count"
    rich = celik(tuple(r.h for r in triple), tuple(r.value for r in triple),
                 formal_order=formal_order, high_order=high_order, lines=lines,
                 measure=measure, path=path, notes=notes)
    rich_cells = None
    if by_face and table.cells_column is not None and all(r.cells for r in triple):
        rich_cells = celik(tuple(r.cells ** (-1 / dimensions) for r in triple),
                           tuple(r.value for r in triple), formal_order=formal_order,
                           high_order=high_order, lines=lines, measure="cell count", path=path,
                           notes=notes)
    sel_run = None
    if selected is not None:
        key = (lambda r: r.face_size) if by_face else (lambda r: r.cells)
        hits = [r for r in valid if key(r) is not None
                and math.isclose(key(r), selected, rel_tol=1e-9)]
        if not hits:
            raise FitError(f"no valid mesh of size {selected:g}", path, table.header_line,
                           hint="give the face size [m] (or the cell count) of a valid run")
        sel_run = hits[0]
    ref = sel_run.value if sel_run is not None else valid[0].value
    converged = []
    for r in valid:
        if _dev(r.value, ref) > tolerance_percent:
            break
        converged.append(r)
    if sel_run is not None and sel_run not in converged:
        converged = [sel_run]
    if len(converged) < 2:
        converged = converged or [valid[0]]
    max_f = max(_dev(r.value, valid[0].value) for r in converged)
    max_s = None if sel_run is None else max(_dev(r.value, sel_run.value) for r in converged)
    turning = _turning_point(valid)
    non_mono = tuple(r.line for r in valid[turning:]) if turning is not None else ()
    if non_mono:
        msg = (f"{path}:{valid[turning].line}: the values stop changing monotonically from this "
               f"mesh on; the {len(non_mono)} coarsest mesh(es) lie outside the asymptotic range")
        notes.append(msg)
        warnings.warn(msg, FitWarning, stacklevel=2)
    return MeshStudy(str(path), table.quantity, table.unit, tuple(valid), tuple(failed), changes,
                     rich, rich_cells, float(tolerance_percent),
                     None if sel_run is None else sel_run.line,
                     tuple(r.line for r in converged), max_f, max_s, non_mono, tuple(notes))


def _turning_point(valid: list[MeshRun]) -> int | None:
    """Index of the first run at which the successive differences change sign."""
    d = [b.value - a.value for a, b in zip(valid, valid[1:])]
    for k in range(1, len(d)):
        if d[k] * d[k - 1] < 0:
            return k
    return None
