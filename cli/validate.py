"""``auvmodel validate``: how well a spec predicts free-running logs (exit 3: gate)."""
from __future__ import annotations

import sys

import click

from .common import EXIT_GATE_FAILED
from .log_options import command_options, log_options
from .plausibility import plausibility_options


@click.command("validate")
@plausibility_options()       # a spec's fluid.rho outside water
@click.argument("spec", type=click.Path(dir_okay=False))
@click.argument("logs", nargs=-1, required=True, type=click.Path())
@click.option("--min-fit", type=float, metavar="PCT",
              help="Gate: every excited DOF must fit at least PCT % (else exit 3).")
@click.option("--horizon", type=float, default=60.0, show_default=True,
              help="Prediction windows [s], each from the logged state; 0: whole segments.")
@click.option("--rate", type=float, help="Grid rate [Hz] (default: fastest velocity channel).")
@click.option("--start", type=float, help="Use the logs from this time [s, from their start].")
@click.option("--stop", type=float, help="Use the logs up to this time [s].")
@click.option("--format", "fmt", help="Format of the logs (see `auvmodel formats`).")
@click.option("--topic", "topics", multiple=True, metavar="ROLE=NAME",
              help="Bag topic or telemetry message of a role (repeatable), e.g. "
                   "odometry=/rov/odom, velocity=ODOMETRY.")
@log_options(allow_auto_offset=False)
@click.option("--per-source", is_flag=True,
              help="Also validate each damping source of the spec alone.")
@click.option("--plot", type=click.Path(),
              help="Overlay plots, logged vs predicted per DOF: FILE.png (one log) or a "
                   "folder (LOG-STEM.png per log); needs matplotlib.")
@click.option("-o", "--output", "out", type=click.Path(dir_okay=False, allow_dash=True),
              help="Write the validation report as YAML here ('-': stdout); without -o the "
                   "text report is printed.")
def validate(spec, logs, min_fit, horizon, rate, start, stop, fmt, topics, segments,
             time_offset, command_map, pwm, per_source, plot, out):
    """Replay the logged tau through SPEC's model; fit % and NRMSE per DOF (MATLAB compare)."""
    from auvmodel.pipeline.core import spec as specs
    from auvmodel.pipeline.stages.validate import ValidateOptions, validate as run, \
        validation_text

    opts = ValidateOptions(horizon=horizon, rate=rate, start=start, stop=stop, format=fmt,
                           min_fit=min_fit, per_source=per_source,
                           topics=tuple(topics) or None, time_offset=time_offset,
                           segments=segments, commands=command_options(command_map, pwm),
                           plot=plot)
    report = run(specs.load(spec), list(logs), opts)
    from .output import emit          # the report on stdout; the YAML with -o FILE or -o -
    emit(specs.dump_plain(report), validation_text(report), out)
    if report.get("gate") and not report["gate"]["passed"]:
        sys.exit(EXIT_GATE_FAILED)
