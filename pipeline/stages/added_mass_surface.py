"""``added-mass --mesh HULL --depth D`` / ``--depth-study``: the near-surface reports.

These are studies of a hull near the free surface (A(0), A(∞), A(ω), B(ω) in the mesh's
z-up axes), written as their own YAML document; the spec's added-mass block keeps the
deeply submerged (unbounded-fluid) matrix the control model uses.
"""
from __future__ import annotations

from auvmodel.parsers.errors import AuvModelError

from auvmodel.pipeline.added_mass.mesh_source import read_mesh


def _mesh(path, rho, mesh_units):
    if rho is None:
        raise AuvModelError("the fluid density is needed", hint="give --rho")
    mesh, planes, _ = read_mesh(path, mesh_units)
    if planes:
        raise AuvModelError("a half mesh (GDF ISX/ISY) with the free surface is not supported",
                            path, hint="give the full mesh")
    return mesh


def near_surface_report(path: str, rho, depth: float, omegas, mesh_units=None,
                        progress=None) -> dict:
    from auvmodel.pipeline.added_mass.bem.surface import solve_near_surface
    return solve_near_surface(_mesh(path, rho, mesh_units), rho, depth,
                              omegas=tuple(omegas), progress=progress).as_block()


def depth_study_report(path: str, rho, depths, mesh_units=None, tolerance=0.01,
                       progress=None) -> dict:
    from auvmodel.pipeline.added_mass.bem.surface import depth_study
    return depth_study(_mesh(path, rho, mesh_units), rho, depths, tolerance,
                       progress=progress).as_block()
