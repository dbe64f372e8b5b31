"""``auvmodel thrusters``."""
from __future__ import annotations

import sys

import click

from .output import emit, wants_file
from .common import (DOF_CHOICE, DOFS, EXIT_GATE_FAILED, command_line, parse_pairs,
                     write_output)
from .plausibility import plausibility_options


@click.command("thrusters")
@plausibility_options()       # a spec's fluid.rho outside water
@click.argument("spec_path", metavar="[SPEC]", required=False,
                type=click.Path(exists=True, dir_okay=False))
@click.option("--layout", type=click.Path(exists=True, dir_okay=False),
              help="Thruster layout YAML (positions, directions, thrust curves, limits) to "
                   "write into the spec's actuators block.")
@click.option("-o", "--output", "out", type=click.Path(dir_okay=False, allow_dash=True),
              help="With --layout: write the spec to this file (its actuators block "
                   "only), '-' for stdout.  The report is printed either way.")
@click.option("--report", type=click.Path(dir_okay=False),
              help="The analysis (T, rank, attainable wrench, speed envelope) as YAML.")
@click.option("--plot", type=click.Path(dir_okay=False),
              help="PNG of the attainable polygon of the --pair DOFs.")
@click.option("--pair", nargs=2, type=DOF_CHOICE, default=("surge", "yaw"), show_default=True,
              help="The two DOFs of the attainable polygon (the other four at zero).")
@click.option("--require-dof", type=DOF_CHOICE, multiple=True,
              help="Gate: a DOF the mission needs must be controlled (exit 3). Repeatable.")
@click.option("--require-speed", multiple=True, metavar="DOF=SPEED",
              help="Gate: the steady speed at the attainable force must reach SPEED [m/s | "
                   "rad/s; negative: reverse] (exit 3). Repeatable.")
def thrusters(spec_path, layout, out, report, plot, pair, require_dof, require_speed):
    """Thrusters: configuration matrix T, rank and controlled DOFs, the attainable wrench,
    the speed envelope, and the attainable polygon of a DOF pair.

    tau = T f, column [d; r x d] per thruster (Fossen 2021 sec. 11.2); attainable: each DOF
    alone, the other five held at zero; speed: D_L u + D_Q u|u| = attainable force.
    """
    from auvmodel.pipeline.core import spec as specs
    from auvmodel.pipeline.stages.thrusters_report import (analysis_block, plot as draw,
                                                           report_text, run_thrusters)
    spec = specs.load(spec_path) if spec_path else None
    if spec is None and wants_file(out):
        spec = specs.read_spec_for_update(out)
    speeds = parse_pairs(require_speed, "--require-speed", "DOF=SPEED", DOFS)
    spec, analysis, gates = run_thrusters(spec, layout, command_line(), require_dof, speeds)
    if report:
        write_output(specs.dump_plain(analysis_block(analysis)), report)
    if plot:
        draw(analysis, tuple(pair), plot)
        click.echo(f"wrote {plot}", err=True)
    text = report_text(analysis) + "".join(
        f"gate {'pass' if g['passed'] else 'FAIL'}: {g['name']}: {g['detail']}\n" for g in gates)
    # the spec changes only with a layout; without one -o has nothing to write
    emit(specs.dump(spec), text, out if layout else None)
    if not all(g["passed"] for g in gates):
        sys.exit(EXIT_GATE_FAILED)
