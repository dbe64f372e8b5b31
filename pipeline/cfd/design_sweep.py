"""Design sweeps: a quantity (a drag, a moment) against one design parameter.

Seed 001 (Li et al. 2024) §5 sweeps the geometry of a buoyancy block: Table 11 drag against
parameter 1 (an angle), Table 13 against parameter 2 (a length), Table 15 the drag before
and after the final design.  For each quantity this module gives

* a least-squares polynomial in the parameter, of a given order or of the order chosen by
  leave-one-out cross-validation, with its coefficients' covariance and RMSE
  sqrt(SSE / (n − p));
* the fit's optimum (minimum or maximum) inside the sampled range and its bracket, the two
  neighbouring samples; an optimum that would lie outside the data is reported at the
  boundary and flagged (and a :class:`FitWarning` is issued);
* the raw best sample, with every sample within ``tie_tolerance`` of it reported as a tie;
* optionally the change between a baseline and a final design, in percent of the baseline.

Parameter and quantity are fitted in the units the file writes them in (degrees stay
degrees), and those units are stated in the output.  Only one design parameter may vary:
a table in which two parameters vary together (seed 001 Table 12) needs a 2-D fit, which
is out of scope and refused with a clear error.
"""
from __future__ import annotations

import warnings
from dataclasses import dataclass
from pathlib import Path
from typing import Literal, Sequence

import numpy as np

from auvmodel.parsers import registry
from auvmodel.parsers.errors import FitError, FitWarning, ParseError
from auvmodel.parsers.records import Column, Table, frozen_array

from auvmodel.pipeline.core.provenance import file_sha256

Goal = Literal["minimum", "maximum"]
_QUANTITY_DIMENSIONS = ("force", "moment", "torque", "power", "pressure")


@dataclass(frozen=True, eq=False)
class PolynomialFit:
    """y ≈ Σ c_k x^k (k = 0 … order), ``coefficients`` lowest power first."""
    order: int
    coefficients: np.ndarray
    covariance: np.ndarray
    rmse: float                      # sqrt(SSE / (n − p))
    r_squared: float
    n_points: int
    chosen_by: str                   # "given" or "leave-one-out cross-validation"
    cv_scores: dict                  # order → LOO RMS prediction error (when chosen by CV)

    def __post_init__(self):
        object.__setattr__(self, "coefficients", frozen_array(self.coefficients))
        object.__setattr__(self, "covariance", frozen_array(self.covariance))

    def __call__(self, x):
        return np.polynomial.polynomial.polyval(x, self.coefficients)

    def isclose(self, other: "PolynomialFit", rtol: float = 1e-9) -> bool:
        return (self.order == other.order
                and np.allclose(self.coefficients, other.coefficients, rtol=rtol))


@dataclass(frozen=True)
class Optimum:
    parameter: float
    value: float
    bracket: tuple[float, float]     # the samples on either side of the optimum
    at_boundary: bool                # the fit's optimum lies outside the data: clipped
    note: str = ""


@dataclass(frozen=True)
class RawBest:
    parameters: tuple[float, ...]    # more than one: a tie
    value: float
    lines: tuple[int, ...]

    @property
    def tie(self) -> bool:
        return len(self.parameters) > 1


@dataclass(frozen=True)
class Change:
    baseline_parameter: float
    final_parameter: float
    baseline: float
    final: float
    change_percent: float            # (final − baseline) / |baseline| · 100
    reduction_percent: float         # −change_percent: the seed's "decreased by"


