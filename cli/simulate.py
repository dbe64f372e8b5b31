"""``auvmodel simulate``."""
from __future__ import annotations

import click

from .common import DOFS, parse_added_mass, parse_pairs, write_output
from .plausibility import plausibility_options


@click.command("simulate")
@plausibility_options()       # a spec's fluid.rho outside water
@click.argument("spec_paths", metavar="SPEC...", nargs=-1, required=True,
                type=click.Path(exists=True, dir_okay=False))
@click.option("--thrust", multiple=True, metavar="DOF=TAU",
              help="Constant thrust [N | N m] on a DOF. Repeatable.")
@click.option("--schedule", type=click.Path(exists=True, dir_okay=False),
              help="CSV: t, X, Y, Z, K, M, N rows (thrust held from each t).")
@click.option("--duration", type=float, help="Simulated time [s] (not with --mission).")
@click.option("--dt", type=float, default=0.05, show_default=True, help="Output step [s].")
@click.option("--compare", is_flag=True,
              help="Also the linearised model and the compensated vehicle, side by side.")
@click.option("--mission", type=click.Path(dir_okay=False),
              help="Waypoints CSV (x (m), y (m), NED): fly every SPEC through them with the "
                   "same LOS guidance and heading control.")
@click.option("--current", nargs=2, type=float, default=(0.0, 0.0), metavar="VX VY",
              help="Constant current in NED [m/s] (with --mission).")
@click.option("--surge-thrust", type=float, default=5.0, show_default=True,
              help="Constant surge thrust of the mission [N].")
@click.option("--lookahead", type=float, default=2.0, show_default=True,
              help="LOS lookahead distance [m].")
@click.option("--yaw-limit", type=float,
              help="Yaw moment saturation [N m] (default: the attainable yaw torque of the "
                   "spec's thrusters, else 1).")
@click.option("--ideal-thrusters", is_flag=True,
              help="Apply tau directly even when the spec has thrusters (no allocation, "
                   "saturation or lag).")
@click.option("--added-mass", multiple=True, metavar="DOF=VALUE",
              help="Diagonal added mass when the spec has none.")
@click.option("-o", "--output", "out", type=click.Path(dir_okay=False),
              help="Write the time series as CSV to this file.")
@click.option("--csv", "csv_out", metavar="FILE|-", type=click.Path(dir_okay=False,
              allow_dash=True),
              help="The time series as CSV: to FILE, or to stdout with '-' (the report then "
                   "goes to stderr).")
@click.option("--report", type=click.Path(dir_okay=False),
              help="Write the report (YAML) to this file instead of stdout.")
@click.option("--plot", type=click.Path(dir_okay=False), help="PNG of the responses or paths.")
def simulate(spec_paths, thrust, schedule, duration, dt, compare, mission, current,
             surge_thrust, lookahead, yaw_limit, ideal_thrusters, added_mass, out, csv_out,
             report, plot):
    """Integrate the nonlinear model: step responses from rest, or a waypoint mission.

    Without --mission: one SPEC under constant (--thrust) or scheduled thrust; the attitude
    is integrated as a quaternion (exact through pitch +-90 deg, where the report says that
    phi and psi are not unique).  With --mission: every SPEC through the same waypoints;
    cross-track error, time, energy.  A spec with thrusters (actuators block) gets tau
    through its thrusters: allocation, saturation, lags.

    Output: the report (YAML) on stdout, or in --report FILE; the time series only with
    -o FILE or --csv FILE (--csv - puts it on stdout and the report on stderr).
    """
    if out and csv_out:
        raise click.UsageError("give the CSV once: -o FILE or --csv FILE|-")
    csv_target = csv_out or out
    from auvmodel.pipeline.core import spec as specs
    from auvmodel.pipeline.vehicle.plant import vehicle_from_spec
    from auvmodel.pipeline.stages.thrusters import actuator_chain, yaw_limit_default

    extra = parse_added_mass(added_mass)
    if mission:
        from auvmodel.pipeline.simulation.mission import MissionOptions, plot_mission, run_mission
        loaded = {p: specs.load(p) for p in spec_paths}
        vehicles = {p: vehicle_from_spec(s, extra) for p, s in loaded.items()}
        chains = {} if ideal_thrusters else {p: actuator_chain(s) for p, s in loaded.items()}
        first = next(iter(loaded.values())) if not ideal_thrusters else None
        result = run_mission(vehicles, mission, current=tuple(current),
                             options=MissionOptions(lookahead=lookahead,
                                                    surge_thrust=surge_thrust,
                                                    yaw_limit=yaw_limit_default(first,
                                                                                yaw_limit),
                                                    dt=dt),
                             actuators={p: c for p, c in chains.items() if c is not None})
        if plot:
            plot_mission(result, plot)
        _emit(result.csv_text(), specs.dump_plain(result.as_block()), csv_target, report)
        return
    if len(spec_paths) != 1:
        raise click.UsageError("give one SPEC (several only with --mission)")
    if duration is None:
        raise click.UsageError("--duration is required without --mission")
    from auvmodel.pipeline.stages.simulate import run_simulation
    spec = specs.load(spec_paths[0])
    v = vehicle_from_spec(spec, extra)
    thrusts = parse_pairs(thrust, "--thrust", "DOF=TAU", DOFS)
    chain = None if ideal_thrusters else actuator_chain(spec)
    result = run_simulation(v, thrusts, schedule, duration, dt, compare, plot, chain)
    _emit(result.csv_text(), specs.dump_plain(result.report()), csv_target, report)


def _emit(csv_text: str, report_text: str, csv_target: str | None, report: str | None):
    """stdout carries one thing: the report, unless ``--csv -`` asks for the CSV there."""
    if csv_target == "-":
        click.echo(csv_text, nl=False)
    elif csv_target:
        write_output(csv_text, csv_target)
    if report:
        write_output(report_text, report)
    else:
        click.echo(report_text, nl=False, err=(csv_target == "-"))
