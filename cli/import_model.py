"""``auvmodel import``."""
from __future__ import annotations

import click

from .common import command_line
from .output import emit, wants_file
from .plausibility import plausibility_options


@click.command("import")
@plausibility_options()
@click.argument("file", type=click.Path(exists=True, dir_okay=False))
@click.option("-o", "--output", "out", type=click.Path(dir_okay=False, allow_dash=True),
              help="Write the spec to this file (owner `import`), '-' for stdout; "
                   "without -o only the report is printed.")
@click.option("--format", "format_", metavar="NAME",
              help="gz-sdf, uuv-xacro, uuv-params, mss-mat or model-json (default: "
                   "detected).")
@click.option("--mass-properties", type=click.Path(exists=True, dir_okay=False),
              help="YAML (auvmodel_mass_properties: 1) with what the file lacks: mass, cg, "
                   "inertia, volume, cb, rho, g, neutrally_buoyant.")
@click.option("--mass", type=float, help="Mass [kg].")
@click.option("--cg", nargs=3, type=float, metavar="X Y Z",
              help="CG from the link origin [m, Fossen axes].")
@click.option("--inertia", nargs=3, type=float, metavar="IX IY IZ",
              help="Principal moments about the CG [kg m^2].")
@click.option("--volume", type=float, help="Displaced volume [m^3].")
@click.option("--cb", nargs=3, type=float, metavar="X Y Z",
              help="Centre of buoyancy from the link origin [m, Fossen axes].")
@click.option("--rho", type=float, help="Fluid density [kg/m^3].")
@click.option("--g", "gravity", type=float, help="Gravity [m/s^2].")
@click.option("--neutrally-buoyant", is_flag=True, help="Volume = mass / rho.")
@click.option("--legacy-quadratic", type=click.Choice(["abs", "product"]), default="abs",
              show_default=True,
              help="gz-sim <xUU> names: u|u| (the plugin before PR #1784, the examples' "
                   "intent) or u*u (gz-sim >= 7; refused: not a damping term).")
@click.option("--namespace", help="UUV xacro: the value of ${namespace}.")
@click.option("--source", help="Name of the sources written (default the file's stem).")
def import_model(file, out, format_, mass_properties, mass, cg, inertia, volume, cb, rho,
                 gravity, neutrally_buoyant, legacy_quadratic, namespace, source):
    """Import a simulator model (gz-sim SDF, UUV Simulator xacro or params.yaml, MSS MAT,
    auvmodel JSON): signs, frames and reference point converted back, as sources with the
    file's provenance; what the file lacks comes from --mass-properties or the options."""
    import dataclasses

    from auvmodel.pipeline.core import spec as specs
    from auvmodel.pipeline.stages.import_model import (MassProperties, import_model as run,
                                                       read_mass_properties)
    mp = read_mass_properties(mass_properties) if mass_properties else MassProperties()
    given = {k: v for k, v in (("mass", mass), ("cg", cg or None), ("inertia", inertia or None),
                               ("volume", volume), ("cb", cb or None), ("rho", rho),
                               ("g", gravity)) if v is not None}
    if neutrally_buoyant:
        given["neutrally_buoyant"] = True
    mp = dataclasses.replace(mp, **given)
    spec = specs.read_spec_for_update(out) if wants_file(out) else None
    spec, report = run(file, spec, command_line(), format=format_, mass_properties=mp,
                       source=source, legacy_quadratic=legacy_quadratic, namespace=namespace)
    lines = [f"read {report.path} as {report.format}"] + [
        f"not found: {x}" for x in report.not_found]
    emit(specs.dump(spec), "\n".join(lines) + "\n", out)