@dataclass(frozen=True, eq=False)
class QuantitySweep:
    quantity: str
    unit: str | None
    fit: PolynomialFit | None
    optimum: Optimum | None
    raw_best: RawBest
    change: Change | None

    def as_block(self) -> dict:
        out: dict = {"unit": self.unit}
        if self.fit is not None:
            f = self.fit
            out["fit"] = {"order": f.order, "chosen_by": f.chosen_by,
                          "coefficients_lowest_power_first": [float(c) for c in f.coefficients],
                          "coefficient_std": [float(s) for s in np.sqrt(np.diag(f.covariance))],
                          "rmse": float(f.rmse), "r_squared": float(f.r_squared),
                          "n_points": f.n_points}
            if f.cv_scores:
                out["fit"]["cv_rms_error"] = {int(k): float(v) for k, v in f.cv_scores.items()}
        if self.optimum is not None:
            o = self.optimum
            out["optimum"] = {"parameter": float(o.parameter), "value": float(o.value),
                              "bracket": [float(b) for b in o.bracket],
                              "at_boundary": o.at_boundary}
            if o.note:
                out["optimum"]["note"] = o.note
        rb = self.raw_best
        out["raw_best"] = {"parameter": [float(p) for p in rb.parameters] if rb.tie
                           else float(rb.parameters[0]),
                           "value": float(rb.value), "tie": rb.tie,
                           "lines": list(rb.lines)}
        if self.change is not None:
            c = self.change
            out["change"] = {"baseline": {"parameter": c.baseline_parameter, "value": c.baseline},
                             "final": {"parameter": c.final_parameter, "value": c.final},
                             "change_percent": c.change_percent,
                             "reduction_percent": c.reduction_percent}
        return out


@dataclass(frozen=True, eq=False)
class DesignSweep:
    """The result of :func:`design_sweep` for one table."""
    path: str
    sha256: str
    parameter: str
    parameter_unit: str | None
    goal: Goal
    quantities: tuple[QuantitySweep, ...]

    def quantity(self, name: str) -> QuantitySweep:
        for q in self.quantities:
            if q.quantity == name:
                return q
        raise KeyError(name)

    def as_block(self) -> dict:
        return {"conventions": {"units": "as written in the file (parameter and quantities)",
                                "goal": self.goal,
                                "change_percent": "(final - baseline) / |baseline| * 100",
                                "reduction_percent": "(baseline - final) / |baseline| * 100",
                                "rmse": "sqrt(SSE / (n - p))"},
                "parameter": {"name": self.parameter, "unit": self.parameter_unit},
                "quantities": {q.quantity: q.as_block() for q in self.quantities},
                "provenance": [{"file": self.path, "sha256": self.sha256,
                                "read_as": "plain-table"}]}


def _lstsq(x: np.ndarray, y: np.ndarray, order: int):
    scale = max(float(np.max(np.abs(x))), 1e-300)
    A = np.vander(x / scale, order + 1, increasing=True)
    coef, *_ = np.linalg.lstsq(A, y, rcond=None)
    resid = y - A @ coef
    n, p = A.shape
    dof = n - p
    s2 = float(resid @ resid) / dof if dof > 0 else np.nan
    cov = s2 * np.linalg.pinv(A.T @ A)
    unscale = scale ** -np.arange(order + 1)          # back to the file's units
    return coef * unscale, cov * np.outer(unscale, unscale), resid


