"""``auvmodel cfd``: CFD study tools (mesh independence, validation, PMM, design sweeps)."""
from __future__ import annotations

import click

from .common import DOFS, EXIT_GATE_FAILED, write_output
from .plausibility import plausibility_options


@click.group("cfd")
def cfd():
    """CFD study tools: mesh independence, validation, forced oscillation, design sweeps."""


def _emit(block: dict, out: str | None) -> None:
    from auvmodel.pipeline.core import spec as specs
    write_output(specs.dump_plain(block), out)


@cfd.command("mesh-study")
@click.argument("table", type=click.Path(dir_okay=False))
@click.option("--quantity", help="The result column (default: the one that is not a mesh size).")
@click.option("--face-size", help="The face-size column [length unit in its header].")
@click.option("--cells", help="The cell-count column.")
@click.option("--dimensions", type=int, default=3, show_default=True,
              help="2 or 3: h = (1/N)^(1/d) from cell counts.")
@click.option("--formal-order", type=float, default=2.0, show_default=True)
@click.option("--high-order", type=click.Choice(["cap", "safety-factor"]), default="cap",
              show_default=True, help="An order above 1.5x the formal one: cap it, or keep it "
                                      "with a safety factor of 3.")
@click.option("--selected", type=float, help="The mesh chosen for production (face size [m], "
                                              "or cell count when there is no face size).")
@click.option("--tolerance", type=float, default=5.0, show_default=True,
              help="Converged range: within this of the reference [%].")
@click.option("-o", "--output", "out", type=click.Path(dir_okay=False), help="YAML output.")
def mesh_study(table, quantity, face_size, cells, dimensions, formal_order, high_order,
               selected, tolerance, out):
    """Relative changes, observed order, Richardson extrapolation and GCI (Celik et al. 2008)."""
    from auvmodel.pipeline.cfd.mesh_study import mesh_study as run
    _emit(run(table, quantity=quantity, face_size=face_size, cells=cells,
              dimensions=dimensions, formal_order=formal_order, high_order=high_order,
              selected=selected, tolerance_percent=tolerance).as_block(), out)


@cfd.command("validate")
@click.argument("table", type=click.Path(dir_okay=False))
@click.option("--experiment", help="The experimental column.")
@click.option("--numerical", help="The numerical (CFD) column.")
@click.option("--printed", help="A column of errors printed by a report, to check [%].")
@click.option("--tolerance", type=float, default=5.0, show_default=True,
              help="Pass when every error is within this [%].")
@click.option("--format", "format_", metavar="NAME", help="Input format.")
@click.option("-o", "--output", "out", type=click.Path(dir_okay=False), help="YAML output.")
def validate(table, experiment, numerical, printed, tolerance, format_, out):
    """Numerical against experimental values per speed: errors, mean, maximum, pass/fail."""
    from auvmodel.pipeline.cfd.validate import validate as run
    result = run(table, experiment=experiment, numerical=numerical, printed=printed,
                 tolerance_percent=tolerance, format=format_)
    _emit(result.as_block(), out)
    if result.as_block().get("result") == "fail":
        raise SystemExit(EXIT_GATE_FAILED)


@cfd.command("sweep")
@click.argument("table", type=click.Path(dir_okay=False))
@click.option("--parameter", default="0", show_default=True,
              help="The design-parameter column (name or 0-based index).")
@click.option("--quantity", "quantities", multiple=True, help="Columns to analyse (default all).")
@click.option("--order", default="cv", show_default=True,
              help="Polynomial order, 'cv' to choose it by leave-one-out cross-validation, or "
                   "'none' for no fit (a baseline/final change only).")
@click.option("--goal", type=click.Choice(["minimum", "maximum"]), default="minimum",
              show_default=True)
@click.option("--tie-tolerance", type=float, default=0.0, show_default=True,
              help="Raw points within this of the best are reported as a tie.")
@click.option("--change", is_flag=True,
              help="The change between a baseline and a final design [%] instead of a fit.")
