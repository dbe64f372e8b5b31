"""``auvmodel rigid-body``."""
from __future__ import annotations

import click

from .common import command_line
from .aliases import renamed
from .output import SPEC_OUTPUT_HELP, emit, wants_file
from .plausibility import plausibility_options


@click.command("rigid-body", cls=renamed({"--about": "--inertia-about"}))
@plausibility_options()
@click.argument("spec_path", metavar="[SPEC]", required=False,
                type=click.Path(exists=True, dir_okay=False))
@click.option("--mass", type=float, required=True, help="Mass [kg].")
@click.option("--cg", nargs=3, type=float, required=True, metavar="X Y Z",
              help="Centre of gravity about the reference point [m, body axes].")
@click.option("--inertia", nargs=3, type=float, required=True, metavar="IX IY IZ",
              help="Moments of inertia [kg m^2].")
@click.option("--products", nargs=3, type=float, default=(0.0, 0.0, 0.0), metavar="IXY IXZ IYZ",
              help="Products of inertia [kg m^2] (default 0: principal axes = body axes).")
@click.option("--products-sign", type=click.Choice(["fossen", "tensor"]), default="fossen",
              show_default=True, help="fossen: positive integrals Ixy = ∫xy dm (the tensor "
              "holds -Ixy); tensor: the off-diagonal tensor entries as given.")
@click.option("--inertia-about", "about", type=click.Choice(["cg", "reference", "co"]),
              default="cg", show_default=True,
              help="Point the inertia is given about: the CG (moved to the reference point "
                   "with the parallel-axis rule) or the reference point ('co': the same).")
@click.option("--volume", type=float, help="Displaced volume [m^3].")
@click.option("--cb", nargs=3, type=float, metavar="X Y Z", help="Centre of buoyancy [m].")
@click.option("--dimensions", nargs=3, type=float, metavar="L W H",
              help="Overall length, width, height [m] (UUV Simulator's <box>).")
@click.option("--mass-tolerance", type=float, metavar="PCT",
              help="Uncertainty of the mass, ± percent (default exact).")
@click.option("--inertia-tolerance", type=float, metavar="PCT",
              help="Uncertainty of each principal moment about the CG, ± percent.")
@click.option("--cg-tolerance", nargs=3, type=float, metavar="DX DY DZ",
              help="Uncertainty of the CG, ± [m] per axis.")
@click.option("--cb-tolerance", nargs=3, type=float, metavar="DX DY DZ",
              help="Uncertainty of the CB, ± [m] per axis.")
@click.option("--rho", type=float, help="Fluid density [kg/m^3] (sets the spec's fluid).")
@click.option("--g", "gravity", type=float, help="Gravity [m/s^2] (sets the spec's fluid).")
@click.option("-o", "--output", "out", type=click.Path(dir_okay=False, allow_dash=True),
              help=SPEC_OUTPUT_HELP)
def rigid_body(spec_path, mass, cg, inertia, products, products_sign, about, volume, cb,
               dimensions, mass_tolerance, inertia_tolerance, cg_tolerance, cb_tolerance,
               rho, gravity, out):
    """Write the spec's rigid-body block: M_RB about the reference point, W and B.

    The report gives W, B, W - B and the restoring arm BG = z_G - z_B (a submerged body's
    metacentric heights GM_T = GM_L = BG)."""
    from auvmodel.pipeline.core import spec as specs
    from auvmodel.pipeline.stages.rigid_body import put_rigid_body, rigid_body_report

    spec = specs.load(spec_path) if spec_path else (
        specs.read_spec_for_update(out) if wants_file(out) else None)
    spec = put_rigid_body(spec, command_line(), rho=rho, g=gravity, mass=mass, r_g=cg,
                          moments=inertia, products=products, products_sign=products_sign,
                          about="co" if about == "reference" else about, volume=volume, r_b=cb,
                          dimensions=dimensions or None,
                          tolerances={"mass_percent": mass_tolerance,
                                      "inertia_percent": inertia_tolerance,
                                      "cg": cg_tolerance or None, "cb": cb_tolerance or None})
    emit(specs.dump(spec), rigid_body_report(spec), out)
