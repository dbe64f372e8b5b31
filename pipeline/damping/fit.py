"""Damping fits: F = D_L·v + D_Q·v|v| by non-negative least squares through the origin.

Model and statistics follow seed 000 Table 8, which reproduces exactly this way:

* NNLS through the origin: a physically impossible negative term is pinned at zero and
  reported as dropped (the CISCREA heave fit is such a case).
* RMSE in the MATLAB curve-fitting convention, sqrt(SSE / (n − p)), with the zero-speed
  point counted as an observation when the sweep has none, and p the number of
  coefficients left in the model.
* Standard errors and 95 % intervals from the real points only, with n − p degrees of
  freedom (Student t); a dropped coefficient has no interval.

Model selection (``model="auto"``): the model with the lowest RMSE (MATLAB convention,
which already charges each extra coefficient one degree of freedom) among ``both``,
``linear`` and ``quadratic``; a tie goes to the model with fewer coefficients.

Both directions present (seed 000 yaw left/right, seed 001 Z+/Z−): one fit per direction on
|v|, and a symmetric nominal = their mean, with half their difference carried as margin.
"""
from __future__ import annotations

import warnings
from dataclasses import dataclass
from typing import Literal

import numpy as np
from scipy import optimize, special

from auvmodel.parsers.errors import FitError, FitWarning

from auvmodel.pipeline.damping.sweep import (DragSweep, RowLocations, distinct_at_most,
                                             take_locations)

Model = Literal["both", "linear", "quadratic", "auto"]
TERMS = ("linear", "quadratic")
_COLUMNS = {"both": (0, 1), "linear": (0,), "quadratic": (1,)}


@dataclass(frozen=True)
class Coefficient:
    """One fitted coefficient (a positive D entry)."""
    value: float
    state: Literal["fitted", "dropped", "excluded"]
    stderr: float | None = None
    ci95: tuple[float, float] | None = None
    unconstrained: float | None = None       # ordinary least squares, for a dropped term


@dataclass(frozen=True, eq=False)
class DirectionFit:
    """The fit of one direction of motion (+1 forward/starboard/down, −1 the other way)."""
    direction: int
    model: str
    linear: Coefficient
    quadratic: Coefficient
    rmse: float                # sqrt(SSE/(n - p)), zero-speed point counted
    rms: float                 # sqrt(SSE/n_real)
    n_points: int              # real points
    n_observations: int        # with the zero-speed point
    p: int
    speeds: np.ndarray         # |v| of the real points
    forces: np.ndarray         # |R| of the real points
    residuals: np.ndarray      # |R| − model(|v|)
    where: tuple[str, ...]     # or a RowLocations for a long sweep
    speed_range: tuple[float, float]

    def coefficient(self, term: str) -> Coefficient:
        return getattr(self, term)

    def predict(self, speed) -> np.ndarray:
        v = np.asarray(speed, float)
        return self.linear.value * v + self.quadratic.value * v * np.abs(v)


@dataclass(frozen=True, eq=False)
class DampingFit:
    """A source's damping for one DOF: its direction fits and their symmetric nominal."""
    dof: str
    source: str
    directions: tuple[DirectionFit, ...]
    linear: float
    quadratic: float
    half_difference: tuple[float, float]     # (linear, quadratic), 0 for one direction

    @property
    def speed_range(self) -> tuple[float, float]:
        return (min(d.speed_range[0] for d in self.directions),
                max(d.speed_range[1] for d in self.directions))


LARGEST = 1e100         # |force| (and |speed|^2) above this is a damaged value, not data
GRAM_ROWS = 50_000      # above this many points the fit works on sums, not on the n×2 matrix


def _fit_once(v, r, model: str):
    if len(v) > GRAM_ROWS:
        return _fit_once_gram(v, r, model)
    a_full = np.column_stack([v, v * np.abs(v)])
    cols = _COLUMNS[model]
    a = a_full[:, cols]
    coef, _ = optimize.nnls(a, r)
    ols = np.linalg.lstsq(a, r, rcond=None)[0]
    full = np.zeros(2)
    full[list(cols)] = coef
    resid = r - a_full @ full
    return full, ols, cols, resid


