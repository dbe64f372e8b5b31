"""``auvmodel build``."""
from __future__ import annotations

import sys

import click

from .common import EXIT_GATE_FAILED, command_line


@click.command("build")
@click.argument("manifest", type=click.Path(dir_okay=False), required=False)
@click.option("--outdir", default="build-out", show_default=True,
              type=click.Path(file_okay=False), help="Where the spec, exports and report go.")
@click.option("--schema", "show_schema", is_flag=True,
              help="Print the manifest's keys (section, type, default, unit) and exit.")
@click.option("--force-exports", is_flag=True,
              help="Write the exports even when a quality gate fails (the report says so).")
@click.option("-q", "--quiet", is_flag=True, help="No progress lines on stderr.")
def build(manifest, outdir, show_schema, force_exports, quiet):
    """Every stage from a vehicle manifest: spec, plots, exports and a report.

    Exit 3 when a quality gate of the manifest fails; the exports are then not written
    (unless --force-exports).  OUTDIR is replaced as one set, wholly old or wholly new even
    if the build is killed; files in it that build did not write are carried over.  `--schema` prints every key a manifest may hold; any other
    key is refused with its line.
    """
    if show_schema:
        from auvmodel.pipeline.build.manifest_schema import describe
        click.echo(describe(), nl=False)
        return
    if manifest is None:
        raise click.UsageError("give a MANIFEST (or --schema for the keys it may hold)")
    from auvmodel.cli.progress import reporter
    from auvmodel.pipeline.build.build import build as run
    result = run(manifest, outdir, command_line(), force_exports, progress=reporter(quiet))
    for path in (result.spec_path, result.report_path, *result.files):
        click.echo(f"wrote {path}", err=True)
    for g in result.gates:
        click.echo(f"gate {g.get('status') or ('pass' if g['passed'] else 'FAIL')}: "
                   f"{g['name']}: {g['detail']}", err=True)
    for note in result.warnings:                # the sources' disagreement, among others
        if note.startswith("damping ") and "disagree" in note:
            click.echo(f"warning: {note}", err=True)
    if not result.gates_passed:
        sys.exit(EXIT_GATE_FAILED)