@click.option("--baseline", type=float, help="The baseline design's parameter value.")
@click.option("--final", type=float, help="The final design's parameter value.")
@click.option("-o", "--output", "out", type=click.Path(dir_okay=False), help="YAML output.")
def sweep(table, parameter, quantities, order, goal, tie_tolerance, change, baseline, final,
          out):
    """A quantity against a design parameter: polynomial fit, optimum and bracket, raw best."""
    from auvmodel.pipeline.cfd.design_sweep import design_sweep
    param = int(parameter) if parameter.isdigit() else parameter
    if order not in ("cv", "none") and not order.isdigit():
        raise click.BadParameter("an integer, 'cv' or 'none'", param_hint="--order")
    chosen = {"cv": "cv", "none": None}.get(order, None if order == "none" else order)
    result = design_sweep(table, parameter=param, quantities=list(quantities) or None,
                          order=int(chosen) if isinstance(chosen, str) and chosen.isdigit()
                          else chosen, goal=goal,
                          tie_tolerance=tie_tolerance, change=change, baseline=baseline,
                          final=final)
    _emit(result.as_block(), out)


@cfd.command("pmm")
@plausibility_options(negative=True)
@click.argument("histories", nargs=-1, required=True, type=click.Path(dir_okay=False))
@click.option("--motion", required=True,
              type=click.Choice(["surge", "sway", "heave", "roll", "pitch", "yaw"]),
              help="The forced DOF.")
@click.option("--amplitude", type=float, multiple=True,
              help="Motion amplitude [m | rad], one for all runs or one per run (else detected).")
@click.option("--frequency", type=float, multiple=True,
              help="Motion frequency, one for all runs or one per run (else detected).")
@click.option("--frequency-unit", type=click.Choice(["Hz", "rad/s"]),
              help="Unit of --frequency (required with it: seed 001 uses Hz).")
@click.option("--trim", type=float, help="Start-up transient to drop [s] (default 1 period).")
@click.option("--body-mass", type=float, default=0.0, show_default=True,
              help="Subtract the body's own mass (or inertia) when the force includes it.")
@click.option("--restoring", type=float, default=0.0, show_default=True,
              help="Hydrostatic restoring stiffness C to remove (pitch, roll) [N m/rad].")
@click.option("--rho", type=float, help="Fluid density [kg/m^3] for prime coefficients.")
@click.option("--length", type=float, help="Reference length L [m] for prime coefficients.")
@click.option("--speed", type=float, help="Forward speed U [m/s] (prime undefined at 0).")
@click.option("--nondim", type=click.Choice(["prime", "bis", "none"]), default="prime",
              show_default=True)
@click.option("--into", "into", type=click.Path(dir_okay=False),
              help="Also write the diagonal terms into this spec as damping and added-mass "
                   "sources (owner `cfd pmm`), merged like any other source.")
@click.option("--force-column", "force_columns", multiple=True, metavar="DOF=COLUMN",
              help="The force or moment column of a DOF (name or part of it), when its name "
                   "does not say (default: every force column named for a DOF). Repeatable.")
@click.option("--motion-column", metavar="COLUMN",
              help="The motion column (default: x, y, z, phi, theta or psi of --motion).")
