"""``auvmodel export``."""
from __future__ import annotations

import click

from auvmodel.pipeline.exports import KINDS
from .plausibility import plausibility_options



@click.command("export")
@plausibility_options()       # a spec's fluid.rho outside water
@click.argument("spec_path", metavar="SPEC", type=click.Path(exists=True, dir_okay=False))
@click.option("--kind", type=click.Choice(list(KINDS)), required=True,
              help="; ".join(f"{k}: {what}" for k, (_, _, what) in KINDS.items()) + ".")
@click.option("-o", "--output", "out", required=True, type=click.Path(dir_okay=False),
              help="The file to write.")
@click.option("--legacy-added-mass", is_flag=True,
              help="gz-sim: the plugin's <xDotU> terms instead of <fluid_added_mass>.")
@click.option("--link-origin", nargs=3, type=float, metavar="X Y Z",
              help="Move the matrices to this point [m, Fossen axes] (default: the reference "
                   "point; uuv: the CG).")
@click.option("--link-at", type=click.Choice(["cg", "reference"]),
              help="The link origin at the CG or at the spec's reference point.")
@click.option("--gz-version", type=click.Choice(["fortress", "garden", "harmonic"]),
              help="gz-sim: the release targeted (SDF version, plugin names, added-mass "
                   "path); default harmonic.")
@click.option("--link-name", help="Name of the link (default base_link).")
@click.option("--model-name", help="Name of the model / robot (default the vehicle's).")
@click.option("--namespace", help="gz-sim: the plugin's namespace; uuv: the link is "
                                   "NAMESPACE/LINK.")
@click.option("--neutrally-buoyant", is_flag=True,
              help="Without a volume in the spec, take volume = mass / rho instead of "
                   "refusing.")
@click.option("--dimensions", nargs=3, type=float, metavar="L W H",
              help="uuv: length, width, height [m] for <box> (default the spec's).")
@click.option("--drop-quadratic-cross", is_flag=True,
              help="uuv: drop off-diagonal quadratic damping (the plugin uses only the "
                   "diagonal) instead of refusing.")
def export(spec_path, kind, out, legacy_added_mass, link_origin, link_at, gz_version,
           link_name, model_name, namespace, neutrally_buoyant, dimensions,
           drop_quadratic_cross):
    """Write the spec for a simulator, with the conversions stated in the file.

    Refused (exit 1): M_RB + M_A not positive definite, a damping law that injects energy
    as the simulator applies it, a gz-sim vehicle with no volume (it would sink).
    """
    from auvmodel.pipeline.core import spec as specs
    from auvmodel.pipeline.exports.common import export as run
    if link_origin and link_at:
        raise click.UsageError("give --link-origin or --link-at, not both")
    options = {k: v for k, v in (
        ("link_origin", tuple(link_origin) if link_origin else link_at),
        ("gz_version", gz_version), ("link_name", link_name), ("model_name", model_name),
        ("namespace", namespace), ("neutrally_buoyant", neutrally_buoyant or None),
        ("dimensions", tuple(dimensions) if dimensions else None),
        ("drop_quadratic_cross", drop_quadratic_cross or None)) if v is not None}
    if legacy_added_mass:
        if kind != "gz-sim":
            raise click.UsageError("--legacy-added-mass is a gz-sim option")
        options["added_mass"] = "legacy"
    report = run(specs.load(spec_path), kind, out, **options)
    # the report's warnings were shown once already, as warnings, while it was written
    for f in report.files:
        click.echo(f"wrote {f}", err=True)
