"""``auvmodel batch`` and ``auvmodel diff``."""
from __future__ import annotations

import sys
from pathlib import Path

import click

from .common import EXIT_DRIFT, write_output
from .plausibility import plausibility_options


@click.command("batch")
@click.argument("inputs", nargs=-1, required=True, type=click.Path(exists=True))
@click.option("--jobs", "jobs_n", type=click.IntRange(min=1), default=1, show_default=True,
              help="Worker processes.")
@click.option("--outdir", default="batch-out", show_default=True,
              type=click.Path(file_okay=False), help="One sub-folder per manifest.")
@click.option("--scheduler", metavar="ADDRESS",
              help="Submit the jobs to this dask.distributed scheduler (extra dist).")
@click.option("--json", "json_path", type=click.Path(dir_okay=False), help="JSON summary.")
@click.option("--junit", type=click.Path(dir_okay=False), help="JUnit XML for CI servers.")
@click.option("-q", "--quiet", is_flag=True, help="No progress lines on stderr.")
def batch(inputs, jobs_n, outdir, scheduler, json_path, junit, quiet):
    """Build many manifests (files, or folders searched for *.yaml manifests).

    Goes on past failing jobs and groups the failures; exit 1 when a job failed, 3 when a
    quality gate failed.
    """
    from auvmodel.pipeline.build.batch import Job, run_batch
    manifests = []
    for item in inputs:
        p = Path(item)
        manifests += sorted(x for x in p.rglob("*.yaml") if _is_manifest(x)) if p.is_dir() \
            else [p]
    jobs = [Job(f"{i:03d}-{m.stem}", "auvmodel.pipeline.build.build:build_job",
                {"manifest": str(m), "outdir": str(Path(outdir) / f"{i:03d}-{m.stem}")})
            for i, m in enumerate(manifests)]

    from auvmodel.cli.progress import reporter
    from auvmodel.pipeline.core.progress import Task
    tracker = Task(reporter(quiet), f"batch: {len(jobs)} jobs", total=len(jobs))

    def progress(done, total, result):
        tracker.advance(note=f"{result.name}: {result.status}")
    result = run_batch(jobs, jobs_n, progress, scheduler=scheduler)
    tracker.finish(f"{len(jobs)} jobs ended")
    click.echo(result.summary_table(), err=True)
    if json_path:
        write_output(result.as_json(), json_path)
    if junit:
        write_output(result.junit_xml(), junit)
    sys.exit(result.exit_code)


def _is_manifest(path: Path) -> bool:
    try:
        with open(path, encoding="utf-8") as fh:
            return any(line.startswith("auvmodel_manifest:") for line in fh.read(4096).splitlines())
    except (OSError, UnicodeDecodeError):
        return False


@click.command("diff")
@plausibility_options()       # a spec's fluid.rho outside water
@click.argument("a", type=click.Path(exists=True, dir_okay=False))
@click.argument("b", type=click.Path(exists=True, dir_okay=False))
@click.option("--rtol", type=float, default=1e-9, show_default=True)
@click.option("--atol", type=float, default=0.0, show_default=True)
@click.option("--json", "as_json", is_flag=True, help="The differences as JSON (for scripts).")
@click.option("--yaml", "as_yaml", is_flag=True, help="The differences as YAML (for scripts).")
def diff(a, b, rtol, atol, as_json, as_yaml):
    """Compare two specs number by number, ignoring provenance; exit 4 on drift.

    Prints one line per difference (DRIFT beyond the tolerance, ok within); --json or
    --yaml give the same as data."""
    from auvmodel.pipeline.core import spec as specs
    from auvmodel.pipeline.core.diff import diff_specs
    if as_json and as_yaml:
        raise click.UsageError("give --json or --yaml, not both")
    result = diff_specs(specs.load(a), specs.load(b), rtol, atol)
    if as_json:
        import json
        click.echo(json.dumps(result.as_dict(), indent=2, default=str))
    elif as_yaml:
        click.echo(specs.dump_plain(result.as_dict()), nl=False)
    else:
        click.echo(result.as_text(), nl=False)
    if result.drift:
        sys.exit(EXIT_DRIFT)
