"""Transient correction of pool runs: the vehicle is not yet at steady speed between the
marks (seed 000 assumes it is).  Each run is simulated from rest under its constant thrust,
(M + M_A)·v̇ = T − D_L·v − D_Q·v², and the damping that reproduces the measured crossing
times is solved for.  It needs where the run started: ``frame_thrust_on`` (the frame the
thrust came on) or ``runup`` (distance travelled before the first mark).
"""
from __future__ import annotations

import math

import numpy as np
from scipy.optimize import least_squares

from auvmodel.parsers.errors import FitError

from auvmodel.pipeline.experiments.pool import PoolRun


def speed_from_rest(t, mass: float, thrust: float, lin: float, quad: float) -> np.ndarray:
    """v(t) of m·v̇ = T − D_L v − D_Q v², v(0) = 0 (closed form)."""
    t = np.asarray(t, float)
    if quad <= 1e-12 * max(lin, 1e-12):
        if lin <= 0:
            return thrust / mass * t
        return thrust / lin * (1.0 - np.exp(-lin * t / mass))
    disc = math.sqrt(lin * lin + 4.0 * quad * thrust)
    v1, v2 = (-lin + disc) / (2 * quad), (-lin - disc) / (2 * quad)   # v1 > 0 > v2
    r = (v1 / v2) * np.exp(-quad * (v1 - v2) * t / mass)
    return (v1 - r * v2) / (1.0 - r)


def _distance_curve(mass, thrust, lin, quad, t_max, n=4000):
    t = np.linspace(0.0, t_max, n)
    v = speed_from_rest(t, mass, thrust, lin, quad)
    x = np.concatenate([[0.0], np.cumsum(0.5 * (v[1:] + v[:-1]) * np.diff(t))])
    return t, x


def predicted_elapsed(run: PoolRun, mass: float, lin: float, quad: float) -> float:
    """Time between the marks the model predicts for this run [s]."""
    src = run.source
    v_ss = speed_from_rest(1e9, mass, run.thrust, lin, quad)
    if src.runup is not None:
        start, end = src.runup, src.runup + run.distance
        t_max = 20.0 * mass / max(lin + quad * v_ss, 1e-9) + 3.0 * end / max(v_ss, 1e-9)
        t, x = _distance_curve(mass, run.thrust, lin, quad, t_max)
        return float(np.interp(end, x, t) - np.interp(start, x, t))
    on = thrust_on_time(run)
    t_s = on_to_start = (src.frame_start - src.frame_thrust_on) / run.rate if on is None else on
    t, x = _distance_curve(mass, run.thrust, lin, quad, t_s + 3 * run.elapsed + 10.0)
    target = float(np.interp(t_s, t, x)) + run.distance
    del on_to_start
    return float(np.interp(target, x, t) - t_s)


def thrust_on_time(run: PoolRun) -> float | None:
    """Seconds from thrust on to the first mark, when the log gives them in seconds."""
    src = run.source
    if src.t_thrust_on is not None and src.t_start is not None:
        return src.t_start - src.t_thrust_on
    return None


def require_start(runs: list[PoolRun]) -> None:
    for r in runs:
        src = r.source
        if src.runup is None and src.frame_thrust_on is None and src.t_thrust_on is None:
            raise FitError(f"run '{r.run}': the transient correction needs where the run "
                           "started", src.path, src.line,
                           hint="give frame_thrust_on (or t_thrust_on) or runup for every "
                                "run, or fit without --transient")


def correct(runs: list[PoolRun], mass: float, start: tuple[float, float]) -> dict:
    """(D_L, D_Q) ≥ 0 that reproduce the measured crossing times of one DOF and direction."""
    require_start(runs)
    if mass <= 0:
        raise FitError("the transient correction needs the DOF's inertia M + M_A > 0",
                       hint="write the rigid-body and added-mass blocks, or give --inertia")
    measured = np.array([r.elapsed for r in runs])

    def residuals(p):
        pred = np.array([predicted_elapsed(r, mass, p[0], p[1]) for r in runs])
        return (pred - measured) / measured

    x0 = np.maximum(np.asarray(start, float), 1e-6)
    sol = least_squares(residuals, x0, bounds=([0.0, 0.0], [np.inf, np.inf]), x_scale="jac")
    return {"linear": float(sol.x[0]), "quadratic": float(sol.x[1]),
            "residual_rms_percent": float(100 * np.sqrt(np.mean(sol.fun ** 2))),
            "inertia": mass, "converged": bool(sol.success)}
