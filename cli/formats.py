"""``auvmodel formats``."""
from __future__ import annotations

import click


@click.command("formats")
def formats():
    """List the input formats, their suffixes and what they hold."""
    from auvmodel.parsers.registry import formats as known
    for name, fmt in sorted(known().items()):
        click.echo(f"{name:18s} {' '.join(fmt.suffixes) or '-':12s} {fmt.description}")
