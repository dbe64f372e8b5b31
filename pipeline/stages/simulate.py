"""``simulate``: thrust options → simulations → CSV text (and a plot)."""
from __future__ import annotations

import numpy as np

from auvmodel.parsers import registry
from auvmodel.parsers.errors import AuvModelError
from auvmodel.parsers.records import DOFS

from auvmodel.pipeline.vehicle.plant import Vehicle
from auvmodel.pipeline.simulation.simulate import simulate, thrust_schedule

NU = ("u", "v", "w", "p", "q", "r")
ETA = ("x", "y", "z", "phi", "theta", "psi")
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


def run_simulation(v: Vehicle, thrust, schedule, duration, dt, compare, plot,
                   chain=None) -> str:
    """CSV of the runs; with ``chain`` (the spec's thrusters, ``stages.thrusters.
    actuator_chain``) the nonlinear and compensated runs command τ through the allocation,
    saturation and lags, and the thrusts and the applied τ are columns too."""
    if bool(thrust) == bool(schedule):
        raise AuvModelError("give either --thrust DOF=TAU or --schedule CSV")
    tau = read_schedule(schedule) if schedule else thrust_vector(thrust)
    modes = ["nonlinear"] + (["linear", "compensated"] if compare else [])
    runs, actuated = {}, {}
    for m in modes:
        if chain is not None and m != "linear":
            from auvmodel.pipeline.simulation.actuated import simulate_actuated
            r = simulate_actuated(v, chain, tau, duration, dt, compensated=(m == "compensated"))
            runs[m], actuated[m] = (r.t, r.eta, r.nu), r
        else:
            runs[m] = simulate(v, tau, duration, dt, m)
    t = runs["nonlinear"][0]
    header, cols = ["t"], [t]
    for m, (_, eta, nu) in runs.items():
        prefix = "" if m == "nonlinear" else f"{m}_"
        header += [prefix + n for n in ETA + NU]
        cols += [eta[:, k] for k in range(6)] + [nu[:, k] for k in range(6)]
    for m, r in actuated.items():
        prefix = "" if m == "nonlinear" else f"{m}_"
        header += [f"{prefix}{n}_applied" for n in TAU] + [
            f"{prefix}f_{n}" for n in chain.thrusters.names]
        cols += [r.tau_applied[:, k] for k in range(6)] + [
            r.thrust[:, k] for k in range(r.thrust.shape[1])]
    data = np.column_stack(cols)
    lines = [",".join(header)] + [",".join(f"{x:.10g}" for x in row) for row in data]
    if plot:
        _plot(runs, plot)
    return "\n".join(lines) + "\n"


def _plot(runs, path):
    from auvmodel.pipeline.damping.plot import pyplot, save
    plt = pyplot()
    fig, axes = plt.subplots(2, 3, figsize=(11, 5.5), sharex=True)
    for k, ax in enumerate(axes.flat):
        for m, (t, _, nu) in runs.items():
            ax.plot(t, nu[:, k], label=m)
        ax.set_title(f"{NU[k]} [{'m/s' if k < 3 else 'rad/s'}]")
        ax.grid(alpha=0.3)
    axes[0, 0].legend(fontsize=7)
    for ax in axes[1]:
        ax.set_xlabel("t [s]")
    save(fig, path, dpi=100)
