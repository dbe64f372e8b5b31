"""Thrust allocation: from a generalised force τ to the thrusts f of the thrusters.

With the thrust configuration matrix T (6×n, :mod:`auvmodel.pipeline.vehicle.thrusters`,
τ = T·f) and per-thruster limits f_min ≤ f ≤ f_max [N] (Fossen 2021, *Handbook of Marine
Craft Hydrodynamics and Motion Control*, 2nd ed., §11.2 "Control allocation"):

* **unconstrained** — the least-squares, minimum-norm solution f = T⁺τ (Moore–Penrose
  pseudo-inverse; Fossen §11.2.2, T⁺ = Tᵀ(TTᵀ)⁻¹ when T has full row rank).  It reproduces
  every τ in the range of T and ignores the limits;
* **bounded** — f_min ≤ f ≤ f_max, by ``scipy.optimize.lsq_linear`` (bounded-variable least
  squares) either on τ itself (min ‖T·f − τ‖) or, by default, on τ scaled down to the edge of
  the attainable set (direction preserved).  Inside the attainable set the residual is zero
  (to round-off); outside it the thrusters saturate and the residual T·f − τ is what is
  missing.  When T⁺τ already respects the limits it is returned (minimum norm, exact);
* **rank and controlled DOFs** — rank T from its singular values; DOF k is *controlled* when
  the pure unit wrench e_k lies in the range of T (a wrench on that DOF alone can be made);
* **attainable wrench** — per DOF the largest and smallest τ_k with every other component
  held at zero (a linear programme, ``scipy.optimize.linprog`` with HiGHS); for two DOFs the
  attainable polygon {(τ_i, τ_j)} with the other four at zero, from the LP's support points.
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Literal

import numpy as np

from auvmodel.parsers.errors import AuvModelError
from auvmodel.parsers.records import DOFS

TOL = 1e-9
Priority = Literal["direction", "least-squares"]


class AllocationError(AuvModelError, ValueError):
    """The allocation cannot be computed as asked (shapes, limits, a DOF pair)."""


@dataclass(frozen=True, eq=False)
class Allocation:
    """Thrusts for a requested τ: what they give and what is missing.

    Attributes
    ----------
    thrust : f [N] per thruster.
    requested, achieved : τ asked for and T·f [N | N m].
    residual : achieved − requested; ``norm`` its Euclidean norm.
    saturated : per thruster, at (within 1e-9 N of) a limit.
    exact : the residual is below ``TOL`` (relative to max(1, ‖τ‖)).
    method : "pseudo-inverse" or "bounded least squares".
    """
    thrust: np.ndarray
    requested: np.ndarray
    achieved: np.ndarray
    residual: np.ndarray
    saturated: np.ndarray
    exact: bool
    method: str

    def __post_init__(self):
        for name in ("thrust", "requested", "achieved", "residual", "saturated"):
            a = np.array(getattr(self, name), copy=True)
            a.setflags(write=False)
            object.__setattr__(self, name, a)

    @property
    def norm(self) -> float:
        return float(np.linalg.norm(self.residual))


def _check(T, f_min=None, f_max=None):
    T = np.asarray(T, float)
    if T.ndim != 2 or T.shape[0] != 6 or T.shape[1] < 1:
        raise AllocationError(f"the configuration matrix must be 6×n, not {T.shape}")
    if f_min is None:
        return T, None, None
    lo, hi = np.asarray(f_min, float), np.asarray(f_max, float)
    if lo.shape != (T.shape[1],) or hi.shape != lo.shape or np.any(lo > hi):
        raise AllocationError("thrust limits must be one [low ≤ high] pair per thruster")
    return T, lo, hi


def pseudo_inverse(T, tau) -> np.ndarray:
    """f = T⁺τ: least squares, minimum norm, limits ignored (Fossen 2021 §11.2.2)."""
    T, _, _ = _check(T)
    return np.linalg.pinv(T) @ np.asarray(tau, float)


def allocate(T, tau, f_min, f_max, priority: Priority = "direction") -> Allocation:
    """Bounded allocation of τ with f_min ≤ f ≤ f_max (module docstring).

    Parameters
    ----------
    T : (6, n) configuration matrix [N | N m per N].
    tau : requested generalised force [N | N m].
    f_min, f_max : thrust limits per thruster [N].
    priority : ``"direction"`` — the part of τ outside the range of T is dropped, the rest
        scaled down by the largest α ≤ 1 that the limits allow (a yaw command stays a pure
        yaw moment when it saturates; Fossen 2021 §11.2.3's direction-preserving
        saturation); ``"least-squares"`` — min ‖T·f − τ‖ (``lsq_linear``): the smallest
        residual, which may trade one DOF for another.

    Inside the attainable set both give T·f = τ to round-off.
    """
    from scipy.optimize import lsq_linear
    T, lo, hi = _check(T, f_min, f_max)
    if priority not in ("direction", "least-squares"):
        raise AllocationError(f"unknown allocation priority {priority!r}",
                              hint="direction or least-squares")
    tau = np.asarray(tau, float).reshape(6)
    pinv = np.linalg.pinv(T)
    f = pinv @ tau
    method = "pseudo-inverse"
    if np.any(f < lo - 1e-12) or np.any(f > hi + 1e-12):
        target = tau
        if priority == "direction":
            target = T @ f                      # τ projected onto the range of T
            alpha = _largest_scale(T, lo, hi, target)
            target = alpha * target
        # bounded-variable least squares is an exact active-set method: an attainable
        # target comes back to round-off (the LP's α only to its feasibility tolerance)
        res = lsq_linear(T, target, bounds=(lo, hi), method="bvls", tol=1e-14)
        f = np.clip(res.x, lo, hi)
        method = ("direction-preserving saturation" if priority == "direction"
                  else "bounded least squares")
    achieved = T @ f
    residual = achieved - tau
    sat = (np.abs(f - lo) <= 1e-9) | (np.abs(f - hi) <= 1e-9)
    exact = float(np.linalg.norm(residual)) <= TOL * max(1.0, float(np.linalg.norm(tau)))
    return Allocation(f, tau, achieved, residual, sat, exact, method)


def _largest_scale(T, lo, hi, target) -> float:
    """max α ∈ [0, 1] with T·f = α·target for some f inside the limits (an LP)."""
    from scipy.optimize import linprog
    n = T.shape[1]
    c = np.r_[np.zeros(n), -1.0]
    a_eq = np.c_[T, -target]
    res = linprog(c, A_eq=a_eq, b_eq=np.zeros(6), bounds=list(zip(lo, hi)) + [(0.0, 1.0)],
                  method="highs")
    if res.status != 0:                       # α = 0, f = 0 is always feasible
        raise AllocationError(f"the saturation programme failed: {res.message}")
    return float(min(max(res.x[-1], 0.0), 1.0))


@dataclass(frozen=True)
class Controllability:
    """rank T, the DOFs a pure wrench can be made on, and those it cannot."""
    rank: int
    singular_values: tuple[float, ...]
    controlled: tuple[str, ...]
    uncontrolled: tuple[str, ...]


def controllability(T, tol: float = TOL) -> Controllability:
    """Rank of T (singular values above tol·σ_max) and, per DOF, whether e_k ∈ range(T)."""
    T, _, _ = _check(T)
    s = np.linalg.svd(T, compute_uv=False)
    rank = int(np.sum(s > tol * max(s[0], 1e-300)))
    proj = T @ np.linalg.pinv(T)                      # orthogonal projector onto range(T)
    ok = [np.linalg.norm(proj[:, k] - np.eye(6)[:, k]) <= 1e-7 for k in range(6)]
    return Controllability(rank, tuple(float(x) for x in s),
                           tuple(d for d, c in zip(DOFS, ok) if c),
                           tuple(d for d, c in zip(DOFS, ok) if not c))


@dataclass(frozen=True)
class DofLimit:
    """The largest and smallest τ_k with the other five at zero, and the thrusts for each."""
    dof: str
    maximum: float
    minimum: float
    thrust_at_maximum: tuple[float, ...]
    thrust_at_minimum: tuple[float, ...]


def _extreme(T, lo, hi, c, keep_zero) -> tuple[float, np.ndarray]:
    from scipy.optimize import linprog
    a_eq = T[keep_zero] if keep_zero else None
    b_eq = np.zeros(len(keep_zero)) if keep_zero else None
    res = linprog(-c, A_eq=a_eq, b_eq=b_eq, bounds=list(zip(lo, hi)), method="highs")
    if res.status != 0:          # f = 0 is always feasible, so only a solver failure is left
        raise AllocationError(f"the attainable-wrench programme failed: {res.message}")
    return float(c @ res.x), res.x


def attainable_wrench(T, f_min, f_max) -> dict[str, DofLimit]:
    """Per DOF the attainable range of τ_k with every other DOF at zero [N | N m]."""
    T, lo, hi = _check(T, f_min, f_max)
    out = {}
    for k, dof in enumerate(DOFS):
        others = [j for j in range(6) if j != k]
        top, f_top = _extreme(T, lo, hi, T[k], others)
        low, f_low = _extreme(T, lo, hi, -T[k], others)
        # exact zeros for a DOF no thruster reaches (the LP returns ±1e-17)
        top, low = (0.0 if abs(x) < 1e-12 else x for x in (top, -low))
        out[dof] = DofLimit(dof, top, low, tuple(map(float, f_top)), tuple(map(float, f_low)))
    return out


def attainable_polygon(T, f_min, f_max, pair: tuple[str, str], directions: int = 720,
                       ) -> np.ndarray:
    """Vertices (m×2, anticlockwise) of {(τ_i, τ_j): τ = T·f, limits, other DOFs zero}.

    The set is a convex polygon (a projection of the thrust box cut by the four equality
    constraints); each support direction's LP optimum is one of its vertices, so with
    ``directions`` evenly spaced directions every vertex whose normal cone is wider than
    2π/directions is found.  A DOF no thruster reaches collapses the polygon to a segment.
    """
    T, lo, hi = _check(T, f_min, f_max)
    if len(pair) != 2 or pair[0] == pair[1] or not set(pair) <= set(DOFS):
        raise AllocationError(f"a DOF pair is two different DOFs of {', '.join(DOFS)}, "
                              f"not {pair}")
    i, j = DOFS.index(pair[0]), DOFS.index(pair[1])
    others = [k for k in range(6) if k not in (i, j)]
    pts = []
    for a in np.linspace(0.0, 2 * np.pi, directions, endpoint=False):
        _, f = _extreme(T, lo, hi, np.cos(a) * T[i] + np.sin(a) * T[j], others)
        pts.append((T[i] @ f, T[j] @ f))
    pts = np.unique(np.round(np.array(pts), 12), axis=0)
    if len(pts) < 3:
        return pts
    return _hull(pts)


def _hull(pts: np.ndarray) -> np.ndarray:
    """Andrew's monotone chain: the convex hull, anticlockwise (a segment stays a segment)."""
    p = sorted(map(tuple, pts))

    def half(seq):
        out = []
        for q in seq:
            while len(out) >= 2 and ((out[-1][0] - out[-2][0]) * (q[1] - out[-2][1])
                                     - (out[-1][1] - out[-2][1]) * (q[0] - out[-2][0])) <= 1e-12:
                out.pop()
            out.append(q)
        return out
    lower, upper = half(p), half(reversed(p))
    return np.array(lower[:-1] + upper[:-1])


__all__ = ["Allocation", "AllocationError", "Controllability", "DofLimit", "allocate",
           "attainable_polygon", "attainable_wrench", "controllability", "pseudo_inverse"]
