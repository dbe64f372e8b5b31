"""Replay of logged τ through the velocity dynamics, vectorised over models and windows.

    M ν̇ + C(ν)ν + D_L ν + D_Q |ν|∘ν + g = τ            (Fossen 2021 eq. 7.181)

C(ν)ν is written from M alone (Fossen 2021 Thm. 3.2 / eq. 6.43, kinetic-energy form)::

    a = M[:3] ν,  b = M[3:] ν,   C(ν)ν = [ω × a ;  v × a + ω × b]

so the rigid-body and added-mass Coriolis terms of any M come out together.  g is given
per sample (from the logged attitude), not integrated: the replay compares body velocities,
which is what DVL and IMU measure.  Classical RK4 with τ and g over each grid step as
their mean and slope (a command switching inside a step is placed to second order).  Every
model × window pair integrates at once (numpy broadcasting), which is what makes the
output-error Jacobian affordable: p + 1 models of a 30-minute log in 10-s windows are one
pass of 500 steps, not p + 1 Python loops of 90,000.
"""
from __future__ import annotations

import numpy as np


def _cross_tensor() -> np.ndarray:
    """(36, 6) T with [C(ν)ν]_i = Σ_jk T[6j + k, i] ν_j (Mν)_k, from
    C(ν)ν = [ω × a ; v × a + ω × b], a = (Mν)[:3], b = (Mν)[3:]: one outer product and one
    matrix product per call instead of a dozen small gathers (the replay's inner loop is
    dominated by the number of numpy calls, not by their arithmetic)."""
    t = np.zeros((6, 6, 6))
    for i, (j, k) in enumerate(((1, 2), (2, 0), (0, 1))):      # x × y, component i
        for off_x, off_y, off_out in ((3, 0, 0), (0, 0, 3), (3, 3, 3)):
            t[off_x + j, off_y + k, off_out + i] += 1.0
            t[off_x + k, off_y + j, off_out + i] -= 1.0
    return t.reshape(36, 6)


_CROSS = _cross_tensor()


def _momentum(mass: np.ndarray, nu: np.ndarray) -> np.ndarray:
    if mass.ndim == 2:                                   # (P, 6) diagonal
        return mass[:, None, :] * nu
    return np.matmul(nu, np.swapaxes(mass, 1, 2))        # (P, 6, 6) full


def coriolis_force(mass: np.ndarray, nu: np.ndarray) -> np.ndarray:
    """C(ν)ν [N | N m] for models (P, 6) diagonal or (P, 6, 6) full and ν (P, W, 6)
    (module docstring)."""
    m_nu = _momentum(np.asarray(mass, float), nu)
    outer = nu[..., :, None] * m_nu[..., None, :]
    return outer.reshape(outer.shape[:-2] + (36,)) @ _CROSS


def replay(mass, linear, quadratic, tau, nu0, dt: float, g=None,
           linear_cross=None, quadratic_cross=None, free=None, slope=None) -> np.ndarray:
    """Simulated ν over windows of logged τ, from each window's initial state.

    Parameters
    ----------
    mass : (P, 6) diagonal or (P, 6, 6) full M = M_RB + M_A of each model
        [kg, kg m, kg m^2].
    linear, quadratic : (P, 6) diagonal D_L [N s/m | N m s/rad] and D_Q [N s²/m² | N m s²].
    tau : (W, L, 6) τ held over each grid step of each window, padded to a common length L
        [N | N m]; or (P, W, L, 6), one per model.
    nu0 : (W, 6) initial ν of each window; or (P, W, 6), one per model.
    dt : grid step [s].
    g : (W, L, 6) restoring g(η) per sample, or None (zero).
    linear_cross, quadratic_cross : (6, 6) off-diagonal damping shared by the models.
    free : (6,) 0/1, the DOFs that move; the others keep ν = ``nu0`` (a DOF the log holds
        no excitation for is held rather than given a made-up mass).
    slope : like ``tau`` (or broadcastable), β of the net force τ − g over each step: the
        force is μ + β (s/dt − 1/2) within the step (RK4 takes μ − β/2, μ, μ, μ + β/2),
        which places a command switch inside a step to second order in dt.

    Returns
    -------
    (P, W, L, 6) ν [m/s | rad/s]; row 0 is ``nu0``.
    """
    mass = np.asarray(mass, float)
    diag = mass.ndim == 2
    inv = (1.0 / mass)[:, None, :] if diag else np.swapaxes(np.linalg.inv(mass), 1, 2)
    lin, quad = np.asarray(linear, float)[:, None, :], np.asarray(quadratic, float)[:, None, :]
    n_p, (n_w, n_l, _) = mass.shape[0], tau.shape[-3:]
    out = np.empty((n_p, n_w, n_l, 6))
    x = np.broadcast_to(np.asarray(nu0, float), (n_p, n_w, 6)).copy()
    out[:, :, 0] = x
    lx = None if linear_cross is None else np.asarray(linear_cross, float).T
    qx = None if quadratic_cross is None else np.asarray(quadratic_cross, float).T

    def f(nu, force):
        anu = np.abs(nu) * nu
        rhs = force - coriolis_force(mass, nu) - lin * nu - quad * anu
        if lx is not None:
            rhs -= nu @ lx
        if qx is not None:
            rhs -= anu @ qx
        acc = rhs * inv if diag else np.matmul(rhs, inv)
        return acc if free is None else acc * free

    h2, h6 = 0.5 * dt, dt / 6.0
    for k in range(n_l - 1):
        force = tau[..., k, :] if g is None else tau[..., k, :] - g[:, k]
        if slope is None:
            f0 = f1 = force
        else:
            half = 0.5 * slope[..., k, :]
            f0, f1 = force - half, force + half
        k1 = f(x, f0)
        k2 = f(x + h2 * k1, force)
        k3 = f(x + h2 * k2, force)
        k4 = f(x + dt * k3, f1)
        x = x + h6 * (k1 + 2 * (k2 + k3) + k4)
        out[:, :, k + 1] = x
    return out


def pad_windows(values: np.ndarray, wins: list[tuple[int, int]]) -> tuple[np.ndarray,
                                                                          np.ndarray]:
    """(W, L, ...) windows of ``values`` padded with their last row, and the (W, L) mask of
    real rows."""
    n_l = max(b - a for a, b in wins)
    out = np.empty((len(wins), n_l) + values.shape[1:])
    mask = np.zeros((len(wins), n_l), bool)
    for i, (a, b) in enumerate(wins):
        out[i, :b - a] = values[a:b]
        out[i, b - a:] = values[b - 1]
        mask[i, :b - a] = True
    return out, mask
