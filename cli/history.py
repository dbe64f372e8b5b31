"""``auvmodel history``."""
from __future__ import annotations

import click

from .common import parse_units


@click.command("history")
@click.argument("file", type=click.Path(dir_okay=False))
@click.option("--column", help="The monitor column (default: every column).")
@click.option("--format", "format_", metavar="NAME", help="Input format.")
@click.option("--units", multiple=True, metavar="COL=UNIT|si", help="Units of columns.")
@click.option("--window", type=int, default=100, show_default=True, help="Window [samples].")
@click.option("--flat-tol", type=float, default=0.5, show_default=True, help="Range [%].")
@click.option("--drift-tol", type=float, default=0.1, show_default=True, help="Drift [%].")
@click.option("--abs-tol", type=float, help="Absolute tolerance for near-zero monitors.")
@click.option("--scale", type=float, help="Below this |mean| the absolute tolerance applies.")
@click.option("--periods", type=int, default=3, show_default=True,
              help="Whole periods averaged in an oscillating transient history.")
@click.option("--time-window", nargs=2, type=float, metavar="T0 T1",
              help="Mean over this time window [s] (transient histories).")
@click.option("--force-unconverged", is_flag=True, help="Report a value even if not converged.")
def history(file, column, format_, units, window, flat_tol, drift_tol, abs_tol, scale, periods,
            time_window, force_unconverged):
    """Converged value of a monitor history (YAML on stdout; exit 1 if not converged)."""
    import yaml

    from auvmodel.pipeline.damping.convergence import Criteria
    from auvmodel.pipeline.stages.history import history_values

    values = history_values(file, column, format_, parse_units(units),
                            Criteria(window, flat_tol / 100, drift_tol / 100, abs_tol, scale),
                            periods, force_unconverged, time_window)
    click.echo(yaml.safe_dump(values, sort_keys=False), nl=False)
