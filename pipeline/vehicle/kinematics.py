"""Kinematics of the body frame (Fossen 2021, Handbook of Marine Craft Hydrodynamics, §2.2).

η = [x, y, z, φ, θ, ψ] in NED, ν = [u, v, w, p, q, r] in the body frame (x forward,
y starboard, z down); η̇ = J(Θ)ν with J = diag(R(Θ), T(Θ)) (eq. 2.40).  Seed 000 eq. 1
writes ν = J(Θ)η and prints T(Θ) with errors; this module follows Fossen.
"""
from __future__ import annotations

import numpy as np


def skew(a) -> np.ndarray:
    """S(a) with S(a)b = a × b (Fossen eq. 2.10)."""
    x, y, z = np.asarray(a, float)
    return np.array([[0.0, -z, y], [z, 0.0, -x], [-y, x, 0.0]])


def rotation(phi: float, theta: float, psi: float) -> np.ndarray:
    """R(Θ), body → NED, zyx convention (Fossen eq. 2.18)."""
    cf, sf = np.cos(phi), np.sin(phi)
    ct, st = np.cos(theta), np.sin(theta)
    cp, sp = np.cos(psi), np.sin(psi)
    return np.array([
        [cp * ct, -sp * cf + cp * st * sf, sp * sf + cp * cf * st],
        [sp * ct, cp * cf + sf * st * sp, -cp * sf + st * sp * cf],
        [-st, ct * sf, ct * cf]])


def euler_rates(phi: float, theta: float) -> np.ndarray:
    """T(Θ) with Θ̇ = T(Θ)ω (Fossen eq. 2.28); singular at θ = ±90°."""
    cf, sf = np.cos(phi), np.sin(phi)
    ct, tt = np.cos(theta), np.tan(theta)
    if abs(ct) < 1e-9:
        raise ValueError("T(Θ) is singular at θ = ±90°")
    return np.array([[1.0, sf * tt, cf * tt], [0.0, cf, -sf], [0.0, sf / ct, cf / ct]])


def jacobian(eta) -> np.ndarray:
    """J(Θ) = diag(R(Θ), T(Θ)), η̇ = J(Θ)ν (Fossen eq. 2.40)."""
    _, _, _, phi, theta, psi = np.asarray(eta, float)
    j = np.zeros((6, 6))
    j[:3, :3] = rotation(phi, theta, psi)
    j[3:, 3:] = euler_rates(phi, theta)
    return j


# --- unit quaternions (Fossen 2021 §2.2.2) -------------------------------------------------
# q = [η, ε₁, ε₂, ε₃] with η the real part; R(q) body → NED, q̇ = T_q(q)ω.  Unlike the Euler
# angles they have no singular attitude, so the simulations integrate q and report Θ from it.

def quaternion_from_euler(phi: float, theta: float, psi: float) -> np.ndarray:
    """q of the zyx Euler angles (Fossen eq. 2.84 in closed form), η ≥ 0."""
    cf, sf = np.cos(phi / 2), np.sin(phi / 2)
    ct, st = np.cos(theta / 2), np.sin(theta / 2)
    cp, sp = np.cos(psi / 2), np.sin(psi / 2)
    q = np.array([cp * ct * cf + sp * st * sf, cp * ct * sf - sp * st * cf,
                  cp * st * cf + sp * ct * sf, sp * ct * cf - cp * st * sf])
    return q if q[0] >= 0 else -q


def quaternion_rotation(q) -> np.ndarray:
    """R(q), body → NED (Fossen eq. 2.72); q need not be exactly unit (it is normalised)."""
    q = np.asarray(q, float)
    eta, e1, e2, e3 = q / np.linalg.norm(q)
    return np.array([
        [1 - 2 * (e2 * e2 + e3 * e3), 2 * (e1 * e2 - e3 * eta), 2 * (e1 * e3 + e2 * eta)],
        [2 * (e1 * e2 + e3 * eta), 1 - 2 * (e1 * e1 + e3 * e3), 2 * (e2 * e3 - e1 * eta)],
        [2 * (e1 * e3 - e2 * eta), 2 * (e2 * e3 + e1 * eta), 1 - 2 * (e1 * e1 + e2 * e2)]])


def quaternion_rates(q) -> np.ndarray:
    """T_q(q), 4×3, with q̇ = T_q(q)ω (Fossen eq. 2.78); defined at every attitude."""
    eta, e1, e2, e3 = np.asarray(q, float)
    return 0.5 * np.array([[-e1, -e2, -e3], [eta, -e3, e2], [e3, eta, -e1], [-e2, e1, eta]])


def euler_from_rotation(r) -> tuple[float, float, float]:
    """(φ, θ, ψ) of R (zyx, Fossen eq. 2.110).  At θ = ±90° only φ ∓ ψ is defined: φ is
    then reported as 0 and the whole rotation about z goes into ψ (R is reproduced)."""
    r = np.asarray(r, float)
    theta = float(-np.arcsin(np.clip(r[2, 0], -1.0, 1.0)))
    if np.hypot(r[2, 1], r[2, 2]) < 1e-12:           # gimbal lock: φ and ψ not separable
        return 0.0, theta, float(np.arctan2(-r[0, 1], r[1, 1]))
    return (float(np.arctan2(r[2, 1], r[2, 2])), theta, float(np.arctan2(r[1, 0], r[0, 0])))


def euler_from_quaternion(q) -> tuple[float, float, float]:
    """(φ, θ, ψ) of a unit quaternion, through R(q)."""
    return euler_from_rotation(quaternion_rotation(q))
