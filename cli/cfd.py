"""``auvmodel cfd``: CFD study tools (mesh independence, validation, PMM, design sweeps)."""
from __future__ import annotations

import click

from .common import guarded, write_output


@click.group("cfd")
def cfd():
    """CFD study tools: mesh independence, validation, forced oscillation, design sweeps."""


def _emit(block: dict, out: str | None) -> None:
    from auvmodel.pipeline import spec as specs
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
@guarded
def mesh_study(table, quantity, face_size, cells, dimensions, formal_order, high_order,
               selected, tolerance, out):
    """Relative changes, observed order, Richardson extrapolation and GCI (Celik et al. 2008)."""
    from auvmodel.pipeline.cfd_mesh import mesh_study as run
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
@guarded
def validate(table, experiment, numerical, printed, tolerance, format_, out):
    """Numerical against experimental values per speed: errors, mean, maximum, pass/fail."""
    from auvmodel.pipeline.cfd_validate import validate as run
    result = run(table, experiment=experiment, numerical=numerical, printed=printed,
                 tolerance_percent=tolerance, format=format_)
    _emit(result.as_block(), out)
    if result.as_block().get("result") == "fail":
        raise SystemExit(3)
