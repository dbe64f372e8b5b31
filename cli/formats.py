"""``auvmodel formats``: the table formats of the registry, the hull meshes ``added-mass
--mesh`` solves on, and the primitive-shapes file of ``added-mass --primitives``."""
from __future__ import annotations

import importlib.util

import click

# mesh formats: (name, suffixes, what, who reads it)
MESHES = (
    ("wamit-gdf", ".gdf", "WAMIT low-order panels (units from ULEN/GRAV, ISX/ISY symmetry "
                          "used)", "auvmodel"),
    ("stl", ".stl", "STL, ASCII or binary (no unit: --mesh-units required)", "meshio"),
    ("nemoh-dat", ".dat", "Nemoh mesh file (--mesh-units required)", "capytaine"),
)
SHAPES = (("primitives", ".yaml .yml", "auvmodel primitive shapes (auvmodel_primitives: 1): "
                                       "spheres, prolate spheroids, cylinders, placed about "
                                       "the reference point; rho"),)


def _row(name: str, suffixes: str, text: str) -> str:
    return f"{name:19s} {suffixes or '-':12s} {text}"


def _meshio_suffixes() -> list[str]:
    """What else meshio reads (capytaine hands it any suffix it does not know itself)."""
    if importlib.util.find_spec("meshio") is None:
        return []
    import meshio
    known = {s for _, suffixes, _, _ in MESHES for s in suffixes.split()}
    return sorted(s for s in meshio.extension_to_filetypes if s not in known)


@click.command("formats")
def formats():
    """List the input formats, their suffixes and what they hold.

    Three groups: the tables and files the commands read (format names for --format), the
    hull meshes of added-mass --mesh (extra bem), and the shapes file of --primitives.
    """
    from auvmodel.parsers.registry import formats as known
    click.echo("Tables and files (--format NAME):")
    for name, fmt in sorted(known().items()):
        click.echo("  " + _row(name, " ".join(fmt.suffixes), fmt.description))
    bem = importlib.util.find_spec("capytaine") is not None
    click.echo("\nHull meshes (added-mass --mesh; the solver needs the bem extra"
               + ("" if bem else ", not installed here") + "):")
    for name, suffixes, text, reader in MESHES:
        click.echo("  " + _row(name, suffixes, f"{text} [{reader}]"))
    others = _meshio_suffixes()
    click.echo("  " + _row("meshio", "", "any other format meshio reads, --mesh-units "
                                       "required: " + (" ".join(others) if others else
                                                       "(meshio is not installed here)")))
    click.echo("\nShapes (added-mass --primitives):")
    for name, suffixes, text in SHAPES:
        click.echo("  " + _row(name, suffixes, text))
