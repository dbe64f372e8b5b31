"""The damping law with off-diagonal terms, and whether each consumer's law dissipates.

The spec's law (positive D entries, Fossen body axes at the reference point)::

    τ_damp = −(D_L ν + D_Q (|ν| ∘ ν)),      D_Q(i, j) multiplies |ν_j| ν_j

The diagonal comes from ``damping.<dof>.nominal`` (the merge), the off-diagonal terms from
``damping_matrix`` (coupling sources: ``cfd steady`` cross derivatives, a manifest block, an
import).  gz-sim's Hydrodynamics system applies exactly this law (``<xRabsR>``-style terms:
quadAbs[i][j][j]·|v_j|·v_j, ``HydrodynamicsUtils.hh`` ``buildDampingMatrix``); UUV
Simulator's ``HMFossen`` uses the full D_L but only diag(D_Q) (``ComputeDampingMatrix``).

Dissipativity is a property of the law a consumer applies, not of D_Q + D_Qᵀ: the power
P(ν) = ν·D_L ν + ν·D_Q(|ν|∘ν) must be ≥ 0 for every ν.  The linear part is a quadratic form
(eigenvalues of D_L + D_Lᵀ); the quadratic part is a cubic form, homogeneous of degree 3,
so its sign is decided on the unit sphere.  Young's inequality gives a sufficient test,
|ν_i| ν_j² ≤ ⅓|ν_i|³ + ⅔|ν_j|³, hence P_Q ≥ Σ_k |ν_k|³ (D_kk − ⅓Σ_{j≠k}|D_kj| −
⅔Σ_{i≠k}|D_ik|); when it fails, a seeded search over the sphere looks for a velocity that
injects energy and reports it.
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Literal

import numpy as np

from auvmodel.parsers.records import DOFS

Consumer = Literal["auvmodel", "gz-sim", "uuv"]
RTOL = 1e-9


@dataclass(frozen=True, eq=False)
class DampingLaw:
    """D_L and D_Q as full 6×6 matrices [N s/m … | N s²/m² …], positive entries."""
    linear: np.ndarray
    quadratic: np.ndarray

    def __post_init__(self):
        for name in ("linear", "quadratic"):
            a = np.array(getattr(self, name), float, copy=True).reshape(6, 6)
            a.setflags(write=False)
            object.__setattr__(self, name, a)

    @classmethod
    def diagonal(cls, linear, quadratic, linear_cross=None, quadratic_cross=None):
        """From per-DOF diagonals and optional off-diagonal matrices (diagonals ignored)."""
        def off(m):
            m = np.zeros((6, 6)) if m is None else np.asarray(m, float)
            return m - np.diag(np.diag(m))
        return cls(np.diag(np.asarray(linear, float)) + off(linear_cross),
                   np.diag(np.asarray(quadratic, float)) + off(quadratic_cross))

    def force(self, nu) -> np.ndarray:
        """D_L ν + D_Q(|ν|∘ν) [N | N m]; τ_damp is its negative."""
        nu = np.asarray(nu, float)
        return self.linear @ nu + self.quadratic @ (np.abs(nu) * nu)

    def matrix(self, nu) -> np.ndarray:
        """D(ν) = D_L + D_Q diag(|ν|), so that D(ν)ν is :meth:`force`."""
        return self.linear + self.quadratic * np.abs(np.asarray(nu, float))[None, :]

    def tangent(self, nu0) -> np.ndarray:
        """∂(force)/∂ν at ν₀ = D_L + 2 D_Q diag(|ν₀|) (the linearised damping)."""
        return self.linear + 2.0 * self.quadratic * np.abs(np.asarray(nu0, float))[None, :]

    @property
    def cross(self) -> bool:
        off = lambda m: m - np.diag(np.diag(m))          # noqa: E731
        return bool(np.any(off(self.linear)) or np.any(off(self.quadratic)))

    def for_consumer(self, consumer: Consumer) -> "DampingLaw":
        """The law the consumer applies: UUV Simulator keeps only diag(D_Q)."""
        if consumer == "uuv":
            return DampingLaw(self.linear, np.diag(np.diag(self.quadratic)))
        return self


@dataclass(frozen=True)
class Dissipation:
    """Whether a law dissipates: the worst linear eigenvalue and the worst cubic power."""
    dissipative: bool
    linear_min_eigenvalue: float
    quadratic_min_power: float                # min of ν·D_Q(|ν|∘ν) on |ν| = 1 found
    quadratic_proven: bool                    # the sufficient (Young) bound holds
    worst_velocity: tuple[float, ...] | None  # a unit ν with negative power, when found

    @property
    def message(self) -> str:
        if self.dissipative:
            return "dissipative"
        parts = []
        if self.linear_min_eigenvalue < 0:
            parts.append("linear: D_L + D_L^T has eigenvalue "
                         f"{2 * self.linear_min_eigenvalue:.4g}")
        if self.worst_velocity is not None:
            nu = ", ".join(f"{d} {v:.3g}" for d, v in zip(DOFS, self.worst_velocity) if v)
            parts.append(f"quadratic: the power nu.D_Q(|nu| nu) is "
                         f"{self.quadratic_min_power:.4g} at the unit velocity ({nu})")
        return "injects energy (" + "; ".join(parts) + ")"


def _cubic(q: np.ndarray, nu: np.ndarray) -> np.ndarray:
    """ν·D_Q(|ν|∘ν) for rows of ``nu``."""
    return np.einsum("ni,ij,nj->n", nu, q, np.abs(nu) * nu)


def _young_bound(q: np.ndarray) -> bool:
    a = np.abs(q - np.diag(np.diag(q)))
    return bool(np.all(np.diag(q) - a.sum(axis=1) / 3.0 - 2.0 * a.sum(axis=0) / 3.0
                       >= -RTOL * max(1.0, float(np.max(np.abs(q))))))


def dissipation(law: DampingLaw, samples: int = 20000, seed: int = 12) -> Dissipation:
    """Check ν·D(ν)ν ≥ 0 for all ν (see the module docstring for the method).

    The search is seeded (reproducible); it is only run when the sufficient bound fails.
    """
    lin, q = law.linear, law.quadratic
    scale_l = max(float(np.max(np.abs(lin))), np.finfo(float).tiny)
    eig = float(np.linalg.eigvalsh(0.5 * (lin + lin.T))[0])
    lin_ok = eig >= -RTOL * scale_l
    proven = _young_bound(q)
    worst, power = None, 0.0
    if not proven:
        rng = np.random.default_rng(seed)
        pts = rng.normal(size=(samples, 6))
        # the axes and the pairs of axes, where a cubic form's extremes often sit
        eye = np.eye(6)
        pairs = [s * eye[i] + t * eye[j] for i in range(6) for j in range(i + 1, 6)
                 for s in (1, -1) for t in (1, -1, 2, -2, 0.5, -0.5)]
        pts = np.vstack([pts, eye, -eye, np.array(pairs)])
        pts /= np.linalg.norm(pts, axis=1)[:, None]
        p = _cubic(q, pts)
        k = int(np.argmin(p))
        nu = pts[k]
        # a few steps of projected gradient descent from the best sample
        for _ in range(200):
            g = q @ (np.abs(nu) * nu) + 2.0 * np.abs(nu) * (q.T @ nu)
            step = nu - 0.05 * g / max(np.linalg.norm(g), 1e-300)
            step /= np.linalg.norm(step)
            if _cubic(q, step[None])[0] < _cubic(q, nu[None])[0]:
                nu = step
            else:
                break
        power = float(_cubic(q, nu[None])[0])
        if power < -RTOL * max(float(np.max(np.abs(q))), np.finfo(float).tiny):
            worst = tuple(float(x) for x in nu)
    return Dissipation(bool(lin_ok and worst is None), eig, power, proven, worst)
