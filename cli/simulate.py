"""``auvmodel simulate``."""
from __future__ import annotations

import click

from .common import DOFS, guarded, parse_added_mass, parse_pairs, write_output


@click.command("simulate")
@click.argument("spec_path", metavar="SPEC", type=click.Path(exists=True, dir_okay=False))
@click.option("--thrust", multiple=True, metavar="DOF=TAU",
              help="Constant thrust [N | N m] on a DOF. Repeatable.")
@click.option("--schedule", type=click.Path(exists=True, dir_okay=False),
              help="CSV: t, X, Y, Z, K, M, N rows (thrust held from each t).")
@click.option("--duration", type=float, required=True, help="Simulated time [s].")
@click.option("--dt", type=float, default=0.05, show_default=True, help="Output step [s].")
@click.option("--compare", is_flag=True,
              help="Also the linearised model and the compensated vehicle, side by side.")
@click.option("--added-mass", multiple=True, metavar="DOF=VALUE",
              help="Diagonal added mass when the spec has none.")
@click.option("-o", "--output", "out", type=click.Path(dir_okay=False), help="CSV output.")
@click.option("--plot", type=click.Path(dir_okay=False), help="PNG of the velocities.")
@guarded
def simulate(spec_path, thrust, schedule, duration, dt, compare, added_mass, out, plot):
    """Integrate the nonlinear 6-DOF model from rest under constant or scheduled thrust."""
    from auvmodel.pipeline import spec as specs
    from auvmodel.pipeline.plant import vehicle_from_spec
    from auvmodel.pipeline.simulation_run import run_simulation

    v = vehicle_from_spec(specs.load(spec_path), parse_added_mass(added_mass))
    thrusts = parse_pairs(thrust, "--thrust", "DOF=TAU", DOFS)
    text = run_simulation(v, thrusts, schedule, duration, dt, compare, plot)
    write_output(text, out)
