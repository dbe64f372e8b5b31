"""Vectorised panel geometry for capytaine 3 (areas, centres, normals, radii, cleaning, join).

capytaine 3 computes these per panel in Python loops (about 0.1 ms a panel), and a
symmetric mesh computes them again for each of its parts and for the merged mesh: at a few
thousand panels that costs more than the symmetric solve itself saves.  The same formulas,
written on arrays, replace them while :func:`fast_geometry` is active (and only then); the
results agree with capytaine's to rounding.
"""
from __future__ import annotations

import contextlib

import numpy as np


def _quads(vertices, faces):
    """(n, 4, 3) corner coordinates and the triangle mask (last two indices equal)."""
    f = np.asarray([list(face) + [face[-1]] * (4 - len(face)) for face in faces], dtype=np.int64) \
        if not isinstance(faces, np.ndarray) else faces.astype(np.int64)
    return np.asarray(vertices, float)[f], f[:, 2] == f[:, 3]


def faces_areas(vertices, faces):
    v, _ = _quads(vertices, faces)
    a, b, c, d = v[:, 0], v[:, 1], v[:, 2], v[:, 3]
    # a triangle (c == d) contributes a zero second half, as in capytaine's formula
    return (0.5 * np.linalg.norm(np.cross(b - a, c - a), axis=1)
            + 0.5 * np.linalg.norm(np.cross(c - a, d - a), axis=1))


def faces_centers(vertices, faces):
    v, tri = _quads(vertices, faces)
    a, b, c, d = v[:, 0], v[:, 1], v[:, 2], v[:, 3]
    a1 = 0.5 * np.linalg.norm(np.cross(b - a, c - a), axis=1)
    a2 = 0.5 * np.linalg.norm(np.cross(c - a, d - a), axis=1)
    c1, c2 = (a + b + c) / 3, (a + c + d) / 3
    with np.errstate(invalid="ignore", divide="ignore"):
        quad = (c1 * a1[:, None] + c2 * a2[:, None]) / (a1 + a2)[:, None]
    return np.where(tri[:, None], c1, quad)


def faces_normals(vertices, faces):
    v, tri = _quads(vertices, faces)
    quad = np.cross(v[:, 2] - v[:, 0], v[:, 3] - v[:, 1])
    trig = np.cross(v[:, 1] - v[:, 0], v[:, 2] - v[:, 0])
    n = np.where(tri[:, None], trig, quad)
    return n / np.linalg.norm(n, axis=1)[:, None]


def faces_radii(vertices, faces):
    v, _ = _quads(vertices, faces)
    return np.linalg.norm(v[:, 0] - faces_centers(vertices, faces), axis=1)


def remove_small_faces(vertices, faces, faces_metadata, tol=1e-8):
    areas = np.array([0.0] * 0) if len(faces) == 0 else _areas_of_lists(vertices, faces)
    mask = areas > tol
    kept = [face for face, keep in zip(faces, mask) if keep]
    return kept, {k: faces_metadata[k][mask, ...] for k in faces_metadata}


def _areas_of_lists(vertices, faces):
    # capytaine's cleaning keeps triangles as 3-lists: the same area formula as above
    lengths = np.array([len(f) for f in faces])
    out = np.zeros(len(faces))
    for n in (3, 4):
        idx = np.flatnonzero(lengths == n)
        if len(idx):
            f = np.array([faces[i] for i in idx], dtype=np.int64)
            v = np.asarray(vertices, float)[f]
            area = 0.5 * np.linalg.norm(np.cross(v[:, 1] - v[:, 0], v[:, 2] - v[:, 0]), axis=1)
            if n == 4:
                area += 0.5 * np.linalg.norm(np.cross(v[:, 2] - v[:, 0], v[:, 3] - v[:, 0]),
                                             axis=1)
            out[idx] = area
    return out


def joined_without_cleaning(original):
    """capytaine's ``Mesh.join_meshes`` without the cleaning pass over the joined mesh.

    A symmetric mesh's ``merged()`` joins its parts (wedges, halves), and the join cleans the
    result (merging the vertices the parts share): half a second at 3,000 panels, more than
    the symmetric solve.  Each face is computed from its own corners, so the shared vertices
    need no merging; the faces keep their order (the block structure of the matrices relies
    on it).  Only plain meshes are joined this way; any other call keeps capytaine's join."""
    from capytaine.meshes.meshes import Mesh

    def join(*meshes, return_masks=False, name=None, **kwargs):
        if (return_masks or kwargs or not meshes
                or not all(type(m) is Mesh for m in meshes)
                or len({m.quadrature_method for m in meshes}) != 1
                or len({frozenset(m.faces_metadata) for m in meshes}) != 1):
            return original(*meshes, return_masks=return_masks, name=name, **kwargs)
        offsets = np.cumsum([0] + [len(m.vertices) for m in meshes[:-1]])
        faces = np.concatenate([np.asarray(m.faces, dtype=np.int64) + o
                                for m, o in zip(meshes, offsets)])
        metadata = {k: np.concatenate([m.faces_metadata[k] for m in meshes], axis=0)
                    for k in meshes[0].faces_metadata}
        if name is None and all(m.name is not None for m in meshes):
            name = "+".join(m.name for m in meshes)
        return Mesh(vertices=np.concatenate([m.vertices for m in meshes]), faces=faces,
                    faces_metadata=metadata, quadrature_method=meshes[0].quadrature_method,
                    name=name, auto_clean=False, auto_check=False)
    return join


@contextlib.contextmanager
def fast_geometry():
    """Patch capytaine's per-panel geometry with the vectorised forms, then restore it."""
    from capytaine.meshes import clean, meshes
    saved = {(meshes, "compute_faces_areas"): faces_areas,
             (meshes, "compute_faces_centers"): faces_centers,
             (meshes, "compute_faces_normals"): faces_normals,
             (meshes, "compute_faces_radii"): faces_radii,
             (clean, "remove_small_faces"): remove_small_faces}
    saved[(meshes.Mesh, "join_meshes")] = joined_without_cleaning(meshes.Mesh.join_meshes)
    originals = {key: getattr(*key) for key in saved}
    try:
        for (module, name), fn in saved.items():
            setattr(module, name, fn)
        yield
    finally:
        for (module, name), fn in originals.items():
            setattr(module, name, fn)
