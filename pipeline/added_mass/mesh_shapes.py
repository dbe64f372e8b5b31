"""Panel meshes of primitives (box, body of revolution, sphere, spheroid), outward normals.

For verification (seed 002 Tables 2–4: the sphere against 2/3·π·ρ·r³; a prolate spheroid
against Lamb) and quick estimates.  Bodies of revolution have their axis along x, so a sphere
has no pole on z (heave converges as fast as surge).
"""
from __future__ import annotations

import numpy as np

from auvmodel.pipeline.added_mass.mesh_checks import SolverMesh


def box(size=(1.0, 1.0, 1.0), resolution=(8, 8, 8), center=(0.0, 0.0, 0.0)) -> SolverMesh:
    """A box of ``size`` [m] with ``resolution`` panels along x, y, z."""
    lx, ly, lz = size
    nx, ny, nz = resolution
    verts, faces = [], []

    def grid(origin, u, v, nu, nv):
        base = len(verts)
        for i in range(nu + 1):
            for j in range(nv + 1):
                verts.append(np.asarray(origin) + u * i / nu + v * j / nv)
        for i in range(nu):
            for j in range(nv):
                a = base + i * (nv + 1) + j
                faces.append([a, a + nv + 1, a + nv + 2, a + 1])

    ex, ey, ez = np.eye(3) * np.array([lx, ly, lz])[:, None]
    o = -0.5 * np.array([lx, ly, lz])
    # each face as origin + u × v with u × v along the outward normal
    grid(o, ey, ex, ny, nx)                  # z = -lz/2, normal -z
    grid(o + ez, ex, ey, nx, ny)             # z = +lz/2, normal +z
    grid(o, ex, ez, nx, nz)                  # y = -ly/2, normal -y
    grid(o + ey, ez, ex, nz, nx)             # y = +ly/2, normal +y
    grid(o, ez, ey, nz, ny)                  # x = -lx/2, normal -x
    grid(o + ex, ey, ez, ny, nz)             # x = +lx/2, normal +x
    return SolverMesh(np.array(verts) + np.asarray(center), np.array(faces))


def revolution(radius_of_x, x_min: float, x_max: float, n_axial: int, n_around: int,
               axis=(0.0, 0.0), cosine: bool = True) -> SolverMesh:
    """A body of revolution about an axis parallel to x through (y, z) = ``axis``.

    ``radius_of_x`` gives the radius [m]; the ends at x_min and x_max must have radius 0
    (poles: their panels are triangles).  Cosine spacing along x refines the ends."""
    t = np.linspace(0.0, 1.0, n_axial + 1)
    xs = x_min + (x_max - x_min) * (0.5 - 0.5 * np.cos(np.pi * t) if cosine else t)
    rs = np.array([radius_of_x(x) for x in xs], float)
    rs[0] = rs[-1] = 0.0
    phi = 2 * np.pi * np.arange(n_around) / n_around
    verts = [[xs[0], 0.0, 0.0]]
    for x, r in zip(xs[1:-1], rs[1:-1]):
        verts += [[x, r * np.cos(p), r * np.sin(p)] for p in phi]
    verts.append([xs[-1], 0.0, 0.0])
    verts = np.array(verts)
    verts[:, 1] += axis[0]
    verts[:, 2] += axis[1]
    last = len(verts) - 1

    def ring(k, j):                       # vertex j of interior ring k (1-based rings)
        return 1 + (k - 1) * n_around + (j % n_around)

    faces = []
    for j in range(n_around):             # nose fan, outward normal towards -x
        faces.append([0, ring(1, j + 1), ring(1, j), ring(1, j)])
    for k in range(1, n_axial - 1):
        for j in range(n_around):
            faces.append([ring(k, j), ring(k, j + 1), ring(k + 1, j + 1), ring(k + 1, j)])
    for j in range(n_around):             # tail fan
        faces.append([last, ring(n_axial - 1, j), ring(n_axial - 1, j + 1),
                      ring(n_axial - 1, j + 1)])
    return SolverMesh(verts, np.array(faces))


def spheroid(a: float, b: float, n_axial: int, n_around: int, axis=(0.0, 0.0)) -> SolverMesh:
    """Prolate spheroid, semi-axis ``a`` along x and ``b`` across [m]."""
    return revolution(lambda x: b * np.sqrt(max(0.0, 1 - (x / a) ** 2)), -a, a, n_axial,
                      n_around, axis)


def sphere(radius: float, n_axial: int, n_around: int) -> SolverMesh:
    return spheroid(radius, radius, n_axial, n_around)


def lamb_spheroid(a: float, b: float, rho: float) -> dict[str, float]:
    """Lamb's added masses of a prolate spheroid (a > b): A11, A22 = A33, A55 = A66."""
    e = np.sqrt(1 - (b / a) ** 2)
    alpha0 = 2 * (1 - e * e) / e ** 3 * (0.5 * np.log((1 + e) / (1 - e)) - e)
    beta0 = 1 / e ** 2 - (1 - e * e) / (2 * e ** 3) * np.log((1 + e) / (1 - e))
    k1 = alpha0 / (2 - alpha0)
    k2 = beta0 / (2 - beta0)
    kp = e ** 4 * (beta0 - alpha0) / ((2 - e * e) * (2 * e * e - (2 - e * e) * (beta0 - alpha0)))
    m = 4.0 / 3.0 * np.pi * rho * a * b * b
    iy = m * (a * a + b * b) / 5
    return {"A11": k1 * m, "A22": k2 * m, "A55": kp * iy}
