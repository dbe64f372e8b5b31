"""``auvmodel merge``."""
from __future__ import annotations

import click

from .common import DOF_CHOICE, command_line, parse_weights
from .plausibility import plausibility_options


@click.command("merge")
@plausibility_options()       # a spec's fluid.rho outside water
@click.argument("spec_path", metavar="SPEC", type=click.Path(exists=True, dir_okay=False))
@click.option("--dof", type=DOF_CHOICE, multiple=True, help="Only these DOFs.")
@click.option("--weights", multiple=True, metavar="NAME=W",
              help="Weight of a source in the mean (default 1). Repeatable.")
@click.option("--method", type=click.Choice(["weighted", "mean", "median", "inverse-variance"]),
              help="How the nominal is formed (default: the DOF's last, else weighted).")
@click.option("--floor", "floor_percent", type=click.FloatRange(min=0), metavar="PCT",
              help="Least 95 % uncertainty of a source's force in the disagreement test "
                   "(default 5).")
@click.option("-o", "--output", "out", type=click.Path(dir_okay=False, allow_dash=True),
              help="Write the merged spec here (may be SPEC itself; '-' for stdout). "
                   "Without -o only the report is printed.")
@click.option("-q", "--quiet", is_flag=True, help="No report on stderr.")
def merge(spec_path, dof, weights, method, floor_percent, out, quiet):
    """Re-merge the damping sources of SPEC (nominal = weighted mean, margins = spread)."""
    from auvmodel.pipeline.core import spec as specs
    from auvmodel.pipeline.stages.fit_damping import merge_spec
    from auvmodel.pipeline.damping.report import damping_report

    spec = merge_spec(specs.load(spec_path), list(dof) or None, parse_weights(weights),
                      command_line(), method, floor_percent)
    from .output import emit
    emit(specs.dump(spec), damping_report(spec, list(dof) or None), out, quiet)