@click.option("-o", "--output", "out", type=click.Path(dir_okay=False), help="YAML output.")
def pmm(histories, motion, amplitude, frequency, frequency_unit, trim, body_mass, restoring,
        rho, length, speed, nondim, into, force_columns, motion_column, out):
    """Added mass and damping from forced harmonic motion: F = F0 + Fs sin wt + Fc cos wt."""
    from auvmodel.pipeline.cfd.pmm import pmm_analysis

    def one_or_many(values):
        return None if not values else (values[0] if len(values) == 1 else list(values))
    forces = None
    if force_columns:
        forces = {}
        for item in force_columns:
            dof, sep, column = item.partition("=")
            if not sep or not column or dof not in DOFS:
                raise click.BadParameter(f"{item!r}: expected DOF=COLUMN with DOF one of "
                                         f"{', '.join(DOFS)}", param_hint="--force-column")
            forces[dof] = column
    result = pmm_analysis(list(histories), motion=motion, amplitude=one_or_many(amplitude),
                          frequency=one_or_many(frequency), frequency_unit=frequency_unit,
                          trim=trim, body_mass=body_mass, restoring_stiffness=restoring,
                          rho=rho, length=length, speed=speed, nondim=nondim,
                          forces=forces, motion_column=motion_column)
    if into:
        from auvmodel.pipeline.core import spec as specs
        from auvmodel.pipeline.stages.cfd_pmm import put_pmm_sources
        from .common import command_line
        spec, written = put_pmm_sources(specs.read_spec_for_update(into), result.as_block(),
                                        command_line(), rho)
        write_output(specs.dump(spec), into)
    _emit(result.as_block(), out)


@cfd.command("steady")
@plausibility_options()           # coupling terms only: either sign is physical
@click.argument("table", type=click.Path(dir_okay=False))
@click.option("--force", required=True, help="The force or moment column.")
@click.option("--term", "terms", multiple=True, required=True,
              help="A term of the fit, e.g. 'w|w|', 'uv', 'w', '1'. Repeatable.")
@click.option("--rho", type=float, help="Fluid density [kg/m^3] for prime coefficients.")
@click.option("--length", type=float, help="Reference length L [m].")
@click.option("--speed", type=float, help="Reference speed U [m/s].")
@click.option("--into", "into", type=click.Path(dir_okay=False),
              help="Also write the coupling terms (a velocity of another DOF, or its x|x| "
                   "form) into this spec's damping_matrix (owner `cfd steady`).")
@click.option("--source", default="cfd-steady", show_default=True,
              help="Name of the coupling source written with --into.")
@click.option("-o", "--output", "out", type=click.Path(dir_okay=False), help="YAML output.")
def steady(table, force, terms, rho, length, speed, into, source, out):
    """Hydrodynamic derivatives from steady straight-line and drift runs (least squares)."""
    from auvmodel.pipeline.cfd.steady import steady_coefficients
    block = steady_coefficients(table, force=force, terms=list(terms), rho=rho, length=length,
                                speed=speed).as_block()
    if into:
        from auvmodel.pipeline.core import spec as specs
        from auvmodel.pipeline.stages.damping_matrix import put_steady_coupling
        from .common import command_line
        spec = put_steady_coupling(specs.read_spec_for_update(into), block, source,
                                   command_line())
        write_output(specs.dump(spec), into)
    _emit(block, out)


@cfd.command("setup")
@click.option("--length", type=float, required=True, help="Characteristic length L [m].")
@click.option("--speed", "speeds", type=float, multiple=True, required=True,
              help="Speed U [m/s]. Repeatable.")
@click.option("--fluid", type=click.Choice(["seawater", "freshwater"]), default="seawater",
              show_default=True)
@click.option("--temperature", type=float, default=15.0, show_default=True,
              help="Water temperature [°C] (ITTC tables, 0-30 °C).")
@click.option("--y-plus", type=float, default=1.0, show_default=True,
              help="Target y+ of the first cell.")
@click.option("--correlation", type=click.Choice(["schlichting", "ittc57"]),
              default="schlichting", show_default=True, help="Flat-plate skin friction.")
@click.option("-o", "--output", "out", type=click.Path(dir_okay=False), help="YAML output.")
def setup(length, speeds, fluid, temperature, y_plus, correlation, out):
    """Reynolds number, regime, fluid domain and first-cell height before a CFD run."""
    from auvmodel.pipeline.cfd.setup import cfd_setup
    _emit(cfd_setup(length, list(speeds), fluid=fluid, temperature=temperature, y_plus=y_plus,
                    correlation=correlation).as_block(), out)
