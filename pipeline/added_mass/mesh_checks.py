"""Checks on a panel mesh before a BEM solve, and symmetry detection.

capytaine runs silently on inward normals (the spheroid's A11 came out 2.04 instead of
0.169) and on holes (0.154): both are checked here first.  Symmetry is used when a file
declares it and detected when a full mesh maps onto itself vertex for vertex (within a
tolerance, no remeshing) under a mirror about x = 0 or y = 0, or a rotation about an axis
parallel to x (an AUV hull).
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from auvmodel.parsers.errors import AuvModelError


class MeshError(AuvModelError, ValueError):
    """The mesh cannot give a trustworthy BEM result."""


@dataclass(frozen=True, eq=False)
class SolverMesh:
    """Vertices [m] (n×3) and quadrilateral panels (m×4 vertex indices; a triangle repeats
    its last vertex), in the body axes of the file."""
    vertices: np.ndarray
    faces: np.ndarray
    path: str = "<mesh>"

    def __post_init__(self):
        v = np.array(self.vertices, float, copy=True)
        f = np.array(self.faces, np.int64, copy=True)
        if v.ndim != 2 or v.shape[1] != 3 or f.ndim != 2 or f.shape[1] != 4:
            raise MeshError("a mesh needs n×3 vertices and m×4 panels", self.path)
        v.setflags(write=False)
        f.setflags(write=False)
        object.__setattr__(self, "vertices", v)
        object.__setattr__(self, "faces", f)

    @property
    def length(self) -> float:
        return float(np.max(np.ptp(self.vertices, axis=0)))


def _welded(mesh: SolverMesh, tol: float) -> np.ndarray:
    """Faces with coincident vertices merged (STL and GDF repeat vertices per panel)."""
    keys = np.round(mesh.vertices / tol).astype(np.int64)
    _, inverse = np.unique(keys, axis=0, return_inverse=True)
    return inverse.reshape(-1)[mesh.faces]


def signed_volume(mesh: SolverMesh) -> float:
    """Volume enclosed, positive for outward normals (divergence theorem on triangles)."""
    v = mesh.vertices
    total = 0.0
    for a, b, c in ((0, 1, 2), (0, 2, 3)):
        p, q, r = v[mesh.faces[:, a]], v[mesh.faces[:, b]], v[mesh.faces[:, c]]
        total += np.einsum("ij,ij->i", p, np.cross(q, r)).sum()
    return float(total / 6.0)


def open_edges(mesh: SolverMesh, tol: float | None = None) -> int:
    """Edges used by one panel only (a hole, or a half mesh without its symmetry plane)."""
    tol = tol or 1e-6 * max(mesh.length, 1e-12)
    f = _welded(mesh, tol)
    edges = np.concatenate([np.sort(np.stack([f[:, k], f[:, (k + 1) % 4]], axis=1), axis=1)
                            for k in range(4)])
    edges = edges[edges[:, 0] != edges[:, 1]]             # a triangle's repeated vertex
    _, counts = np.unique(edges, axis=0, return_counts=True)
    return int(np.sum(counts == 1))


def check(mesh: SolverMesh, half_planes: tuple[str, ...] = ()) -> list[str]:
    """Refuse inverted normals and holes; return warnings (size)."""
    warnings = []
    if len(mesh.faces) == 0:
        raise MeshError("the mesh has no panels", mesh.path)
    vol = signed_volume(mesh)
    if not half_planes:
        if vol <= 0:
            raise MeshError(f"the panels' normals point inwards (enclosed volume {vol:.4g} "
                            "m^3)", mesh.path, hint="flip the panel vertex order "
                            "(normals must point into the fluid)")
        holes = open_edges(mesh)
        if holes:
            raise MeshError(f"the mesh is not closed: {holes} edge(s) belong to one panel only",
                            mesh.path, hint="close the hole (a missing nose cap, a gap "
                            "between parts) or declare the symmetry planes of a half mesh")
    size = mesh.length
    if size > 100.0:
        warnings.append(f"the mesh is {size:.4g} m long: are its units right (--mesh-units)?")
    if size < 0.01:
        warnings.append(f"the mesh is {size:.4g} m long: are its units right (--mesh-units)?")
    return warnings


def _maps_onto_itself(points: np.ndarray, mapped: np.ndarray, tol: float) -> bool:
    from scipy.spatial import cKDTree
    dist, _ = cKDTree(points).query(mapped, distance_upper_bound=tol)
    return bool(np.all(np.isfinite(dist)))


def mirror_planes(mesh: SolverMesh, rel_tol: float = 1e-6) -> tuple[str, ...]:
    """The planes ``xOz`` (y = 0) and ``yOz`` (x = 0) the mesh is mirror-symmetric about."""
    tol = rel_tol * mesh.length
    found = []
    centres = mesh.vertices[mesh.faces].mean(axis=1)
    for plane, axis in (("xOz", 1), ("yOz", 0)):
        if np.any(np.abs(centres[:, axis]) < tol):
            continue                      # a panel across the plane: no clean half
        flipped = mesh.vertices.copy()
        flipped[:, axis] *= -1
        if _maps_onto_itself(mesh.vertices, flipped, tol):
            found.append(plane)
    return tuple(found)


def rotation_order(mesh: SolverMesh, rel_tol: float = 1e-6, max_order: int = 360
                   ) -> tuple[int, np.ndarray] | None:
    """(n, axis point) when the mesh is n-fold rotation symmetric about an axis parallel
    to x through the centre of its vertices' (y, z) bounding box; else None."""
    tol = rel_tol * mesh.length
    v = mesh.vertices
    centre = 0.5 * (v[:, 1:].min(axis=0) + v[:, 1:].max(axis=0))
    yz = v[:, 1:] - centre
    radius = np.hypot(yz[:, 0], yz[:, 1])
    ring = radius > 10 * tol
    if ring.sum() < 8:
        return None
    angles = np.arctan2(yz[ring, 1], yz[ring, 0])
    # candidate orders: the number of distinct angles on the outermost ring of vertices
    r_max = radius[ring].max()
    outer = np.abs(radius[ring] - r_max) < 1e-3 * r_max
    n = len(np.unique(np.round(angles[outer] / (2 * np.pi) * 1e6)))
    for order in sorted({n, n // 2, n // 4} - {0}, reverse=True):
        if order < 3 or order > max_order:
            continue
        t = 2 * np.pi / order
        c, s = np.cos(t), np.sin(t)
        rotated = np.column_stack([v[:, 0], centre[0] + c * yz[:, 0] - s * yz[:, 1],
                                   centre[1] + s * yz[:, 0] + c * yz[:, 1]])
        if _maps_onto_itself(v, rotated, tol):
            return order, np.array([0.0, centre[0], centre[1]])
    return None
