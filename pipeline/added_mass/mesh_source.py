"""``added-mass --mesh``: a hull mesh → the embedded BEM solver → an added-mass source.

Mesh formats: WAMIT low-order GDF (our reader: ULEN/GRAV units and the ISX/ISY symmetry
flags), and STL, Nemoh ``.dat`` and the other formats capytaine or meshio read.  Formats
without units (STL above all: CAD exports are often in mm, read as metres off by 10⁹ in
added mass) need ``mesh_units``.  The mesh's axes: ``x-forward`` (x forward, z up, WAMIT's
convention; the default), ``x-aft`` (z up), or ``fossen`` (z down).
"""
from __future__ import annotations

import warnings
from pathlib import Path

import numpy as np

from auvmodel.parsers.errors import AuvModelError, ParseError
from auvmodel.parsers.units import lookup

from auvmodel.pipeline.added_mass.sources import AddedMassOptions, AddedMassSource, _to_spec_frame, checks_block
from auvmodel.pipeline.core.provenance import display_path
from auvmodel.pipeline.added_mass.mesh_checks import SolverMesh
from auvmodel.pipeline.core.provenance import InputFile


def read_mesh(path: str, mesh_units: str | None) -> tuple[SolverMesh, tuple[str, ...], str]:
    """The mesh in metres, its declared symmetry planes, and the format read."""
    suffix = Path(path).suffix.lower()
    if suffix == ".gdf":
        from auvmodel.parsers.wamit import read_wamit_gdf
        unit = None if mesh_units is None else {"m": "m", "ft": "ft"}.get(mesh_units)
        if mesh_units is not None and unit is None:
            raise ParseError(f"--mesh-units {mesh_units} for a GDF: it states m or ft through "
                             "GRAV", path)
        g = read_wamit_gdf(path, length_unit=unit)
        n = g.n_panels
        mesh = SolverMesh(g.vertices.reshape(-1, 3), np.arange(4 * n).reshape(n, 4), path)
        planes = tuple(p for p, flag in (("yOz", g.isx), ("xOz", g.isy)) if flag)
        return mesh, planes, "wamit-gdf"
    if mesh_units is None:
        raise ParseError(f"a {suffix or 'mesh'} file carries no length unit", path,
                         hint="give --mesh-units m|mm|cm|in|ft (CAD exports are often in mm)")
    unit = lookup(mesh_units)
    if unit is None or unit.dimension != "length":
        raise ParseError(f"--mesh-units {mesh_units!r} is not a length unit", path)
    from auvmodel.pipeline.added_mass.bem.solver import _capytaine
    cpt = _capytaine()
    try:
        kw = {"file_format": "nemoh"} if suffix == ".dat" else {}
        # meshio tells ASCII from binary STL by computing the size a binary file of the
        # header's triangle count would have: on an ASCII file that count is text read as
        # an integer, the product overflows and numpy warns "overflow encountered in scalar
        # multiply" about a file that is read correctly.  Nothing to tell the user.
        with np.errstate(over="ignore"), warnings.catch_warnings():
            warnings.filterwarnings("ignore", "overflow encountered", RuntimeWarning)
            loaded = cpt.load_mesh(path, **kw)
    except Exception as exc:        # capytaine/meshio raise many types; the cause is kept
        raise ParseError(f"cannot read the mesh: {exc}", path,
                         hint="formats: GDF, Nemoh .dat, STL and what meshio reads") from None
    loaded = loaded.merged() if hasattr(loaded, "merged") else loaded
    return (SolverMesh(np.asarray(loaded.vertices) * unit.factor, np.asarray(loaded.faces),
                       path), (), f"mesh{suffix}")


def source_from_mesh(path: str, opts: AddedMassOptions, mesh_units: str | None,
                     mesh_axes: str = "x-forward", symmetry: str = "detect",
                     write_wamit: str | None = None, progress=None) -> AddedMassSource:
    """``progress`` (a :mod:`auvmodel.pipeline.core.progress` reporter) follows the solve,
    which can take minutes."""
    from auvmodel.pipeline.added_mass.bem.solver import solve
    if opts.rho is None:
        raise AuvModelError("the fluid density is needed to solve for added mass",
                            hint="give --rho (e.g. 1025 for sea water)")
    mesh, planes, fmt = read_mesh(path, mesh_units)
    label = f"solving {path}" + (f" (declared symmetry {'+'.join(planes)})" if planes else "")
    result = solve(mesh, opts.rho, (0.0, 0.0, 0.0),
                   "declared" if planes else symmetry, planes, progress=progress, label=label)
    a_mesh = result.added_mass
    if write_wamit:
        # ULEN 1 m unless given: the file's numbers are then plainly A / rho
        write_wamit_file(write_wamit, a_mesh, opts.rho, opts.length or 1.0, mesh_axes)
    if mesh_axes not in ("x-forward", "x-aft", "fossen"):
        raise AuvModelError(f"--mesh-axes {mesh_axes!r}: use x-forward, x-aft or fossen")
    a, conv = _to_spec_frame(a_mesh, mesh_axes, opts.origin_at)
    name = opts.source or "bem"
    block = {"kind": "bem", "format": fmt, "solver": "capytaine (direct, unbounded fluid, "
             "Rankine Green function)", "matrix": a.tolist(), "rho": opts.rho,
             "panels": result.panels, "symmetry": result.symmetry, "conventions": conv,
             "checks": checks_block(a, opts.pair_threshold),
             "inputs": [{"path": display_path(path), "sha256": InputFile.of(path, "").sha256,
                         "read_as": fmt}]}
    if write_wamit:
        block["wamit_file"] = {"path": display_path(write_wamit), "ulen": opts.length or 1.0,
                               "rho": opts.rho}
    return AddedMassSource(name, a, block, tuple(result.warnings))


def write_wamit_file(path: str, a_mesh: np.ndarray, rho: float, length: float, axes: str):
    """The solved matrix as a WAMIT ``.1`` (both limits, equal in an unbounded fluid), in
    WAMIT's z-up axes, nondimensionalised with ρ and the length scale (our own writer)."""
    from auvmodel.parsers.matrix import SI
    from auvmodel.parsers.wamit_records import Block, HydroCoefficients
    from auvmodel.parsers.wamit import format_wamit_1
    from auvmodel.pipeline.core.atomic import write_atomic
    from auvmodel.pipeline.vehicle import matrix_checks as mc
    a = mc.to_fossen(a_mesh, "x-forward") if axes == "fossen" else a_mesh  # T = T⁻¹
    present = np.ones((6, 6), bool)
    lines = np.zeros((6, 6), np.int64)
    coef = HydroCoefficients(path, "wamit-1", 6, SI, Block(0.0, a, None, present, lines),
                             Block(np.inf, a, None, present, lines), (), rho, length)
    write_atomic(path, format_wamit_1(coef, digits=9, header=f"auvmodel BEM (capytaine) added "
                 f"mass, rho = {rho:g} kg/m^3, ULEN = {length:g} m, unbounded fluid"))
