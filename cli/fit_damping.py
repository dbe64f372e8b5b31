"""``auvmodel fit-damping``."""
from __future__ import annotations

import click

from .common import DOF_CHOICE, command_line, parse_units
from .aliases import renamed
from .output import emit, wants_file
from .plausibility import plausibility_options


@click.command("fit-damping", cls=renamed({"--spec-rho": "--rho",
                                              "--moment-point": "--moments-about"}))
@plausibility_options()       # NNLS fits: a damping term is never negative
@click.argument("files", nargs=-1, required=True, type=click.Path(dir_okay=False))
@click.option("--dof", type=DOF_CHOICE, help="Only this DOF (a table may hold several).")
@click.option("--source", help="Name of the source in the spec (one file only).")
@click.option("--format", "format_", metavar="NAME",
              help="Input format, when detection is not wanted (see `auvmodel formats`).")
@click.option("--units", multiple=True, metavar="COL=UNIT|si",
              help="Unit of a column that has none (Fluent), or 'si'. Repeatable.")
@click.option("--column", help="The force or moment column (name or part of it).")
@click.option("--x-kind", type=click.Choice(["speed", "angular_rate", "iteration", "time"]),
              help="What the first column holds, when its name and unit do not say.")
@click.option("--model", type=click.Choice(["both", "linear", "quadratic", "auto"]),
              default="both", show_default=True,
              help="F = linear·v + quadratic·v|v| (both), one term, or the lower-RMSE model.")
@click.option("--velocity", type=click.Choice(["body", "inflow"]),
              help="The speed is the body's (default) or the inflow's (fixed body in a tunnel).")
@click.option("--force", "force_sign", type=click.Choice(["resisting", "on-body"]),
              help="The force resists the motion (default) or is the force on the body.")
@click.option("--axes", metavar="XYZ",
              help="CFD x, y, z as body directions F/B R/L D/U, e.g. FRD (default) or FLU.")
@click.option("--moments-about", "moment_point", nargs=3, type=float, metavar="X Y Z",
              help="Point the CFD moments are about [m, CFD axes].")
@click.option("--input-rho", "rho", type=float,
              help="Fluid density the inputs were computed at, when they do not say "
                   "[kg/m^3] (scaled to the spec's).")
@click.option("--kind", type=click.Choice(["cfd", "experiment"]),
              help="What the inputs are (default cfd).")
@click.option("--window", type=int,
              help="Convergence window [samples] (default 100, or the sweep file's).")
@click.option("--flat-tol", type=float,
              help="Largest (max - min)/|mean| over the window [%] (default 0.5).")
@click.option("--drift-tol", type=float,
              help="Largest drift over the window relative to |mean| [%] (default 0.1).")
@click.option("--abs-tol", type=float, help="Absolute tolerance for near-zero monitors.")
@click.option("--scale", type=float, help="Below this |mean| the absolute tolerance applies.")
@click.option("--force-unconverged", is_flag=True, help="Use runs that have not converged.")
@click.option("--rho", "spec_rho", type=float,
              help="The spec's water density [kg/m^3] (default: the inputs', when they agree).")
@click.option("--reference-point", nargs=3, type=float, metavar="X Y Z",
              help="Reference point of a new spec [m, body axes].")
@click.option("--reference-name", default="origin", show_default=True,
              help="Name of that reference point.")
@click.option("--vehicle", help="Vehicle name for a new spec.")
@click.option("-o", "--output", "out", type=click.Path(dir_okay=False, allow_dash=True),
              help="Write the spec to this file (only its fit-damping sources), '-' "
                   "for stdout.  Without -o only the report is printed.")
@click.option("--plot", type=click.Path(dir_okay=False), help="Write a PNG plot (extra plot).")
@click.option("-q", "--quiet", is_flag=True, help="No report on stderr.")
def fit_damping(files, dof, source, format_, units, column, x_kind, model, velocity, force_sign, axes,
                moment_point, rho, kind, window, flat_tol, drift_tol, abs_tol, scale,
                force_unconverged, spec_rho, reference_point, reference_name, vehicle, out,
                plot, quiet):
    """Fit F = linear·v + quadratic·v|v| to sweeps and merge the sources of each DOF.

    FILES are sweep tables (STAR-CCM+, CFX, Fluent, plain CSV), sweep files (YAML listing
    one monitor history per speed) or published fits (YAML/CSV).  Without -o the report
    is printed and nothing written; inputs are never modified.
    """
    from auvmodel.pipeline.core import spec as specs
    from auvmodel.pipeline.damping.convergence import criteria_from_options
    from auvmodel.pipeline.stages.fit_damping import FitDampingOptions, fit_damping as run
    from auvmodel.pipeline.damping.report import damping_report

    opts = FitDampingOptions(
        dof=dof, source=source, format=format_, units=parse_units(units), column=column,
        x_kind=x_kind,
        model=model, conventions={"velocity": velocity, "force": force_sign, "axes": axes,
                                  "moment_point": moment_point},
        rho=rho, kind=kind, force_unconverged=force_unconverged,
        criteria=criteria_from_options(window, flat_tol, drift_tol, abs_tol, scale))
    existing = specs.read_spec_for_update(out) if wants_file(out) else None
    ref = None if reference_point is None else {
        "name": reference_name, "position": list(reference_point), "assumed": False,
        "note": "given on the command line"}
    spec, results = run(list(files), opts, existing, command_line(), spec_rho, ref, vehicle)
    text = specs.dump(spec)
    if plot:
        from auvmodel.pipeline.damping.plot import plot_damping
        plot_damping(spec, plot, sorted({r.dof for r in results}))
    emit(text, damping_report(spec, sorted({r.dof for r in results})), out, quiet)
