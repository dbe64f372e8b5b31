"""Simulation of the nonlinear 6-DOF model (scipy ``solve_ivp``), alone, compensated, or
against its linearisation.

The attitude is integrated as a unit quaternion (Fossen 2021 §2.2.2): the state is
x = [p (NED position), q = [η, ε₁, ε₂, ε₃], ν], with ṗ = R(q)ν₁, q̇ = T_q(q)ν₂ + (γ/2)(1 − qᵀq)q
(the second term pulls q back to unit norm, Fossen eq. 2.92) and q renormalised at every
output step.  The Euler angles φ, θ, ψ of the outputs are derived from q: they are exact
everywhere, but at θ = ±90° only φ ∓ ψ is defined (:func:`kinematics.euler_from_rotation`),
so a run that passes there says so (:class:`AttitudeWarning`) and carries q as well.
"""
from __future__ import annotations

import warnings
from dataclasses import dataclass
from typing import Callable, Literal

import numpy as np
from scipy.integrate import solve_ivp

from auvmodel.parsers.errors import AssumptionWarning, AuvModelError

from auvmodel.pipeline.vehicle.kinematics import (euler_from_quaternion, quaternion_from_euler,
                                                  quaternion_rates, quaternion_rotation)
from auvmodel.pipeline.vehicle.plant import (Vehicle, compensation, coriolis_matrix,
                                             damping_force, linearise, restoring_force)

Mode = Literal["nonlinear", "compensated", "linear"]
NORM_GAIN = 10.0                 # γ of the norm-keeping term [1/s]
NEAR_VERTICAL = np.radians(89.0)  # |θ| beyond this: φ and ψ are (nearly) not separable


class AttitudeWarning(AssumptionWarning):
    """The pitch came within 1° of ±90°, where the Euler angles φ and ψ are not unique."""


@dataclass(frozen=True, eq=False)
class Run:
    """t [s], η (n×6, Euler angles from q), ν (n×6), q (n×4, unit, η ≥ 0 at the start)."""
    t: np.ndarray
    eta: np.ndarray
    nu: np.ndarray
    q: np.ndarray

    def __iter__(self):                  # ``t, eta, nu = simulate(...)`` keeps working
        return iter((self.t, self.eta, self.nu))

    @property
    def max_abs_pitch(self) -> float:
        return float(np.max(np.abs(self.eta[:, 4]))) if len(self.eta) else 0.0

    @property
    def near_vertical(self) -> bool:
        """The pitch came within 1° of ±90° at a sample, or passed over the vertical between
        two samples (the body x axis's horizontal direction reversed while steep)."""
        if self.max_abs_pitch > NEAR_VERTICAL:
            return True
        return vertical_crossings(self.q).size > 0


def vertical_crossings(q) -> np.ndarray:
    """Indices k where the attitude passed over θ = ±90° between samples k and k + 1."""
    if len(q) < 2:
        return np.zeros(0, int)
    x_axis = np.array([quaternion_rotation(qk)[:, 0] for qk in q])      # body x in NED
    horizontal, steep = x_axis[:, :2], np.abs(x_axis[:, 2]) > np.sin(np.radians(60.0))
    reversed_ = np.einsum("ij,ij->i", horizontal[:-1], horizontal[1:]) < 0
    return np.flatnonzero(reversed_ & steep[:-1] & steep[1:])


def state_of(eta0, nu0) -> np.ndarray:
    """x₀ = [p, q, ν] (13) of η₀ (Euler angles) and ν₀."""
    eta0 = np.zeros(6) if eta0 is None else np.asarray(eta0, float)
    nu0 = np.zeros(6) if nu0 is None else np.asarray(nu0, float)
    return np.r_[eta0[:3], quaternion_from_euler(*eta0[3:]), nu0]


def eta_of(x) -> np.ndarray:
    """η = [p, φ, θ, ψ] of a quaternion state."""
    return np.r_[x[:3], euler_from_quaternion(x[3:7])]


def state_derivative(v: Vehicle, x, tau, compensate: bool = False) -> np.ndarray:
    """ẋ of x = [p, q, ν]: M ν̇ + C(ν)ν + D(ν)ν + g(q) = τ, ṗ = R(q)ν₁, q̇ = T_q(q)ν₂
    (Fossen 2021 eqs. 2.76, 7.181); with ``compensate`` the thrusters get τ − τ_com."""
    q, nu = x[3:7], x[7:]
    tau = np.asarray(tau, float) - (compensation(v, nu) if compensate else 0.0)
    eta = eta_of(x)                      # g depends on R(q)ᵀe₃ only: exact through θ = 90°
    rhs = tau - coriolis_matrix(v, nu) @ nu - damping_force(v, nu) - restoring_force(v, eta)
    q_dot = quaternion_rates(q) @ nu[3:] + 0.5 * NORM_GAIN * (1.0 - q @ q) * q
    return np.r_[quaternion_rotation(q) @ nu[:3], q_dot, np.linalg.solve(v.mass, rhs)]


def history(t, xs, mode: str = "nonlinear") -> Run:
    """The run of states xs (n×13): q renormalised, Euler angles derived, a warning when the
    pitch passes within 1° of ±90°."""
    q = xs[:, 3:7] / np.linalg.norm(xs[:, 3:7], axis=1)[:, None]
    eta = np.array([np.r_[x[:3], euler_from_quaternion(qk)] for x, qk in zip(xs, q)])
    run = Run(np.asarray(t, float), eta.reshape(len(xs), 6), xs[:, 7:], q)
    if run.near_vertical:
        warnings.warn(
            f"{mode} run: the pitch reaches ±90° (largest sampled |theta| "
            f"{np.degrees(run.max_abs_pitch):.1f}°): the attitude is integrated as a quaternion and stays exact, but the "
            f"Euler angles phi and psi are not unique there (only phi - psi, or phi + psi "
            f"at -90°, is); use the q0..q3 columns for the attitude", AttitudeWarning,
            stacklevel=3)
    return run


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
             linear_about=None) -> Run:
    """Integrate from (η₀, ν₀) for ``duration`` [s]; returns a :class:`Run` (t, η (n×6),
    ν (n×6), q (n×4); it unpacks as ``t, eta, nu``).

    ``linear`` integrates the state space linearised about ``linear_about`` (ν₀ of the
    linearisation, default the start); ``compensated`` subtracts τ_com from the thrust.
    The nonlinear runs integrate the attitude as a quaternion (module docstring).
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
        sol = _solve(rhs, t_eval, np.r_[eta0, nu0], dt)
        eta, nu = sol.y[:6].T, sol.y[6:].T
        q = np.array([quaternion_from_euler(*e[3:]) for e in eta]).reshape(len(eta), 4)
        return Run(sol.t, eta, nu, q)

    def rhs(t, x):
        return state_derivative(v, x, tau_f(t), compensate=(mode == "compensated"))
    sol = _solve(rhs, t_eval, state_of(eta0, nu0), dt)
    return history(sol.t, sol.y.T, mode)


def _solve(rhs, t_eval, x0, dt):
    sol = solve_ivp(rhs, (0.0, t_eval[-1]), x0, t_eval=t_eval, max_step=dt * 10,
                    rtol=1e-8, atol=1e-10)
    if not sol.success:
        raise AuvModelError(f"the integration failed at t = {sol.t[-1]:.4g} s: {sol.message}",
                            hint="check the model (mass, damping) or shorten --dt")
    return sol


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
