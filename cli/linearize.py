"""``auvmodel linearize``."""
from __future__ import annotations

import click

from .common import DOF_CHOICE, parse_added_mass, write_output
from .plausibility import plausibility_options


@click.command("linearize")
@plausibility_options()       # a spec's fluid.rho outside water
@click.argument("spec_path", metavar="SPEC", type=click.Path(exists=True, dir_okay=False))
@click.option("--nu0", nargs=6, type=float, metavar="U V W P Q R",
              help="Operating point: body velocities [m/s, rad/s] (default rest).")
@click.option("--eta0", nargs=6, type=float, metavar="X Y Z PHI THETA PSI",
              help="Operating point: position [m] and Euler angles [rad] (default level).")
@click.option("--uncertain", type=DOF_CHOICE, multiple=True,
              help="DOFs whose damping spans the uncertainty box (default every DOF with an "
                   "interval: up to 64 corners).")
@click.option("--added-mass", multiple=True, metavar="DOF=VALUE",
              help="Diagonal added mass when the spec has none [kg | kg m^2].")
@click.option("--format", "fmt", type=click.Choice(["yaml", "json"]), default="yaml",
              show_default=True)
@click.option("-o", "--output", "out", type=click.Path(dir_okay=False),
              help="Write the model here (else stdout).")
@click.option("--matlab", type=click.Path(dir_okay=False),
              help="Also write a MATLAB script with ureal parameters: every interval of the "
                   "spec, or with --uncertain the damping of those DOFs.")
def linearize(spec_path, nu0, eta0, uncertain, added_mass, fmt, out, matlab):
    """Linear 6-DOF state space about an operating point, with its uncertainty corners."""
    from auvmodel.pipeline.core import spec as specs
    from auvmodel.pipeline.control.linear_models import matlab_script
    from auvmodel.pipeline.stages.thrusters import linear_document
    from auvmodel.pipeline.vehicle.plant import vehicle_from_spec

    spec = specs.load(spec_path)
    v = vehicle_from_spec(spec, parse_added_mass(added_mass))
    # with thrusters the document also holds the thruster-input plant B·T
    doc = linear_document(spec, v, nu0 or None, eta0 or None, list(uncertain) or None)
    from auvmodel.pipeline.control.uncertain_models import (parameters_block,
                                                             uncertain_matlab_script)
    from auvmodel.pipeline.vehicle.uncertain import parameters_from_spec
    pset = parameters_from_spec(spec, v)
    doc["uncertain_parameters"] = parameters_block(pset)     # every interval of the spec
    if fmt == "json":
        import json
        text = json.dumps(doc, indent=1) + "\n"
    else:
        text = specs.dump_plain(doc)
    if matlab and uncertain:            # the damping box of the chosen DOFs only
        write_output(matlab_script(v, nu0 or None, eta0 or None, list(uncertain)), matlab)
    elif matlab:                        # one ureal per interval: damping, M_A, M_RB, delta
        write_output(uncertain_matlab_script(v, pset, nu0 or None, eta0 or None), matlab)
    write_output(text, out)
