"""Simulation of the nonlinear 6-DOF model (scipy ``solve_ivp``), alone, compensated, or
against its linearisation."""
from __future__ import annotations

from typing import Callable, Literal

import numpy as np
from scipy.integrate import solve_ivp

from auvmodel.parsers.errors import AuvModelError

from auvmodel.pipeline.vehicle.plant import Vehicle, damping_force, derivatives, linearise

Mode = Literal["nonlinear", "compensated", "linear"]


def thrust_schedule(times, values) -> Callable[[float], np.ndarray]:
    """Piecewise-constant τ(t) from rows (t_k, τ_k): τ_k holds from t_k on."""
    times = np.asarray(times, float)
    values = np.asarray(values, float).reshape(len(times), 6)
    if np.any(np.diff(times) <= 0):
        raise ValueError("schedule times must increase")

    def tau(t: float) -> np.ndarray:
        k = int(np.searchsorted(times, t, side="right") - 1)
        return values[max(k, 0)] if t >= times[0] else np.zeros(6)
    return tau


def simulate(v: Vehicle, tau: Callable[[float], np.ndarray] | np.ndarray, duration: float,
             dt: float = 0.01, mode: Mode = "nonlinear", eta0=None, nu0=None,
             linear_about=None):
    """Integrate from (η₀, ν₀) for ``duration`` [s]; returns t, η (n×6), ν (n×6).

    ``linear`` integrates the state space linearised about ``linear_about`` (ν₀ of the
    linearisation, default the start); ``compensated`` subtracts τ_com from the thrust.
    """
    if not (duration > 0 and dt > 0 and np.isfinite(duration) and np.isfinite(dt)):
        raise AuvModelError(f"the simulated duration and the time step must be positive "
                            f"[s], not {duration:g} and {dt:g}",
                            hint="give a duration longer than zero")
    tau_f = tau if callable(tau) else (lambda t, c=np.asarray(tau, float): c)
    eta0 = np.zeros(6) if eta0 is None else np.asarray(eta0, float)
    nu0 = np.zeros(6) if nu0 is None else np.asarray(nu0, float)
    t_eval = np.arange(0.0, duration + 0.5 * dt, dt)
    if mode == "linear":
        about = nu0 if linear_about is None else np.asarray(linear_about, float)
        ss = linearise(v, about, eta0)
        x_ref = np.r_[eta0, about]
        # the linear model predicts deviations from its operating point, where the steady
        # thrust balances the damping D(ν₀)ν₀
        tau_ref = damping_force(v, about)

        def rhs(t, x):
            return ss.a @ (x - x_ref) + ss.b @ (tau_f(t) - tau_ref) + _drift(ss, about)
    else:
        def rhs(t, x):
            de, dn = derivatives(v, x[:6], x[6:], tau_f(t), compensate=(mode == "compensated"))
            return np.r_[de, dn]
    sol = solve_ivp(rhs, (0.0, t_eval[-1]), np.r_[eta0, nu0], t_eval=t_eval, max_step=dt * 10,
                    rtol=1e-8, atol=1e-10)
    if not sol.success:
        raise RuntimeError(f"integration failed: {sol.message}")
    return sol.t, sol.y[:6].T, sol.y[6:].T


def _drift(ss, about) -> np.ndarray:
    """η̇ at the operating point (moving at ν₀ the position changes)."""
    out = np.zeros(12)
    out[:6] = ss.a[:6, 6:] @ about
    return out


def steady_speed(linear: float, quadratic: float, tau: float) -> float:
    """v with D_L v + D_Q v|v| = τ (closed form)."""
    s = np.sign(tau)
    t = abs(tau)
    if quadratic == 0:
        return s * t / linear
    return s * (-linear + np.sqrt(linear * linear + 4 * quadratic * t)) / (2 * quadratic)
