"""Rigid-body mass, Coriolis and restoring terms (Fossen 2021, §3.3 and §4.1).

Products of inertia follow Fossen's convention: the inertia tensor about a point is
I = [[Ix, −Ixy, −Ixz], [−Ixy, Iy, −Iyz], [−Ixz, −Iyz, Iz]] with Ixy = ∫xy dm etc. (positive
integrals).  ``products_sign="tensor"`` takes the off-diagonal tensor entries as given.
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Literal

import numpy as np

from auvmodel.pipeline.vehicle.kinematics import skew


@dataclass(frozen=True, eq=False)
class RigidBody:
    """Mass [kg], CG r_G [m], inertia tensor about the reference point I_o [kg m²],
    buoyancy: displaced volume [m³] and CB r_B [m] (both about the reference point)."""
    mass: float
    r_g: np.ndarray
    inertia_o: np.ndarray
    volume: float | None = None
    r_b: np.ndarray | None = None

    def __post_init__(self):
        for name in ("r_g", "inertia_o", "r_b"):
            v = getattr(self, name)
            if v is not None:
                a = np.array(v, float, copy=True)
                a.setflags(write=False)
                object.__setattr__(self, name, a)

    @property
    def inertia_g(self) -> np.ndarray:
        return self.inertia_o + self.mass * skew(self.r_g) @ skew(self.r_g)


def inertia_tensor(moments, products=(0.0, 0.0, 0.0),
                   products_sign: Literal["fossen", "tensor"] = "fossen") -> np.ndarray:
    """The 3×3 tensor from (Ix, Iy, Iz) and (Ixy, Ixz, Iyz)."""
    ix, iy, iz = moments
    ixy, ixz, iyz = products
    s = -1.0 if products_sign == "fossen" else 1.0
    return np.array([[ix, s * ixy, s * ixz], [s * ixy, iy, s * iyz], [s * ixz, s * iyz, iz]],
                    float)


def about_reference(mass: float, r_g, inertia, about: Literal["cg", "co"]) -> np.ndarray:
    """Inertia about the reference point: I_o = I_g − m S²(r_G) (parallel axes, eq. 3.37)."""
    inertia = np.asarray(inertia, float)
    if about == "co":
        return inertia
    return inertia - mass * skew(r_g) @ skew(r_g)


def mass_matrix(body: RigidBody) -> np.ndarray:
    """M_RB = [[m I, −m S(r_G)], [m S(r_G), I_o]] (Fossen eq. 3.44; seed 000 eq. 4)."""
    m, s = body.mass, skew(body.r_g)
    out = np.zeros((6, 6))
    out[:3, :3] = m * np.eye(3)
    out[:3, 3:] = -m * s
    out[3:, :3] = m * s
    out[3:, 3:] = body.inertia_o
    return out


def coriolis(body: RigidBody, nu) -> np.ndarray:
    """C_RB(ν), the parametrisation independent of linear velocity (Fossen eq. 3.60)."""
    nu = np.asarray(nu, float)
    nu2 = nu[3:]
    m, sg, s2 = body.mass, skew(body.r_g), skew(nu2)
    out = np.zeros((6, 6))
    out[:3, :3] = m * s2
    out[:3, 3:] = -m * s2 @ sg
    out[3:, :3] = m * sg @ s2
    out[3:, 3:] = -skew(body.inertia_o @ nu2)
    return out


def added_coriolis(ma, nu) -> np.ndarray:
    """C_A(ν) from the symmetric part of M_A (positive form), Fossen eq. 6.43."""
    a = 0.5 * (np.asarray(ma, float) + np.asarray(ma, float).T)
    nu = np.asarray(nu, float)
    f1 = a[:3, :3] @ nu[:3] + a[:3, 3:] @ nu[3:]
    f2 = a[3:, :3] @ nu[:3] + a[3:, 3:] @ nu[3:]
    out = np.zeros((6, 6))
    out[:3, 3:] = -skew(f1)
    out[3:, :3] = -skew(f1)
    out[3:, 3:] = -skew(f2)
    return out


def restoring(eta, weight: float, buoyancy: float, r_g, r_b) -> np.ndarray:
    """g(η) for a submerged body, W = m·g, B = ρ·g·∇ (Fossen eq. 4.6).

    τ_restoring = −g(η).  With the CB above the CG (z_B < z_G, z down) a pitch or roll
    angle gives a righting moment; W ≠ B gives a net heave force.  (Seed 000 eq. 6 has a
    wrong sign and sin φ for cos φ in the pitch row; not used.)
    """
    _, _, _, phi, theta, _ = np.asarray(eta, float)
    xg, yg, zg = np.asarray(r_g, float)
    xb, yb, zb = np.asarray(r_b, float)
    w, b = weight, buoyancy
    sf, cf, st, ct = np.sin(phi), np.cos(phi), np.sin(theta), np.cos(theta)
    return np.array([
        (w - b) * st,
        -(w - b) * ct * sf,
        -(w - b) * ct * cf,
        -(yg * w - yb * b) * ct * cf + (zg * w - zb * b) * ct * sf,
        (zg * w - zb * b) * st + (xg * w - xb * b) * ct * cf,
        -(xg * w - xb * b) * ct * sf - (yg * w - yb * b) * st])


def restoring_jacobian(weight, buoyancy, r_g, r_b, eta0=None, step=1e-7) -> np.ndarray:
    """∂g/∂η at η₀ (central differences; g is smooth), for linear models."""
    eta0 = np.zeros(6) if eta0 is None else np.asarray(eta0, float)
    out = np.zeros((6, 6))
    for k in range(6):
        d = np.zeros(6)
        d[k] = step
        out[:, k] = (restoring(eta0 + d, weight, buoyancy, r_g, r_b)
                     - restoring(eta0 - d, weight, buoyancy, r_g, r_b)) / (2 * step)
    return out


def transform_h(r) -> np.ndarray:
    """H(r), the system transformation moving a 6×6 matrix from one point to another:
    M' = H(r)ᵀ M H(r) (Fossen eq. 7.18)."""
    h = np.eye(6)
    h[:3, 3:] = skew(r).T
    return h


def ned_model(m, d, g, eta):
    """M*, D*, g* in NED: M* = J⁻ᵀ M J⁻¹, D* = J⁻ᵀ D J⁻¹, g* = J⁻ᵀ g (Fossen eq. 7.200)."""
    from auvmodel.pipeline.vehicle.kinematics import jacobian
    j_inv = np.linalg.inv(jacobian(eta))
    return j_inv.T @ m @ j_inv, j_inv.T @ d @ j_inv, j_inv.T @ np.asarray(g)
