"""``simulate``: thrust options → simulations → a report, CSV text and a plot.

Every run integrates the attitude as a unit quaternion (:mod:`auvmodel.pipeline.simulation.
simulate`); the CSV carries the Euler angles derived from it and the quaternion itself
(``q0`` real part, ``q1 q2 q3``), because near θ = ±90° only the quaternion is unique.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from auvmodel.parsers import registry
from auvmodel.parsers.errors import AuvModelError
from auvmodel.parsers.records import DOFS

from auvmodel.pipeline.vehicle.plant import Vehicle
from auvmodel.pipeline.simulation.simulate import (NEAR_VERTICAL, simulate, thrust_schedule,
                                                    vertical_crossings)

NU = ("u", "v", "w", "p", "q", "r")
ETA = ("x", "y", "z", "phi", "theta", "psi")
QUAT = ("q0", "q1", "q2", "q3")
TAU = ("X", "Y", "Z", "K", "M", "N")


def thrust_vector(thrust: dict[str, float]) -> np.ndarray:
    tau = np.zeros(6)
    for dof, value in thrust.items():
        tau[DOFS.index(dof)] = value
    return tau


def read_schedule(path: str):
    """τ(t) of a thrust-schedule file (:mod:`auvmodel.parsers.thrust_schedule`)."""
    schedule = registry.read(path, format="thrust-schedule")
    return thrust_schedule(schedule.times, schedule.thrust)


@dataclass(frozen=True, eq=False)
class SimulationResult:
    """Every mode's run: ``runs[mode] = (t, η, ν, q)``; ``actuated[mode]`` the thruster
    runs (``simulation.actuated.ActuatedRun``) when the spec has thrusters."""
    runs: dict
    actuated: dict
    thruster_names: tuple[str, ...] = ()

    def csv_text(self) -> str:
        t = self.runs["nonlinear"][0]
        header, cols = ["t"], [t]
        for m, (_, eta, nu, q) in self.runs.items():
            prefix = "" if m == "nonlinear" else f"{m}_"
            header += [prefix + n for n in ETA + NU + QUAT]
            cols += [eta[:, k] for k in range(6)] + [nu[:, k] for k in range(6)] + [
                q[:, k] for k in range(4)]
        for m, r in self.actuated.items():
            prefix = "" if m == "nonlinear" else f"{m}_"
            header += [f"{prefix}{n}_applied" for n in TAU] + [
                f"{prefix}f_{n}" for n in self.thruster_names]
            cols += [r.tau_applied[:, k] for k in range(6)] + [
                r.thrust[:, k] for k in range(r.thrust.shape[1])]
        data = np.column_stack(cols)
        lines = [",".join(header)] + [",".join(f"{x:.10g}" for x in row) for row in data]
        return "\n".join(lines) + "\n"

    def report(self) -> dict:
        """What a user reads: per run the final state, the extremes and the attitude note."""
        out = {"attitude": "integrated as a unit quaternion (Fossen 2021 eq. 2.78); "
                           "phi, theta, psi derived from it (zyx)",
               "units": "m, m/s, deg, deg/s, s", "runs": {}}
        for m, (t, eta, nu, q) in self.runs.items():
            final = {n: _plain(eta[-1, k], k) for k, n in enumerate(ETA)}
            final.update({n: _plain(nu[-1, k], k) for k, n in enumerate(NU)})
            theta = np.abs(eta[:, 4])
            entry = {"duration": float(t[-1]), "samples": int(len(t)), "final": final,
                     "max_abs": {"speed": float(np.max(np.linalg.norm(nu[:, :3], axis=1))),
                                 "theta": float(np.degrees(np.max(theta)))},
                     "final_quaternion": [round(float(x), 9) for x in q[-1]]}
            steep = np.flatnonzero(theta > NEAR_VERTICAL)
            crossings = vertical_crossings(q)
            if steep.size or crossings.size:
                k = int(min(list(steep[:1]) + list(crossings[:1])))
                entry["near_vertical"] = (
                    f"pitch within 1 deg of +-90 deg from t = {t[k]:.3g} s: the quaternion is "
                    f"exact there, phi and psi alone are not unique (see q0..q3 in the CSV)")
            if m in self.actuated:
                r = self.actuated[m]
                entry["thrust_final"] = dict(zip(self.thruster_names,
                                                 (float(f) for f in r.thrust[-1])))
            out["runs"][m] = entry
        return out


def _plain(value: float, k: int) -> float:
    """Angles and rates in degrees for the report (the CSV keeps radians)."""
    return round(float(np.degrees(value) if k >= 3 else value), 6)


def run_simulation(v: Vehicle, thrust, schedule, duration, dt, compare, plot,
                   chain=None) -> SimulationResult:
    """The runs; with ``chain`` (the spec's thrusters, ``stages.thrusters.actuator_chain``)
    the nonlinear and compensated runs command τ through the allocation, saturation and
    lags, and the thrusts and the applied τ are columns too."""
    if bool(thrust) == bool(schedule):
        raise AuvModelError("give either --thrust DOF=TAU or --schedule CSV")
    tau = read_schedule(schedule) if schedule else thrust_vector(thrust)
    modes = ["nonlinear"] + (["linear", "compensated"] if compare else [])
    runs, actuated = {}, {}
    for m in modes:
        if chain is not None and m != "linear":
            from auvmodel.pipeline.simulation.actuated import simulate_actuated
            r = simulate_actuated(v, chain, tau, duration, dt, compensated=(m == "compensated"))
            runs[m], actuated[m] = (r.t, r.eta, r.nu, r.q), r
        else:
            r = simulate(v, tau, duration, dt, m)
            runs[m] = (r.t, r.eta, r.nu, r.q)
    result = SimulationResult(runs, actuated,
                              tuple(chain.thrusters.names) if chain is not None else ())
    if plot:
        _plot(runs, plot)
    return result


def _plot(runs, path):
    """Position, attitude (Euler angles from q) and velocities of every run, 4 × 3 panels."""
    from auvmodel.pipeline.damping.plot import pyplot, save
    plt = pyplot()
    fig, axes = plt.subplots(4, 3, figsize=(11, 10), sharex=True)
    panels = ([(f"{n} [m]", lambda eta, nu, k=k: eta[:, k]) for k, n in enumerate(ETA[:3])]
              + [(f"{n} [deg]", lambda eta, nu, k=k: np.degrees(eta[:, k]))
                 for k, n in enumerate(ETA[3:], 3)]
              + [(f"{n} [{'m/s' if k < 3 else 'rad/s'}]", lambda eta, nu, k=k: nu[:, k])
                 for k, n in enumerate(NU)])
    for ax, (title, value) in zip(axes.flat, panels):
        for m, (t, eta, nu, _) in runs.items():
            ax.plot(t, value(eta, nu), label=m)
        ax.set_title(title)
        ax.grid(alpha=0.3)
    axes[0, 0].legend(fontsize=7)
    for ax in axes[-1]:
        ax.set_xlabel("t [s]")
    save(fig, path, dpi=100)
