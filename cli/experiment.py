"""``auvmodel experiment``: pool runs, free-decay tests and free-running logs."""
from __future__ import annotations

import click

from .common import command_line, parse_added_mass
from .log_options import command_options, log_options
from .aliases import renamed
from .output import emit, wants_file
from .plausibility import plausibility_options


@click.group("experiment")
def experiment():
    """Experiment sources: pool runs, free-decay tests, free-running logs."""


@experiment.command("pool", cls=renamed({"--rho": "--input-rho"}))
@plausibility_options()       # NNLS fits: a damping term is never negative
@click.argument("log", type=click.Path(dir_okay=False))
@click.option("--thrust-table", type=click.Path(dir_okay=False),
              help="Bollard-thrust table for runs logged with a command.")
@click.option("--deduction", is_flag=True,
              help="Apply the table's thrust deduction (bollard thrust overstates it).")
@click.option("--transient", is_flag=True,
              help="Simulate each run from rest and solve for the damping that reproduces "
                   "the crossing times (needs frame_thrust_on or runup, and M + M_A).")
@click.option("--inertia", multiple=True, metavar="DOF=VALUE",
              help="M + M_A of a DOF [kg | kg m^2] (else from the spec).")
@click.option("--tether-quadratic", type=float, default=0.0,
              help="Known cable drag c in c·v|v| [N s^2/m^2], subtracted from the thrust.")
@click.option("--thrust-sigma", type=float, default=0.0,
              help="Relative uncertainty of the thrust table [%].")
@click.option("--model", type=click.Choice(["both", "linear", "quadratic", "auto"]),
              default="both", show_default=True)
@click.option("--source", default="pool", show_default=True, help="Name of the source.")
@click.option("--input-rho", "rho", type=float,
              help="Density of the pool's water [kg/m^3] (the source's; scaled to the spec's).")
@click.option("-o", "--output", "out", type=click.Path(dir_okay=False, allow_dash=True),
              help="Write the spec to this file (its experiment sources only), '-' for "
                   "stdout.  Without -o only the report is printed.")
@click.option("--plot", type=click.Path(dir_okay=False),
              help="PNG of thrust against speed with the fits (extra plot).")
@click.option("-q", "--quiet", is_flag=True, help="No report on stderr.")
def pool(log, thrust_table, deduction, transient, inertia, tether_quadratic, thrust_sigma,
         model, source, rho, plot, out, quiet):
    """Steady speed against thrust from a camera-timing log, fitted like a CFD sweep."""
    from auvmodel.pipeline.core import spec as specs
    from auvmodel.pipeline.stages.experiment_pool import experiment_pool
    from auvmodel.pipeline.damping.report import damping_report

    spec = specs.read_spec_for_update(out) if wants_file(out) else None
    spec, results = experiment_pool(log, thrust_table, spec, command_line(), source, model,
                                    deduction, transient, parse_added_mass(inertia),
                                    tether_quadratic, thrust_sigma / 100, rho=rho)
    dofs = sorted({r.dof for r in results})
    if plot:
        from auvmodel.pipeline.damping.plot import plot_damping
        plot_damping(spec, plot, dofs)
    emit(specs.dump(spec), damping_report(spec, dofs), out, quiet)


@experiment.command("decay")
@plausibility_options(negative=True)
@click.argument("tracks", nargs=-1, type=click.Path(dir_okay=False))
@click.option("--setup", "setup_path", required=True, type=click.Path(dir_okay=False),
              help="The rig file (auvmodel_decay_setup: 1).")
@click.option("--ratio", type=float,
              help="L_full / L_model: scale the added mass to full size (R^3, R^4, R^5).")
@click.option("--rho-full", type=float, help="Full-scale water density [kg/m^3].")
@click.option("--select", type=click.Choice(["all", "lowest-error"]), default="all",
              show_default=True, help="Mean of all runs, or seed 002's lowest-error group.")
@click.option("--coupling", type=click.Choice(["neglected", "subtracted"]),
              default="neglected", show_default=True,
              help="What the pendulum identifies, A11 l^2 + 2 A15 l + A55: keep or subtract.")
@click.option("--damping", type=click.Choice(["both", "linear", "quadratic"]),
              default="both", show_default=True, help="Damping terms of the decay equation.")
@click.option("--source", default="decay", show_default=True, help="Name of the experiment.")
@click.option("--plot", type=click.Path(dir_okay=False),
              help="PNG of the tracked angle and the fitted decay (extra plot).")
@click.option("-o", "--output", "out", type=click.Path(dir_okay=False, allow_dash=True),
              help="Write the spec to this file (its added-mass experiments only), "
                   "'-' for stdout.  Without -o only the report is printed.")