def _gram(v, r, cols):
    """AᵀA and Aᵀr of the columns ``cols`` of A = [v, v|v|], by sums over the points (no
    n×2 matrix: memory stays at a few columns however long the sweep)."""
    basis = (v, v * np.abs(v))
    a = [basis[c] for c in cols]
    gram = np.array([[float(x @ y) for y in a] for x in a])
    return gram, np.array([float(x @ r) for x in a]), basis


def _nnls_normal(gram: np.ndarray, rhs: np.ndarray) -> np.ndarray:
    """min ‖A c − r‖², c ≥ 0, from AᵀA and Aᵀr: with one or two unknowns the solution is
    the best of the feasible stationary points on each face (zero, one term, both), which
    is what an active-set NNLS converges to."""
    k = len(rhs)
    best, best_cost = np.zeros(k), 0.0
    faces = [[0], [1], [0, 1]] if k == 2 else [[0]]
    for face in faces:
        g = gram[np.ix_(face, face)]
        try:
            c_face = np.linalg.solve(g, rhs[face])
        except np.linalg.LinAlgError:
            continue
        if np.any(c_face < 0):
            continue
        c = np.zeros(k)
        c[face] = c_face
        cost = float(c @ gram @ c - 2.0 * c @ rhs)
        if cost < best_cost:
            best, best_cost = c, cost
    return best


def _fit_once_gram(v, r, model: str):
    """``_fit_once`` for long sweeps: the same NNLS and OLS through the normal equations,
    the residuals in one vectorised pass."""
    cols = _COLUMNS[model]
    gram, rhs, basis = _gram(v, r, cols)
    coef = _nnls_normal(gram, rhs)
    ols = np.linalg.lstsq(gram, rhs, rcond=None)[0]
    full = np.zeros(2)
    full[list(cols)] = coef
    resid = r - full[0] * basis[0] - full[1] * basis[1]
    return full, ols, cols, resid


def _magnitudes(v, r) -> tuple[np.ndarray, np.ndarray]:
    """|v| and R signed so that a dissipative point has R > 0 (zero speed counts as such)."""
    v, r = np.asarray(v, float), np.asarray(r, float)
    magnitude = np.abs(r)
    np.negative(magnitude, out=magnitude, where=r * v < 0)
    return np.abs(v), magnitude


def fit_coefficients(v: np.ndarray, r: np.ndarray, model: Model = "both") -> tuple[float, float]:
    """The (linear, quadratic) values ``fit_direction`` returns, without its statistics.

    For resampling loops (the pool's Monte Carlo refits a direction thousands of times):
    the same NNLS, none of the standard errors, t quantiles or warnings."""
    if model == "auto":
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", FitWarning)
            f = fit_direction(v, r, +1, model)
        return f.linear.value, f.quadratic.value
    full = _fit_once(*_magnitudes(v, r), model)[0]
    return float(max(full[0], 0.0)), float(max(full[1], 0.0))


