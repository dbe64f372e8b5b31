"""Replay of logged τ through the velocity dynamics, vectorised over models and windows.

    M ν̇ + C(ν)ν + D_L ν + D_Q |ν|∘ν + g = τ            (Fossen 2021 eq. 7.181)

C(ν)ν is written from M alone (Fossen 2021 Thm. 3.2 / eq. 6.43, kinetic-energy form)::

    a = M[:3] ν,  b = M[3:] ν,   C(ν)ν = [ω × a ;  v × a + ω × b]

so the rigid-body and added-mass Coriolis terms of any M come out together.  g is given
per sample (from the logged attitude), not integrated: the replay compares body velocities,
which is what DVL and IMU measure.  Classical RK4 with τ and g held over each grid step
(zero-order hold, as logged).  Every model × window pair integrates at once (numpy
broadcasting), which is what makes the output-error Jacobian affordable: p + 1 models of a
30-minute log are one pass of 3,000-odd steps, not p + 1 Python loops of 90,000.
"""
from __future__ import annotations

import numpy as np


# index arrays of the cross products x × y = x[I1]·y[I2] − x[I2]·y[I1], stacked so that one
# pass gives [ω × a ; v × a] (fancy indexing is much cheaper than np.cross on small axes)
_A1, _B1 = [4, 5, 3, 1, 2, 0], [2, 0, 1, 2, 0, 1]
_A2, _B2 = [5, 3, 4, 2, 0, 1], [1, 2, 0, 1, 2, 0]
_I1, _I2 = [1, 2, 0], [2, 0, 1]


def _momentum(mass: np.ndarray, nu: np.ndarray) -> np.ndarray:
    if mass.ndim == 2:                                   # (P, 6) diagonal
        return mass[:, None, :] * nu
    return np.matmul(nu, np.swapaxes(mass, 1, 2))        # (P, 6, 6) full


def coriolis_force(mass: np.ndarray, nu: np.ndarray) -> np.ndarray:
    """C(ν)ν [N | N m] for models (P, 6) diagonal or (P, 6, 6) full and ν (P, W, 6)
    (module docstring)."""
    m_nu = _momentum(np.asarray(mass, float), nu)
    out = nu[..., _A1] * m_nu[..., _B1] - nu[..., _A2] * m_nu[..., _B2]
    w, b = nu[..., 3:], m_nu[..., 3:]
    out[..., 3:] += w[..., _I1] * b[..., _I2] - w[..., _I2] * b[..., _I1]
    return out


def replay(mass, linear, quadratic, tau, nu0, dt: float, g=None,
           linear_cross=None, quadratic_cross=None, free=None) -> np.ndarray:
    """Simulated ν over windows of logged τ, from each window's initial state.

    Parameters
    ----------
    mass : (P, 6) diagonal or (P, 6, 6) full M = M_RB + M_A of each model
        [kg, kg m, kg m^2].
    linear, quadratic : (P, 6) diagonal D_L [N s/m | N m s/rad] and D_Q [N s²/m² | N m s²].
    tau : (W, L, 6) τ held over each grid step of each window, padded to a common length L
        [N | N m].
    nu0 : (W, 6) initial ν of each window.
    dt : grid step [s].
    g : (W, L, 6) restoring g(η) per sample, or None (zero).
    linear_cross, quadratic_cross : (6, 6) off-diagonal damping shared by the models.
    free : (6,) 0/1, the DOFs that move; the others keep ν = ``nu0`` (a DOF the log holds
        no excitation for is held rather than given a made-up mass).

    Returns
    -------
    (P, W, L, 6) ν [m/s | rad/s]; row 0 is ``nu0``.
    """
    mass = np.asarray(mass, float)
    diag = mass.ndim == 2
    inv = (1.0 / mass)[:, None, :] if diag else np.swapaxes(np.linalg.inv(mass), 1, 2)
    lin, quad = np.asarray(linear, float)[:, None, :], np.asarray(quadratic, float)[:, None, :]
    n_p, (n_w, n_l, _) = mass.shape[0], tau.shape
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
        force = tau[:, k] if g is None else tau[:, k] - g[:, k]
        k1 = f(x, force)
        k2 = f(x + h2 * k1, force)
        k3 = f(x + h2 * k2, force)
        k4 = f(x + dt * k3, force)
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