def fit_polynomial(x, y, order: int | Literal["cv"] = "cv", max_order: int = 5,
                   path: str | None = None, line: int | None = None) -> PolynomialFit:
    """Least-squares polynomial of ``order``, or of the order (1 … ``max_order``) with the
    smallest leave-one-out RMS prediction error when ``order == "cv"``."""
    x = np.asarray(x, float)
    y = np.asarray(y, float)
    n = len(x)
    scores: dict = {}
    if order == "cv":
        top = min(max_order, n - 3)       # LOO needs n − 1 > p and one degree of freedom
        if top < 1:
            raise FitError(f"{n} points are too few to choose a polynomial order by "
                           "cross-validation", path, line, hint="give the order")
        for k in range(1, top + 1):
            errs = []
            for i in range(n):
                keep = np.arange(n) != i
                c, _, _ = _lstsq(x[keep], y[keep], k)
                errs.append(y[i] - np.polynomial.polynomial.polyval(x[i], c))
            scores[k] = float(np.sqrt(np.mean(np.square(errs))))
        order = min(scores, key=scores.get)
        chosen = "leave-one-out cross-validation"
    else:
        if int(order) != order or order < 0:
            raise FitError(f"polynomial order {order!r} is not a non-negative integer", path, line)
        order = int(order)
        if n < order + 2:
            raise FitError(f"{n} points cannot fit a polynomial of order {order} with a "
                           "residual (need at least order + 2)", path, line,
                           hint="lower the order")
        chosen = "given"
    if len(np.unique(x)) < order + 1:
        raise FitError(f"only {len(np.unique(x))} distinct parameter values for order {order}",
                       path, line, hint="lower the order")
    coef, cov, resid = _lstsq(x, y, order)
    dof = n - order - 1
    sse = float(resid @ resid)
    sst = float(np.sum((y - y.mean()) ** 2))
    return PolynomialFit(order, coef, cov, float(np.sqrt(sse / dof)),
                         1.0 - sse / sst if sst > 0 else 1.0, n, chosen, scores)


def _optimum(fit: PolynomialFit, x: np.ndarray, goal: Goal) -> Optimum:
    lo, hi = float(x.min()), float(x.max())
    sign = 1.0 if goal == "minimum" else -1.0
    poly = np.polynomial.Polynomial(fit.coefficients)
    d1, d2 = poly.deriv(1), poly.deriv(2)
    crit = [r.real for r in d1.roots() if abs(r.imag) < 1e-9 * max(1.0, abs(r.real))]
    interior = [r for r in crit if lo < r < hi and sign * d2(r) > 0]
    candidates = interior + [lo, hi]
    best = min(candidates, key=lambda c: sign * poly(c))
    at_boundary = best in (lo, hi) and best not in interior
    note = ""
    if at_boundary:
        # the fit still improves beyond the data: the true optimum is not bracketed
        note = (f"the fit's {goal} lies outside the sampled range [{lo:g}, {hi:g}]; "
                f"reported at the boundary {best:g}")
    xs = np.unique(x)
    below = xs[xs <= best]
    above = xs[xs >= best]
    bracket = (float(below[-1]) if len(below) else lo, float(above[0]) if len(above) else hi)
    return Optimum(float(best), float(poly(best)), bracket, bool(at_boundary), note)


def _column(table: Table, selector: str | int) -> Column:
    if isinstance(selector, int):
        return table.columns[selector]
    return table.column(selector)


def _finite(col: Column, table: Table) -> np.ndarray:
    """A column's values, every one finite: an empty cell or an inf has no place in a fit."""
    v = np.asarray(col.values, float)
    bad = ~np.isfinite(v)
    if bad.any():
        i = int(np.argmax(bad))
        what = "empty" if np.isnan(v[i]) else f"{v[i]:g}"
        raise ParseError(f"column '{col.name}' is {what} in this row; a design sweep needs "
                         "every value", table.path, table.line_of_row(i),
                         hint="fill in the value or delete the row")
    return v


def _row_of(x: np.ndarray, value: float | None, default: int, table: Table, what: str) -> int:
    if value is None:
        return default % len(x)
    hits = np.flatnonzero(np.isclose(x, value, rtol=1e-9, atol=1e-12))
    if len(hits) != 1:
        raise FitError(f"{what} parameter value {value:g} matches {len(hits)} rows",
                       table.path, table.header_line,
                       hint=f"give one of {', '.join(f'{v:g}' for v in x)}")
    return int(hits[0])


