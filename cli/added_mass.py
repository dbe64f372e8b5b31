"""``auvmodel added-mass``."""
from __future__ import annotations

import click

from .common import command_line, write_output
from .aliases import MATRIX_AXES, renamed
from .output import SPEC_OUTPUT_HELP, emit, wants_file
from .plausibility import plausibility_options


@click.command("added-mass", cls=renamed({"--limit": "--frequency-limit",
                                             "--origin-at": "--file-origin-at"}))
@plausibility_options(negative=True)
@click.argument("sources", nargs=-1)
@click.option("--rho", type=float, help="Water density [kg/m^3] (no silent default).")
@click.option("--length", type=float, help="WAMIT length scale ULEN [m] (else from the .out).")
@click.option("--out", "out_file", type=click.Path(exists=True, dir_okay=False),
              help="The WAMIT run's .out: rho (when printed), ULEN, number of bodies.")
@click.option("--gdf", type=click.Path(exists=True, dir_okay=False),
              help="The WAMIT run's .gdf: ULEN.")
@click.option("--format", "format_", metavar="NAME", help="Input format (wamit-1, mcc).")
@click.option("--units", type=click.Choice(["si", "per-rho"]),
              help="MCC values: SI, or divided by rho (multiplied back).")
@click.option("--negative", is_flag=True, help="MCC values are derivatives X_udot < 0.")
@click.option("--axes", type=MATRIX_AXES,
              help="Axes of the matrix, the body directions of its x, y, z: FLU (x forward, "
                   "z up: WAMIT), BRU (x aft, z up) or FRD (Fossen's).")
@click.option("--frequency-limit", "limit", type=click.Choice(["zero", "infinite"]),
              default="zero", show_default=True,
              help="Which frequency limit the control model uses (A(0): manoeuvring).")
@click.option("--period", type=float, help="Use the matrix at this wave period [s] instead.")
@click.option("--frequency-column", is_flag=True,
              help="Column 1 of the .1 file is frequency [rad/s] (IPEROUT = 2), not period.")
@click.option("--bodies", type=int, help="Number of bodies in the file.")
@click.option("--body", type=int, default=1, show_default=True, help="Which body to take.")
@click.option("--file-origin-at", "origin_at", nargs=3, type=float, metavar="X Y Z",
              help="Where the file's origin lies, relative to the spec's reference point "
                   "[m, Fossen axes]: the matrix is moved to the reference point.")
@click.option("--symmetrize", is_flag=True, help="Use 1/2 (M + M^T) and report the rest.")
@click.option("--pair-threshold", type=float, default=1.0, show_default=True,
              help="Flag pairs with |a_ij - a_ji| / sqrt(a_ii a_jj) above this [%].")
@click.option("--source", help="Name of the source (one input only).")
@click.option("--primitives", type=click.Path(dir_okay=False),
              help="A first guess from spheres, spheroids and cylinders (SHAPES.yaml).")
@click.option("--mesh", type=click.Path(exists=True, dir_okay=False),
              help="Solve a hull mesh with the embedded BEM solver (extra bem).")
@click.option("--mesh-units", help="Length unit of a mesh file without one (STL: required).")
@click.option("--mesh-axes", type=MATRIX_AXES, default="FLU", show_default=True,
              help="Axes of the mesh, as --axes: FLU (x forward, z up), BRU or FRD.")
@click.option("--symmetry", type=click.Choice(["detect", "none"]), default="detect",
              show_default=True, help="Use mirror or rotation symmetry found in the mesh.")
@click.option("--depth", type=float,
              help="Solve --mesh with the free surface: body origin this far below it [m].")
@click.option("--omega", "omegas", type=float, multiple=True,
              help="With --depth: also A(omega) and B(omega) at these frequencies [rad/s].")
@click.option("--depth-study", "depth_study", type=float, multiple=True,
              help="With --mesh: the diagonal against these depths [m] (free surface).")
@click.option("--write-wamit", type=click.Path(dir_okay=False),
              help="Also write the solved matrix as a WAMIT .1 file.")
@click.option("-o", "--output", "out", type=click.Path(dir_okay=False, allow_dash=True),
              help=SPEC_OUTPUT_HELP)
@click.option("-q", "--quiet", is_flag=True, help="No progress of the --mesh solves on stderr.")
def added_mass(sources, rho, length, out_file, gdf, format_, units, negative, axes, limit, period,
               frequency_column, bodies, body, origin_at, symmetrize, pair_threshold, source,
               primitives, mesh, mesh_units, mesh_axes, symmetry, depth, omegas, depth_study,
               write_wamit, out, quiet):
    """Added mass from WAMIT .1 files, MCC matrices or a hull mesh, checked and merged.

    Every matrix is converted to positive added mass in Fossen body axes at the spec's
    reference point; symmetry and positive definiteness are checked and reported.
    """
    from auvmodel.cli.progress import reporter
    from auvmodel.pipeline.core import spec as specs
    from auvmodel.pipeline.stages.added_mass import run_added_mass

    if (depth is not None or depth_study) and not mesh:
        raise click.UsageError("--depth and --depth-study need --mesh")
    if depth_study:
        # `--depth-study D1 D2 ...`: click gives the first depth to the option and the rest
        # to SOURCES, which a depth study has none of
        try:
            depth_study = tuple(depth_study) + tuple(float(x) for x in sources)
        except ValueError:
            raise click.UsageError("--depth-study takes depths [m] and no added-mass files")
        from auvmodel.pipeline.stages.added_mass_surface import depth_study_report
        write_output(specs.dump_plain(depth_study_report(mesh, rho, list(depth_study),
                                                         mesh_units,
                                                         progress=reporter(quiet))), out)
        return
    if depth is not None:
        from auvmodel.pipeline.stages.added_mass_surface import near_surface_report
        write_output(specs.dump_plain(near_surface_report(mesh, rho, depth, list(omegas),
                                                          mesh_units,
                                                          progress=reporter(quiet))), out)
        return

    spec = specs.read_spec_for_update(out) if wants_file(out) else None
    spec, report = run_added_mass(
        list(sources), mesh, spec, command_line(), rho=rho, length=length, out=out_file,
        gdf=gdf, format=format_,
        units=units, negative=negative, axes=axes, limit=limit, period=period,
        column1="frequency" if frequency_column else "period", bodies=bodies, body=body,
        origin_at=origin_at, symmetrize=symmetrize, pair_threshold=pair_threshold / 100,
        source=source, mesh_units=mesh_units, mesh_axes=mesh_axes, symmetry=symmetry,
        write_wamit=write_wamit, progress=reporter(quiet),
        primitives=primitives)
    emit(specs.dump(spec), report, out)
