"""The embedded added-mass solver: capytaine ≥ 3 for a deeply submerged body (extra ``bem``).

Set-up from the measured facts in the shared reference (capytaine.md): an unbounded fluid
(``free_surface=np.inf``), ``method="direct"`` (the default indirect method is 2–7 % off),
a Rankine-only Green function (no 16 s tabulation, no cache written); failed problems come
back as NaN, not as exceptions.  Symmetry: mirror planes (declared by the file or detected)
use ``ReflectionSymmetricMesh``; an axisymmetric hull along x is turned onto z with the
proper (cyclic) rotation (x, y, z) → (y, z, x), solved as a ``RotationSymmetricMesh`` and
mapped back — valid in an unbounded fluid only.  The result is about the rotation centre
given, in the mesh's axes.
"""
from __future__ import annotations

import contextlib
import os
from dataclasses import dataclass, field

import numpy as np

from auvmodel.parsers.errors import AuvModelError
from auvmodel.pipeline.added_mass.mesh_checks import (MeshError, SolverMesh, check,
                                                      mirror_planes, rotation_order)
from auvmodel.pipeline.core.progress import Reporter, Task

CAPYTAINE_DOFS = ("Surge", "Sway", "Heave", "Roll", "Pitch", "Yaw")
# new = P·old: the cyclic permutation taking the hull's x axis onto z (a rotation, det +1)
CYCLIC = np.array([[0.0, 1.0, 0.0], [0.0, 0.0, 1.0], [1.0, 0.0, 0.0]])


@dataclass(frozen=True, eq=False)
class BemResult:
    added_mass: np.ndarray          # 6×6 [kg, kg m, kg m²], positive, mesh axes
    rotation_center: np.ndarray
    rho: float
    panels: int
    symmetry: str                   # none | xOz | yOz | xOz+yOz | rotation-<n>
    warnings: tuple[str, ...] = field(default_factory=tuple)


def _capytaine():
    os.environ.setdefault("CAPYTAINE_CACHE_DIR", os.path.join(os.path.expanduser("~"), ".cache",
                                                              "auvmodel", "capytaine"))
    try:
        import capytaine as cpt
    except ImportError:
        raise AuvModelError("the embedded BEM solver needs capytaine >= 3",
                            hint="install the bem extra: pip install 'auvmodel[bem]' "
                                 "(it pins pandas < 3)") from None
    cpt.set_logging("ERROR")
    return cpt


@contextlib.contextmanager
def solving():
    """Everything a solve runs under: vectorised panel geometry, the FFT block-circulant
    product, and BLAS on one thread (the rule and its measurements: :mod:`.threads`)."""
    from auvmodel.pipeline.added_mass.bem.geometry import fast_geometry
    from auvmodel.pipeline.added_mass.bem.threads import fast_circulant_product, solve_threads
    with fast_geometry(), fast_circulant_product(), solve_threads():
        yield


def _solve(cpt, mesh, rotation_center, rho, tracker=None) -> np.ndarray:
    with solving():
        return _solve_problems(cpt, mesh, rotation_center, rho, tracker)


def _solve_problems(cpt, mesh, rotation_center, rho, tracker=None) -> np.ndarray:
    body = cpt.FloatingBody(mesh=mesh, dofs=cpt.rigid_body_dofs(
        rotation_center=tuple(map(float, rotation_center))))
    gf = cpt.Delhommeau(tabulation_nr=0, tabulation_nz=0, tabulation_cache_dir=None)
    solver = cpt.BEMSolver(green_function=gf, method="direct")
    problems = [cpt.RadiationProblem(body=body, free_surface=np.inf, water_depth=np.inf,
                                     radiating_dof=d, rho=rho) for d in CAPYTAINE_DOFS]
    a = np.full((6, 6), np.nan)
    # one problem at a time, to tell the progress (the matrices are built with the first
    # and reused by the solver for the others); ``solve``, not ``solve_all`` per problem,
    # whose memory monitor costs a tenth of a second a call
    for problem in problems:
        try:
            r = solver.solve(problem, keep_details=False)
        except Exception as exc:                    # capytaine's own errors, as solve_all
            raise AuvModelError(f"a BEM problem failed ({problem.radiating_dof}: {exc})",
                                hint="check the mesh for degenerate or overlapping panels"
                                ) from None
        j = CAPYTAINE_DOFS.index(r.radiating_dof)
        for i, d in enumerate(CAPYTAINE_DOFS):
            a[i, j] = r.added_mass[d]
        if tracker is not None:
            tracker.advance(note=problem.radiating_dof.lower())
    if np.isnan(a).any():
        raise AuvModelError("a BEM problem failed (capytaine returned NaN)",
                            hint="check the mesh for degenerate or overlapping panels")
    return a