def design_sweep(path: str | Path, *, parameter: str | int = 0,
                 quantities: Sequence[str] | None = None,
                 order: int | Literal["cv"] | None = "cv", max_order: int = 5,
                 goal: Goal = "minimum", tie_tolerance: float = 0.0,
                 change: bool = False, baseline: float | None = None,
                 final: float | None = None, format: str = "plain-table") -> DesignSweep:
    """Fit each quantity of a design-sweep table against its design parameter.

    Parameters
    ----------
    path : the table (first row a header with units, e.g. ``parm1 (deg),drag_x (N)``).
    parameter : the design-parameter column (name or index; default the first).
    quantities : the columns to analyse; default every force/moment column.
    order : polynomial order, ``"cv"`` to choose it by leave-one-out cross-validation
        (orders 1 … ``max_order``), or ``None`` for no fit (a two-row before/after table).
    goal : ``"minimum"`` (a drag) or ``"maximum"``.
    tie_tolerance : samples within this of the raw best [quantity's unit] are ties.
    change : report the change from ``baseline`` to ``final`` (parameter values; default
        the first and the last row), in percent of the baseline (seed 001 Table 15).

    Raises
    ------
    FitError : too few points for the order, or a second design parameter that varies
        (a 2-D sweep such as seed 001 Table 12 is out of scope).
    """
    path = str(path)
    if goal not in ("minimum", "maximum"):
        raise FitError(f"goal must be 'minimum' or 'maximum', not {goal!r}", path)
    table = registry.read(path, format=format, x_kind="position")
    pcol = _column(table, parameter)
    if quantities is None:
        qcols = [c for c in table.columns if c.index != pcol.index
                 and c.dimension in _QUANTITY_DIMENSIONS]
        if not qcols:
            raise ParseError("no force or moment column to analyse", path, table.header_line,
                             hint="name the quantities, or give their units (e.g. 'drag_x (N)')")
    else:
        qcols = [_column(table, q) for q in quantities]
    others = [c for c in table.columns if c.index != pcol.index
              and c.index not in {q.index for q in qcols}
              and c.dimension not in _QUANTITY_DIMENSIONS]
    varying = [c for c in others if np.ptp(c.values) > 0]
    if varying:
        raise FitError(f"design parameters '{pcol.name}' and "
                       f"{', '.join(repr(c.name) for c in varying)} both vary: a 2-D sweep "
                       "needs a 2-D fit, which is out of scope", path, table.header_line,
                       hint="split the table into one-parameter sweeps")
    x = _finite(pcol, table)
    results = []
    for q in qcols:
        y = _finite(q, table)
        fit = optimum = None
        if order is not None:
            fit = fit_polynomial(x, y, order, max_order, path, table.header_line)
            if not (np.isfinite(fit.coefficients).all() and np.isfinite(fit.covariance).all()):
                raise FitError(f"{q.name}: the polynomial fit overflows (values too large "
                               "for double precision)", path, table.header_line,
                               hint="check the units of the columns; rescale the values")
            optimum = _optimum(fit, x, goal)
            if optimum.at_boundary:
                warnings.warn(f"{path}: {q.name}: {optimum.note}", FitWarning, stacklevel=2)
        best_val = float(y.min() if goal == "minimum" else y.max())
        tied = np.flatnonzero(np.abs(y - best_val) <= tie_tolerance)
        raw = RawBest(tuple(float(x[i]) for i in tied), best_val,
                      tuple(table.line_of_row(int(i)) for i in tied))
        ch = None
        if change:
            i0 = _row_of(x, baseline, 0, table, "baseline")
            i1 = _row_of(x, final, -1, table, "final")
            if y[i0] == 0:
                raise FitError(f"{q.name}: the baseline value is 0; no percentage",
                               path, table.line_of_row(i0))
            pct = (y[i1] - y[i0]) / abs(y[i0]) * 100.0
            ch = Change(float(x[i0]), float(x[i1]), float(y[i0]), float(y[i1]),
                        float(pct), float(-pct))
        results.append(QuantitySweep(q.name, q.unit_text, fit, optimum, raw, ch))
    return DesignSweep(path, file_sha256(path), pcol.name, pcol.unit_text, goal, tuple(results))
