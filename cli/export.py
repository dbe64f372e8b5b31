"""``auvmodel export``."""
from __future__ import annotations

import click

from auvmodel.pipeline.exports import KINDS



@click.command("export")
@click.argument("spec_path", metavar="SPEC", type=click.Path(exists=True, dir_okay=False))
@click.option("--kind", type=click.Choice(list(KINDS)), required=True,
              help="; ".join(f"{k}: {what}" for k, (_, _, what) in KINDS.items()) + ".")
@click.option("-o", "--output", "out", required=True, type=click.Path(dir_okay=False),
              help="The file to write.")
@click.option("--legacy-added-mass", is_flag=True,
              help="gz-sim: the plugin's <xDotU> terms instead of <fluid_added_mass>.")
@click.option("--link-origin", nargs=3, type=float, metavar="X Y Z",
              help="Move the matrices to this point [m, Fossen axes] (default the reference "
                   "point).")
def export(spec_path, kind, out, legacy_added_mass, link_origin):
    """Write the spec for a simulator, with the conversions stated in the file.

    A non-positive-definite added mass or a non-dissipative damping is refused (exit 1).
    """
    from auvmodel.pipeline.core import spec as specs
    from auvmodel.pipeline.exports.common import export as run
    options = {}
    if link_origin:
        options["link_origin"] = tuple(link_origin)
    if legacy_added_mass:
        if kind != "gz-sim":
            raise click.UsageError("--legacy-added-mass is a gz-sim option")
        options["added_mass"] = "legacy"
    report = run(specs.load(spec_path), kind, out, **options)
    # the report's warnings were shown once already, as warnings, while it was written
    for f in report.files:
        click.echo(f"wrote {f}", err=True)