def plain_mesh(cpt, mesh: SolverMesh):
    return cpt.Mesh(vertices=np.array(mesh.vertices), faces=np.array(mesh.faces),
                    auto_clean=False, auto_check=False)


def _half(mesh: SolverMesh, axis: int) -> SolverMesh:
    centres = mesh.vertices[mesh.faces].mean(axis=1)
    return SolverMesh(mesh.vertices, mesh.faces[centres[:, axis] > 0], mesh.path)


def solve(mesh: SolverMesh, rho: float, rotation_center=(0.0, 0.0, 0.0),
          symmetry: str = "detect", declared_planes: tuple[str, ...] = (),
          progress: Reporter | None = None, label: str = "BEM solve") -> BemResult:
    """The 6×6 added mass of the mesh in an unbounded fluid, about ``rotation_center``.

    ``symmetry``: ``detect`` (mirror planes, then rotation about an x-parallel axis),
    ``none``, or ``declared`` (use ``declared_planes`` of a half/quarter mesh).
    ``progress`` is told each of the six radiation problems as it is solved, under
    ``label`` (see :mod:`auvmodel.pipeline.core.progress`).
    """
    tracker = Task(progress, f"{label}: {len(mesh.faces)} panels", total=len(CAPYTAINE_DOFS))
    result = _solve_any(mesh, rho, rotation_center, symmetry, declared_planes, tracker)
    tracker.finish(f"solved, symmetry {result.symmetry}")
    return result


def _solve_any(mesh, rho, rotation_center, symmetry, declared_planes, tracker) -> BemResult:
    if rho is None or rho <= 0:
        raise AuvModelError("the fluid density is needed for the added mass",
                            hint="give --rho (kg/m^3)")
    warnings = check(mesh, declared_planes)
    cpt = _capytaine()
    center = np.asarray(rotation_center, float)
    if declared_planes:
        built = plain_mesh(cpt, mesh)
        for plane in declared_planes:
            built = cpt.ReflectionSymmetricMesh(built, plane=plane)
        a = _solve(cpt, built, center, rho, tracker)
        n = len(mesh.faces) * 2 ** len(declared_planes)
        return BemResult(a, center, rho, n, "+".join(declared_planes), tuple(warnings))
    if symmetry == "detect":
        rot = rotation_order(mesh)           # the bigger saving (1/n), so looked for first
        if rot is not None:
            return _solve_rotation(cpt, mesh, rot, center, rho, warnings, tracker)
    planes = mirror_planes(mesh) if symmetry == "detect" else ()
    if planes:
        part = mesh
        for plane in planes:
            part = _half(part, {"xOz": 1, "yOz": 0}[plane])
        built = plain_mesh(cpt, part)
        for plane in reversed(planes):
            built = cpt.ReflectionSymmetricMesh(built, plane=plane)
        a = _solve(cpt, built, center, rho, tracker)
        return BemResult(a, center, rho, len(mesh.faces), "+".join(planes), tuple(warnings))
    a = _solve(cpt, plain_mesh(cpt, mesh), center, rho, tracker)
    return BemResult(a, center, rho, len(mesh.faces), "none", tuple(warnings))


def _solve_rotation(cpt, mesh: SolverMesh, rot, center, rho, warnings, tracker) -> BemResult:
    order, axis_point = rot
    # translate the axis onto the x axis, turn x onto z (cyclic, proper rotation)
    v = (mesh.vertices - axis_point) @ CYCLIC.T
    angle = np.mod(np.arctan2(v[:, 1], v[:, 0]), 2 * np.pi)
    centres = v[mesh.faces].mean(axis=1)
    c_angle = np.mod(np.arctan2(centres[:, 1], centres[:, 0]), 2 * np.pi)
    wedge_faces = mesh.faces[c_angle < 2 * np.pi / order]
    if len(wedge_faces) * order != len(mesh.faces):
        raise MeshError("the mesh looked rotation symmetric but its panels do not split into "
                        f"{order} equal wedges", mesh.path, hint="solve with --symmetry none")
    del angle
    used, faces = np.unique(wedge_faces, return_inverse=True)   # only the wedge's vertices
    wedge = cpt.Mesh(vertices=v[used], faces=faces.reshape(wedge_faces.shape),
                     auto_clean=False, auto_check=False)
    built = cpt.RotationSymmetricMesh(wedge, order)
    c_new = CYCLIC @ (center - axis_point)
    a_new = _solve(cpt, built, c_new, rho, tracker)
    p6 = np.zeros((6, 6))
    p6[:3, :3] = p6[3:, 3:] = CYCLIC
    a = p6.T @ a_new @ p6                                  # back to the mesh's axes
    return BemResult(a, center, rho, len(mesh.faces), f"rotation-{order}", tuple(warnings))
