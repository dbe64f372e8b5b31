"""Where a command's result goes — one rule for every command that writes a spec or a table:

* without ``-o``: the report the user reads goes to stdout; nothing is written;
* ``-o FILE``: the spec (or table) is written to FILE atomically; the report goes to stderr;
* ``-o -``: the spec (or table) goes to stdout, the report to stderr.

So stdout carries one thing, and it is what was asked for.
"""
from __future__ import annotations

import click

from .common import write_output

SPEC_OUTPUT_HELP = ("Write the spec to this file (created, or only this command's blocks "
                    "updated); '-' for stdout.  Without -o only the report is printed.")


def wants_file(out: str | None) -> bool:
    """``out`` names a file to update (not absent, not stdout)."""
    return bool(out) and out != "-"


def emit(data_text: str, report_text: str | None, out: str | None,
         quiet: bool = False) -> None:
    """Send the data and the report where the module's rule says."""
    if out is None:
        if not quiet and report_text:
            click.echo(report_text, nl=False)
        return
    if out == "-":
        click.echo(data_text, nl=False)
    else:
        write_output(data_text, out)
    if not quiet and report_text:
        click.echo(report_text, err=True, nl=False)
