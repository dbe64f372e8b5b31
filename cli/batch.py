"""``auvmodel batch`` and ``auvmodel diff``."""
from __future__ import annotations

import sys
from pathlib import Path

import click

from .common import EXIT_DRIFT, write_output


@click.command("batch")
@click.argument("inputs", nargs=-1, required=True, type=click.Path(exists=True))
@click.option("--jobs", "jobs_n", type=int, default=1, show_default=True,
              help="Worker processes.")
@click.option("--outdir", default="batch-out", show_default=True,
              type=click.Path(file_okay=False), help="One sub-folder per manifest.")
@click.option("--scheduler", metavar="ADDRESS",
              help="Submit the jobs to this dask.distributed scheduler (extra dist).")
@click.option("--json", "json_path", type=click.Path(dir_okay=False), help="JSON summary.")
@click.option("--junit", type=click.Path(dir_okay=False), help="JUnit XML for CI servers.")
def batch(inputs, jobs_n, outdir, scheduler, json_path, junit):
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

    def progress(done, total, result):
        click.echo(f"[{done}/{total}] {result.name}: {result.status}", err=True)
    result = run_batch(jobs, jobs_n, progress, scheduler=scheduler)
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
@click.argument("a", type=click.Path(exists=True, dir_okay=False))
@click.argument("b", type=click.Path(exists=True, dir_okay=False))
@click.option("--rtol", type=float, default=1e-9, show_default=True)
@click.option("--atol", type=float, default=0.0, show_default=True)
def diff(a, b, rtol, atol):
    """Compare two specs number by number, ignoring provenance; exit 4 on drift."""
    from auvmodel.pipeline.core import spec as specs
    from auvmodel.pipeline.core.diff import diff_specs
    result = diff_specs(specs.load(a), specs.load(b), rtol, atol)
    click.echo(specs.dump_plain(result.as_block()), nl=False)
    if result.drift:
        sys.exit(EXIT_DRIFT)