def decay(tracks, setup_path, ratio, rho_full, select, coupling, damping, source, plot, out):
    """Added mass and damping from free-decay tracks of a pendulum or torsion rig."""
    import yaml

    from auvmodel.pipeline.core import spec as specs
    from auvmodel.pipeline.stages.experiment_decay import experiment_decay

    spec = specs.read_spec_for_update(out) if wants_file(out) else None
    spec, analysis = experiment_decay(list(tracks), setup_path, spec, command_line(), source,
                                      ratio, rho_full, select, coupling, damping)
    if plot:
        from auvmodel.pipeline.damping.plot import plot_decay
        plot_decay(analysis.runs, plot)
    block = spec["added_mass"]["experiments"][source]
    summary = {k: block[k] for k in ("dof", "added_mass", "damping_linear",
                                     "damping_quadratic", "period", "zeta") if k in block}
    if "scaled" in block:
        summary["scaled"] = block["scaled"]
    emit(specs.dump(spec), yaml.safe_dump(summary, sort_keys=False), out)


@experiment.command("trajectory")
@click.argument("logs", nargs=-1, required=True, type=click.Path())
@click.option("--source", default="trajectory", show_default=True, help="Name of the source.")
@click.option("--format", "fmt", help="Format of the logs (see `auvmodel formats`).")
@click.option("--topic", "topics", multiple=True, metavar="ROLE=NAME",
              help="Bag topic or telemetry message of a role (repeatable), e.g. "
                   "odometry=/rov/odom, command:thr1=/thr1/cmd_thrust, velocity=ODOMETRY.")
@click.option("--rate", type=float, help="Grid rate [Hz] (default: fastest velocity channel).")
@click.option("--start", type=float, help="Use the logs from this time [s, from their start].")
@click.option("--stop", type=float, help="Use the logs up to this time [s].")
@click.option("--window", type=float, default=0.5, show_default=True,
              help="Savitzky-Golay window (order 3) for the derivatives [s].")
@click.option("--oe-window", type=float, default=10.0, show_default=True,
              help="Output-error simulation windows [s], each with its initial velocity "
                   "estimated.")
@click.option("--equation-error-only", is_flag=True, help="Skip the output-error step.")
@log_options(allow_auto_offset=True)
@click.option("--thrusters", "thrusters_spec", type=click.Path(dir_okay=False),
              help="Spec whose actuators block turns logged commands into tau (default: "
                   "the -o spec).")
@click.option("--no-restoring", is_flag=True,
              help="Do not fit W - B, W GM_T, W GM_L (taken as 0).")
@click.option("--max-relative", type=float, default=0.5, show_default=True,
              help="Refuse a coefficient whose 95 % half-width exceeds this x |value|.")
@click.option("--dof", "dofs", multiple=True, type=click.Choice(
    ["surge", "sway", "heave", "roll", "pitch", "yaw"]), help="Identify only these DOFs.")
@click.option("-o", "--output", "out", type=click.Path(dir_okay=False),
              help="Write the spec to this file (its experiment sources only), '-' for "
                   "stdout.  Without -o only the report is printed.")
@click.option("-q", "--quiet", is_flag=True, help="No report on stderr.")
def trajectory(logs, source, fmt, topics, rate, start, stop, window, oe_window,
               equation_error_only, segments, time_offset, command_map, pwm, thrusters_spec,
               no_restoring, max_relative, dofs, out, quiet):
    """M_ii, D_L and D_Q with 95 % intervals from free-running logs (time, nu, tau)."""
    from auvmodel.pipeline.core import spec as specs
    from auvmodel.pipeline.experiments.identification import IdentifyOptions
    from auvmodel.pipeline.stages.trajectory import (TrajectoryOptions, experiment_trajectory,
                                                     identification_report)

    from .progress import reporter

    ident = IdentifyOptions(window=window, oe_window=oe_window,
                            output_error=not equation_error_only, max_relative=max_relative,
                            dofs=tuple(dofs) or None, restoring=not no_restoring)
    opts = TrajectoryOptions(source=source, format=fmt, rate=rate, start=start, stop=stop,
                             identify=ident, topics=tuple(topics) or None,
                             time_offset=time_offset, segments=segments,
                             commands=command_options(command_map, pwm),
                             progress=reporter(quiet))
    spec = specs.read_spec_for_update(out) if wants_file(out) else None
    thrusters = specs.load(thrusters_spec) if thrusters_spec else None
    spec, result = experiment_trajectory(list(logs), spec, command_line(), opts,
                                         thrusters_from=thrusters)
    emit(specs.dump(spec), identification_report(result), out, quiet)
