"""The layer rule, held by reading every import of the source tree.

THE RULE (stated here once; ``pipeline/__init__.py`` draws it):

* ``cli → pipeline → parsers``, never backwards: ``parsers`` imports no ``pipeline`` and no
  ``cli``; ``pipeline`` imports no ``cli``; nothing outside ``cli`` imports ``cli``.
* Inside ``pipeline`` the capability packages are stacked in layers (``LAYERS`` below, lowest
  first).  A module imports from its own package or from a lower layer; never sideways
  (another package of the same layer) and never up.  Modules directly in ``pipeline/`` (the
  Python API) sit above every layer.

Every import counts: module level, inside functions, ``from auvmodel.pipeline import x``,
relative imports, and module paths written as strings (lazy imports by name).
"""
from __future__ import annotations

import ast
import re
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
FOLDERS = {"cli": "cli", "pipeline": "pipeline", "parsers": "parsers"}

LAYERS: tuple[tuple[str, ...], ...] = (
    ("core",),
    ("vehicle",),
    ("damping", "added_mass"),
    ("experiments", "cfd"),
    ("control", "simulation", "exports"),
    ("stages",),
    ("build",),
)
LAYER_OF = {pkg: i for i, names in enumerate(LAYERS) for pkg in names}
TOP = len(LAYERS)                        # pipeline/*.py: the API, above every layer
MODULE_STRING = re.compile(r"^auvmodel\.(cli|pipeline|parsers)(\.[a-z_0-9]+)*$")


def module_name(path: Path, root: Path = ROOT) -> str:
    rel = path.relative_to(root).with_suffix("")
    parts = list(rel.parts)
    if parts[-1] == "__init__":
        parts = parts[:-1]
    return ".".join(["auvmodel", *parts])


def imports_of(path: Path, root: Path = ROOT) -> list[tuple[int, str]]:
    """(line, absolute module or name path) for every import and module-path string."""
    tree = ast.parse(path.read_text(encoding="utf-8"), str(path))
    me = module_name(path, root)
    package = me if path.name == "__init__.py" else me.rpartition(".")[0]
    found = []
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            found += [(node.lineno, a.name) for a in node.names]
        elif isinstance(node, ast.ImportFrom):
            if node.level:
                base = package.split(".")
                base = base[: len(base) - (node.level - 1)]
                mod = ".".join(base + ([node.module] if node.module else []))
            else:
                mod = node.module or ""
            # `from auvmodel.pipeline import damping` names a subpackage: count each name
            found += [(node.lineno, f"{mod}.{a.name}") for a in node.names]
        elif isinstance(node, ast.Constant) and isinstance(node.value, str):
            text = node.value.split(":")[0]
            if MODULE_STRING.match(text):
                found.append((node.lineno, text))
    return [(line, name) for line, name in found if name.startswith("auvmodel.")]


def pipeline_layer(name: str) -> tuple[int, str] | None:
    """(layer, package) of a dotted name inside auvmodel.pipeline, None for the API level."""
    parts = name.split(".")
    if len(parts) < 3 or parts[2] not in LAYER_OF:
        return None
    return LAYER_OF[parts[2]], parts[2]


def violations(path: Path, root: Path = ROOT) -> list[str]:
    me = module_name(path, root)
    top = me.split(".")[1]
    bad = []
    for line, target in imports_of(path, root):
        where = f"{path.relative_to(root)}:{line}: {me} imports {target}"
        other = target.split(".")[1]
        if other == "cli" and top != "cli":
            bad.append(f"{where} (nothing outside cli imports cli)")
        elif top == "parsers" and other == "pipeline":
            bad.append(f"{where} (parsers never import pipeline)")
        elif top == "pipeline" and other == "pipeline":
            mine, theirs = pipeline_layer(me), pipeline_layer(target)
            my_level = TOP if mine is None else mine[0]
            if theirs is None:
                if target not in ("auvmodel.pipeline",) and my_level != TOP:
                    bad.append(f"{where} (the API level sits above every layer)")
                continue
            if mine is not None and theirs[1] == mine[1]:
                continue                                   # its own package
            if theirs[0] >= my_level:
                kind = "sideways" if theirs[0] == my_level else "up"
                bad.append(f"{where} ({kind}: {theirs[1]} is layer {theirs[0]}, "
                           f"{mine[1] if mine else 'API'} is layer {my_level})")
    return bad


def source_files() -> list[Path]:
    return sorted(p for folder in FOLDERS.values() for p in (ROOT / folder).rglob("*.py"))


def test_every_package_has_a_layer():
    packages = {p.name for p in (ROOT / "pipeline").iterdir()
                if p.is_dir() and (p / "__init__.py").exists()}
    assert packages == set(LAYER_OF), "a pipeline package without a layer (or a stale layer)"


def test_no_import_breaks_the_layer_order():
    bad = [v for path in source_files() for v in violations(path)]
    assert not bad, "layer rule broken:\n" + "\n".join(bad)


@pytest.mark.parametrize("source, expected", [
    ("from auvmodel.pipeline.build import manifest\n", "up"),
    ("def f():\n    from auvmodel.pipeline.exports import common\n", "sideways"),
    ("from ..stages import fit_damping\n", "up"),
    ("import auvmodel.cli.main\n", "cli"),
    ("X = 'auvmodel.pipeline.build.batch:run'\n", "up"),
])
def test_the_checker_sees_each_form_of_import(tmp_path, source, expected):
    # a module planted in the simulation layer; the checker must flag each forbidden form
    target = tmp_path / "pipeline" / "simulation" / "probe.py"
    target.parent.mkdir(parents=True)
    target.write_text(source)
    found = violations(target, tmp_path)
    assert found and expected in found[0]


def test_parsers_never_import_pipeline_is_checked(tmp_path):
    target = tmp_path / "parsers" / "probe.py"
    target.parent.mkdir(parents=True)
    target.write_text("from auvmodel.pipeline.core import spec\n")
    assert "parsers never import pipeline" in violations(target, tmp_path)[0]
