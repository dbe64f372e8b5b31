"""``auvmodel validate``: how well a spec predicts free-running logs (exit 3: gate)."""
from __future__ import annotations

import sys

import click

from .common import EXIT_GATE_FAILED, write_output


@click.command("validate")
@click.argument("spec", type=click.Path(dir_okay=False))
@click.argument("logs", nargs=-1, required=True, type=click.Path(dir_okay=False))
@click.option("--min-fit", type=float, metavar="PCT",
              help="Gate: every excited DOF must fit at least PCT % (else exit 3).")
@click.option("--horizon", type=float, default=60.0, show_default=True,
              help="Prediction windows [s], each from the logged state; 0: whole segments.")
@click.option("--rate", type=float, help="Grid rate [Hz] (default: fastest velocity channel).")
@click.option("--start", type=float, help="Use the logs from this time [s, from their start].")
@click.option("--stop", type=float, help="Use the logs up to this time [s].")
@click.option("--format", "fmt", help="Format of the logs (see `auvmodel formats`).")
@click.option("--per-source", is_flag=True,
              help="Also validate each damping source of the spec alone.")
@click.option("-o", "--output", "out", type=click.Path(dir_okay=False),
              help="Write the validation report (YAML) here; default stdout.")
def validate(spec, logs, min_fit, horizon, rate, start, stop, fmt, per_source, out):
    """Replay the logged tau through SPEC's model; fit % and NRMSE per DOF (MATLAB compare)."""
    from auvmodel.pipeline.core import spec as specs
    from auvmodel.pipeline.stages.validate import ValidateOptions, validate as run, \
        validation_text

    opts = ValidateOptions(horizon=horizon, rate=rate, start=start, stop=stop, format=fmt,
                           min_fit=min_fit, per_source=per_source)
    report = run(specs.load(spec), list(logs), opts)
    write_output(specs.dump_plain(report), out)
    click.echo(validation_text(report), err=True, nl=False)
    if report.get("gate") and not report["gate"]["passed"]:
        sys.exit(EXIT_GATE_FAILED)