def fit_direction(v: np.ndarray, r: np.ndarray, direction: int, model: Model = "both",
                  where: tuple[str, ...] = (), dof: str = "", source: str = "") -> DirectionFit:
    """Fit one direction's points (``v`` and ``r`` of the same sign) on |v| and |R|."""
    # non-finite, or beyond any physical value (v|v| overflows, and scipy's nnls crashes
    # the interpreter on a force of 1e308)
    with np.errstate(invalid="ignore"):
        bad = ~(np.abs(r) <= LARGEST) | ~(np.abs(v) <= LARGEST ** 0.5)
    if bad.any():
        k = int(np.argmax(bad))
        try:
            at = f" at {where[k]}"
        except (IndexError, TypeError, KeyError):
            at = ""
        raise FitError(f"{dof}: the point{at} of {source or 'the sweep'} (speed {v[k]:g}, "
                       f"force {r[k]:g}) is not finite or beyond any physical value",
                       hint="repair or drop the point")
    v, r = _magnitudes(v, r)
    if model == "auto":
        with warnings.catch_warnings():          # only the chosen model's doubts are news
            warnings.simplefilter("ignore", FitWarning)
            fits = [fit_direction(v, r, direction, m, where, dof, source) for m in
                    ("linear", "quadratic", "both")]
        fits = [f for f in fits if np.isfinite(f.rmse)]
        if not fits:
            raise FitError(f"{dof}: too few points for any model")
        best = min(fits, key=lambda f: (round(f.rmse, 12), f.p))
        return fit_direction(v, r, direction, best.model, where, dof, source)
    n_real = len(v)
    n_obs = n_real + (0 if np.any(v == 0) else 1)
    full, ols, cols, resid = _fit_once(v, r, model)
    active = [c for c in cols if full[c] > 0]
    p = len(active)
    sse = float(resid @ resid)
    rmse = float(np.sqrt(sse / (n_obs - p))) if n_obs > p else float("nan")
    rms = float(np.sqrt(sse / n_real)) if n_real else float("nan")
    cov = None
    if p and n_real > p:
        if n_real > GRAM_ROWS:
            xtx = _gram(v, r, active)[0]
        else:
            x = np.column_stack([v, v * np.abs(v)])[:, active]
            xtx = x.T @ x
        cov = sse / (n_real - p) * np.linalg.inv(xtx)
        t = float(special.stdtrit(n_real - p, 0.975))   # t quantile; scipy.stats costs 1 s
    coefs = []
    for k, term in enumerate(TERMS):
        if k not in cols:
            coefs.append(Coefficient(0.0, "excluded"))
        elif full[k] <= 0:
            unc = float(ols[cols.index(k)])
            coefs.append(Coefficient(0.0, "dropped", unconstrained=unc))
            why = "a negative damping" if unc < 0 else "no better than zero"
            warnings.warn(f"{source} {dof}: {term} term dropped: unconstrained least squares "
                          f"gives {unc:.4g}, {why}", FitWarning, stacklevel=2)
        else:
            se = ci = None
            if cov is not None:
                se = float(np.sqrt(cov[active.index(k), active.index(k)]))
                ci = (float(full[k] - t * se), float(full[k] + t * se))
            coefs.append(Coefficient(float(full[k]), "fitted", se, ci))
    where = where if isinstance(where, RowLocations) else tuple(where)
    return DirectionFit(direction, model, coefs[0], coefs[1], rmse, rms, n_real, n_obs, p, v, r,
                        resid, where, (0.0, float(v.max()) if n_real else 0.0))


def fit_sweep(sweep: DragSweep, model: Model = "both") -> DampingFit:
    """Fit a sweep: one fit per direction present, and their symmetric nominal."""
    v, r = sweep.speeds, sweep.forces
    fits = []
    for direction in (+1, -1):
        mask = (np.sign(v) == direction) | (v == 0)
        if not np.any(np.sign(v) == direction):
            continue
        if mask.all():                 # one direction only: no copies of a long sweep
            where, moving, forces = sweep.where, v, r
        else:
            pts = np.flatnonzero(mask)
            where, moving, forces = take_locations(sweep.where, pts), v[pts], r[pts]
        needed = 1 if model in ("linear", "quadratic") else 2
        n_distinct = distinct_at_most(moving[moving != 0], needed)
        if n_distinct < needed:
            raise FitError(f"{sweep.dof}: {n_distinct} distinct speed(s) in direction "
                           f"{direction:+d}; the {model} model needs at least {needed}",
                           sweep.inputs[0].path if sweep.inputs else None,
                           hint="add runs at more speeds or choose --model linear/quadratic")
        fits.append(fit_direction(moving, forces, direction, model, where, sweep.dof,
                                  sweep.source))
    lin = float(np.mean([f.linear.value for f in fits]))
    quad = float(np.mean([f.quadratic.value for f in fits]))
    half = (0.0, 0.0)
    if len(fits) == 2:
        half = (abs(fits[0].linear.value - fits[1].linear.value) / 2,
                abs(fits[0].quadratic.value - fits[1].quadratic.value) / 2)
    return DampingFit(sweep.dof, sweep.source, tuple(fits), lin, quad, half)
