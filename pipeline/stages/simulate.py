"""``simulate``: thrust options → simulations → CSV text (and a plot)."""
from __future__ import annotations

import numpy as np

from auvmodel.parsers.errors import AuvModelError
from auvmodel.parsers.records import DOFS

from auvmodel.pipeline.vehicle.plant import Vehicle
from auvmodel.pipeline.simulation.simulate import simulate, thrust_schedule

NU = ("u", "v", "w", "p", "q", "r")
ETA = ("x", "y", "z", "phi", "theta", "psi")


def thrust_vector(thrust: dict[str, float]) -> np.ndarray:
    tau = np.zeros(6)
    for dof, value in thrust.items():
        tau[DOFS.index(dof)] = value
    return tau


def read_schedule(path: str):
    from auvmodel.parsers.table import parse_number
    from auvmodel.parsers.textfile import numbered_lines, read_text
    from auvmodel.parsers.errors import ParseError
    rows = []
    for lineno, line in numbered_lines(read_text(path)):
        if not line.strip() or line.lstrip().startswith("#") or line[:1].isalpha():
            continue
        fields = line.split(",")
        if len(fields) != 7:
            raise ParseError(f"{len(fields)} fields, expected t, X, Y, Z, K, M, N", path, lineno)
        try:
            rows.append([parse_number(f) for f in fields])
        except ValueError:
            raise ParseError("not a number", path, lineno, text=line) from None
    if not rows:
        raise ParseError("the schedule has no rows", path, 1)
    a = np.array(rows)
    try:
        return thrust_schedule(a[:, 0], a[:, 1:])
    except ValueError as exc:
        raise ParseError(str(exc), path) from None


def run_simulation(v: Vehicle, thrust, schedule, duration, dt, compare, plot) -> str:
    if bool(thrust) == bool(schedule):
        raise AuvModelError("give either --thrust DOF=TAU or --schedule CSV")
    tau = read_schedule(schedule) if schedule else thrust_vector(thrust)
    modes = ["nonlinear"] + (["linear", "compensated"] if compare else [])
    runs = {m: simulate(v, tau, duration, dt, m) for m in modes}
    t = runs["nonlinear"][0]
    header, cols = ["t"], [t]
    for m, (_, eta, nu) in runs.items():
        prefix = "" if m == "nonlinear" else f"{m}_"
        header += [prefix + n for n in ETA + NU]
        cols += [eta[:, k] for k in range(6)] + [nu[:, k] for k in range(6)]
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
