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
