"""Simulation through the thrusters: the commanded τ is allocated, saturated and lagged.

The chain from a controller's generalised force to the force on the vehicle::

    τ_req ──allocate──► f_d ──curve⁻¹──► c_d ──lag──► c ──curve──► f ──T──► τ

* allocate: any τ → f_d within the thrust limits (``ActuatorChain.allocate``, given by the
  caller: the control layer's bounded allocation, :mod:`auvmodel.pipeline.control.
  allocation`);
* curve⁻¹ and curve: each thruster's thrust curve (:mod:`auvmodel.pipeline.vehicle.
  thrusters`), commands clamped to their limits;
* lag: a first-order lag of the command, ċ = (c_d − c)/T_c, where a time constant is known
  (UUV Simulator's ``FirstOrder`` thruster dynamics acts on the command before its
  conversion to thrust in the same way); without one the command is followed at once.

:func:`simulate_actuated` integrates the nonlinear model with the lagged commands as extra
states (scipy ``solve_ivp``); :meth:`ActuatorChain.step` advances the lag over one sampled
control step exactly (c ← c_d + (c − c_d)·e^(−Δt/T_c), the discretisation of the UUV
plugin) for fixed-step loops such as the waypoint mission.
"""
from __future__ import annotations

from dataclasses import dataclass, field
from typing import Callable

import numpy as np
from scipy.integrate import solve_ivp

from auvmodel.parsers.errors import AuvModelError

from auvmodel.pipeline.vehicle.plant import Vehicle, compensation
from auvmodel.pipeline.simulation.simulate import history, state_derivative, state_of
from auvmodel.pipeline.vehicle.thrusters import Thrusters


@dataclass(frozen=True, eq=False)
class ActuatorChain:
    """The thrusters and the allocation that commands them (module docstring)."""
    thrusters: Thrusters
    allocate: Callable[[np.ndarray], np.ndarray]      # τ [N | N m] → f_d [N]
    _cache: dict = field(default_factory=dict, init=False, repr=False)

    def desired_commands(self, tau) -> np.ndarray:
        """c_d for a requested τ (allocation, then each curve's inverse)."""
        tau = np.asarray(tau, float)
        key = tau.tobytes()
        if key not in self._cache:
            if len(self._cache) > 4096:
                self._cache.clear()
            c = self.thrusters.commands_for(self.allocate(tau))
            c.setflags(write=False)                 # shared by every caller of this τ
            self._cache[key] = c
        return self._cache[key]

    def wrench(self, commands) -> np.ndarray:
        """τ = T·f(c) [N | N m] of the commands (clamped, curves, thrust limits)."""
        return self.thrusters.wrench(self.thrusters.thrusts_at(commands))

    def step(self, tau, commands, dt: float) -> tuple[np.ndarray, np.ndarray]:
        """One sampled control step: (τ applied over the step, commands after the lag)."""
        c_d = self.desired_commands(tau)
        tc = self.thrusters.time_constants
        decay = np.where(tc > 0, np.exp(-dt / np.where(tc > 0, tc, 1.0)), 0.0)
        c = c_d + (np.asarray(commands, float) - c_d) * decay
        return self.wrench(c), c


@dataclass(frozen=True, eq=False)
class ActuatedRun:
    """t [s], η (n×6, Euler angles from q), ν (n×6), commands and thrusts (n×k), τ
    requested and applied (n×6), q (n×4, the attitude quaternion)."""
    t: np.ndarray
    eta: np.ndarray
    nu: np.ndarray
    commands: np.ndarray
    thrust: np.ndarray
    tau_requested: np.ndarray
    tau_applied: np.ndarray
    q: np.ndarray | None = None

    def __post_init__(self):
        for name in ("t", "eta", "nu", "commands", "thrust", "tau_requested", "tau_applied",
                     "q"):
            if getattr(self, name) is None:
                continue
            a = np.array(getattr(self, name), float, copy=True)
            a.setflags(write=False)
            object.__setattr__(self, name, a)


def simulate_actuated(v: Vehicle, chain: ActuatorChain, tau, duration: float,
                      dt: float = 0.01, compensated: bool = False, eta0=None, nu0=None,
                      ) -> ActuatedRun:
    """Integrate M ν̇ + C(ν)ν + D(ν)ν + g(q) = T·f(c), ṗ = R(q)ν₁, q̇ = T_q(q)ν₂ (the
    attitude as a quaternion, :mod:`.simulate`) with the chain's lagged commands c as states, from rest (or η₀, ν₀) for ``duration`` [s].

    ``tau`` is the requested τ (constant 6-vector or a function of t); ``compensated``
    subtracts the compensators' τ_com (seed 000 eq. 21) before the allocation, so the
    thrusters carry it and saturate with it."""
    if not (duration > 0 and dt > 0 and np.isfinite(duration) and np.isfinite(dt)):
        raise AuvModelError(f"the simulated duration and the time step must be positive "
                            f"[s], not {duration:g} and {dt:g}")
    tau_f = tau if callable(tau) else (lambda t, c=np.asarray(tau, float): c)
    th = chain.thrusters
    tc = th.time_constants
    lagged = np.flatnonzero(tc > 0)

    def request(t, nu):
        req = np.asarray(tau_f(t), float)
        return req - compensation(v, nu) if compensated else req

    def commands(t, x):
        c = chain.desired_commands(request(t, x[7:13])).copy()
        c[lagged] = x[13:]
        return c

    def rhs(t, x):
        c_d = chain.desired_commands(request(t, x[7:13]))
        dx = state_derivative(v, x[:13], chain.wrench(commands(t, x)))
        return np.r_[dx, (c_d[lagged] - x[13:]) / tc[lagged]]

    t_eval = np.arange(0.0, duration + 0.5 * dt, dt)
    x0 = np.r_[state_of(eta0, nu0), np.zeros(lagged.size)]
    sol = solve_ivp(rhs, (0.0, t_eval[-1]), x0, t_eval=t_eval, max_step=dt * 10,
                    rtol=1e-9, atol=1e-11)
    if not sol.success:
        raise AuvModelError(f"the integration failed at t = {sol.t[-1]:.4g} s: {sol.message}",
                            hint="check the model (mass, damping) or shorten --dt")
    xs = sol.y.T
    run = history(sol.t, xs[:, :13], "compensated" if compensated else "nonlinear")
    cmd = np.array([commands(t, x) for t, x in zip(sol.t, xs)])
    thrust = np.array([th.thrusts_at(c) for c in cmd])
    req = np.array([request(t, x[7:13]) for t, x in zip(sol.t, xs)])
    applied = thrust @ th.matrix.T
    return ActuatedRun(sol.t, run.eta, run.nu, cmd, thrust, req, applied, run.q)


__all__ = ["ActuatorChain", "ActuatedRun", "simulate_actuated"]
