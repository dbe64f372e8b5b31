"""``auvmodel compensate``."""
from __future__ import annotations

import click

from .common import DOF_CHOICE, command_line
from .aliases import renamed
from .output import SPEC_OUTPUT_HELP, emit, wants_file
from .plausibility import plausibility_options


@click.command("compensate", cls=renamed({"--model": "--source", "--limit": "--torque-limit"}))
@plausibility_options()       # a spec's fluid.rho outside water
@click.argument("spec_path", metavar="[SPEC]", required=False,
                type=click.Path(exists=True, dir_okay=False))
@click.option("--dof", type=DOF_CHOICE, required=True, help="The DOF to compensate.")
@click.option("--target-linear", "d_la", type=float, metavar="D_LA",
              help="Artificial linear damping the controller sees [N s/m | N m s/rad].")
@click.option("--target-margin", type=float, metavar="PCT",
              help="Choose D_LA for this margin max|delta|/D_LA [%].")
@click.option("--range", "speed_range", nargs=2, type=float, required=True,
              metavar="LOW HIGH", help="Operating range of the DOF's velocity [m/s | rad/s].")
@click.option("--nominal-coeffs", nargs=2, type=float, metavar="LIN QUAD",
              help="Nominal damping (else the spec's merged nominal).")
@click.option("--source", "model_name", metavar="NAME",
              help="The spec's damping source whose fit the controller cancels with.")
@click.option("--model-coeffs", nargs=2, type=float, metavar="LIN QUAD",
              help="The cancelling model's coefficients, linear then quadratic.")
@click.option("--torque-limit", "tau_max", type=float, metavar="TAU",
              help="Thruster limit of the DOF [N | N m]: checked, largest D_LA reported.")
@click.option("--x0", type=float, default=0.0, show_default=True,
              help="Operating point of the linearisation shown side by side.")
@click.option("--no-intervals", is_flag=True,
              help="Ignore the intervals of the spec's merged nominal.")
@click.option("--warn-limits", is_flag=True, help="Warn instead of refusing beyond a limit.")
@click.option("-o", "--output", "out", type=click.Path(dir_okay=False, allow_dash=True),
              help=SPEC_OUTPUT_HELP)
def compensate(spec_path, dof, d_la, target_margin, speed_range, nominal_coeffs, model_name,
               model_coeffs, tau_max, x0, no_intervals, warn_limits, out):
    """Cancel a DOF's nonlinear damping and report the linear plant's uncertainty margin.

    tau_com = (D_LA - D_LD - D_ND|x|) x is subtracted from the controller's command; the
    plant then has the linear damping D_LA + delta(x), delta = (D_N - D_ND)|x| + (D_L - D_LD).
    """
    from auvmodel.pipeline.core import spec as specs
    from auvmodel.pipeline.stages.compensate import compensate as run
    from auvmodel.pipeline.damping.report import compensator_report

    spec = specs.load(spec_path) if spec_path else None
    if spec is None and wants_file(out):
        spec = specs.read_spec_for_update(out)
    spec, result = run(spec, dof, speed_range, d_la, target_margin, nominal_coeffs, model_name,
                       model_coeffs, tau_max, x0, not warn_limits, command_line(),
                       not no_intervals)
    if result.limits and result.limits.violations:
        import warnings
        for v in result.limits.violations:
            warnings.warn(f"{dof}: {v}")
    emit(specs.dump(spec), compensator_report(result), out)
