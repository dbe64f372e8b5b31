"""``auvmodel uncertainty``."""
from __future__ import annotations

import click

from .common import DOFS, parse_pairs
from .output import emit
from .plausibility import plausibility_options


@click.command("uncertainty")
@plausibility_options()       # a spec's fluid.rho outside water
@click.argument("spec_path", metavar="SPEC", type=click.Path(exists=True, dir_okay=False))
@click.option("--samples", type=click.IntRange(min=2), default=1000, show_default=True,
              help="Sampled vehicles (corners and the nominal come on top).")
@click.option("--design", type=click.Choice(["lhs", "sobol"]), default="lhs",
              show_default=True, help="Latin hypercube or scrambled Sobol sequence.")
@click.option("--seed", type=int, default=0, show_default=True, help="Seed of the design.")
@click.option("--no-corners", is_flag=True, help="Leave out linearize's corners.")
@click.option("--step", "steps", multiple=True, metavar="DOF=TAU",
              help="A thrust step [N | N m], one run per DOF (default: every DOF with "
                   "damping, to half its fitted speed range). Repeatable.")
@click.option("--duration", type=float, default=10.0, show_default=True, help="[s]")
@click.option("--dt", type=float, default=0.01, show_default=True, help="RK4 step [s].")
@click.option("--pid", multiple=True, metavar="DOF=KP,KI,KD[,TF]",
              help="A PID loop on the DOF's position or angle: margins and stable fraction. "
                   "Repeatable.")
@click.option("--nu0", nargs=6, type=float, metavar="U V W P Q R",
              help="Operating point of the linear plants (default rest).")
@click.option("--sensitivity", "sensitivity", type=click.IntRange(min=0), default=0,
              metavar="N", help="Sobol indices from N base samples (N(D+2) runs); 0: none.")
@click.option("--measure-next", type=click.IntRange(min=0), default=5, show_default=True,
              help="Parameters re-run with a halved interval (with --sensitivity).")
@click.option("--added-mass", type=click.Choice(["all", "diagonal", "none"]), default="all",
              show_default=True, help="Which added-mass entries are sampled.")
@click.option("--no-compensator", is_flag=True,
              help="Simulate without the spec's compensator.")
@click.option("--scheduler", metavar="ADDRESS",
              help="Run the sample chunks on this dask.distributed scheduler (extra dist).")
@click.option("--format", "fmt", type=click.Choice(["yaml", "json"]), default="yaml",
              show_default=True)
@click.option("-o", "--output", "out", type=click.Path(dir_okay=False, allow_dash=True),
              help="Write the study (YAML or JSON) here ('-': stdout); without -o the text "
                   "report is printed.")
@click.option("--plots", metavar="PREFIX",
              help="Write PREFIX_responses.png, PREFIX_bode.png and PREFIX_tornado.png.")
@click.option("-q", "--quiet", is_flag=True, help="No progress lines on stderr.")
def uncertainty(spec_path, samples, design, seed, no_corners, steps, duration, dt, pid, nu0,
                sensitivity, measure_next, added_mass, no_compensator, scheduler, fmt, out,
                plots, quiet):
    """Sample every interval of SPEC: response envelopes, Bode bands, loop margins and
    the sensitivity of each output to each interval."""
    from auvmodel.pipeline.core import spec as specs
    from auvmodel.pipeline.stages.uncertainty import (UncertaintyOptions, run, text_report,
                                                      write_plots)
    gains = {}
    for item in pid:
        dof, sep, value = item.partition("=")
        if not sep or dof not in DOFS:
            raise click.BadParameter(f"{item!r}: expected DOF=KP,KI,KD[,TF]", param_hint="--pid")
        gains[dof] = value
    opts = UncertaintyOptions(samples, design, seed, not no_corners, duration, dt,
                              parse_pairs(steps, "--step", "DOF=TAU", DOFS), gains,
                              tuple(nu0) if nu0 else (0.0,) * 6, sensitivity, measure_next,
                              added_mass, not no_compensator, scheduler)
    from dataclasses import replace
    from auvmodel.cli.progress import reporter
    doc, res = run(specs.load(spec_path), replace(opts, progress=reporter(quiet)))
    if plots:
        for f in write_plots(res, plots):
            click.echo(f"wrote {f}", err=True)
    if fmt == "json":
        import json
        text = json.dumps(specs.plain(doc), indent=1, allow_nan=True) + "\n"
    else:
        text = specs.dump_plain(doc)
    emit(text, text_report(doc), out)
