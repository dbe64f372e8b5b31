"""Benchmark: the ``added-mass --mesh`` path against a plain capytaine solve of the same
full mesh, at equal panel count, median of interleaved repeats in one run, both at the
machine's default thread settings (nothing is pinned here: the solver picks its own BLAS
thread count, :mod:`auvmodel.pipeline.added_mass.bem.threads`; plain capytaine runs as a user
would run it, at its defaults).

* a box with two symmetry planes, about 2300 panels (target ≥ 3×);
* an axisymmetric AUV hull (Myring-like profile) along x (target ≥ 10×);
and the largest difference max|A_ours − A_plain| / max|diag(A_plain)| (target ≤ 1e-5).
Needs the bem extra (run by `make bench` in .venv-bem).
"""
from __future__ import annotations

import os
import sys


import numpy as np  # noqa: E402

sys.path.insert(0, os.path.dirname(__file__))
from _report import check, exit_code, interleaved, line, ratio, threads  # noqa: E402

REPEATS = 3


def plain_capytaine(mesh, rho=1025.0):
    """What a user writes with capytaine alone: the full mesh, direct method, unbounded."""
    import capytaine as cpt
    m = cpt.Mesh(vertices=np.array(mesh.vertices), faces=np.array(mesh.faces))
    body = cpt.FloatingBody(mesh=m, dofs=cpt.rigid_body_dofs(rotation_center=(0, 0, 0)))
    solver = cpt.BEMSolver(green_function=cpt.Delhommeau(tabulation_nr=0, tabulation_nz=0,
                                                         tabulation_cache_dir=None),
                           method="direct")
    dofs = ["Surge", "Sway", "Heave", "Roll", "Pitch", "Yaw"]
    res = solver.solve_all([cpt.RadiationProblem(body=body, free_surface=np.inf,
                                                 water_depth=np.inf, radiating_dof=d, rho=rho)
                            for d in dofs], progress_bar=False)
    a = np.zeros((6, 6))
    for r in res:
        for i, d in enumerate(dofs):
            a[i, dofs.index(r.radiating_dof)] = r.added_mass[d]
    return a


def myring(x: float, length=2.0, d=0.3, nose=0.4, tail=0.6) -> float:
    """Radius of a Myring-like hull: elliptic nose, cylinder, cubic-ish tail [m]."""
    r = d / 2
    if x < nose:
        return r * np.sqrt(max(0.0, 1 - ((nose - x) / nose) ** 2))
    if x > length - tail:
        s = (x - (length - tail)) / tail
        return r * max(0.0, 1 - s * s) ** 0.75
    return r


def main() -> int:
    import capytaine as cpt
    cpt.set_logging("ERROR")
    from auvmodel.pipeline.added_mass.bem import solver as bem
    from auvmodel.pipeline.added_mass.mesh_shapes import box, revolution

    cases = [("box, 2 planes", box((0.525, 0.406, 0.395), (24, 18, 18)), "xOz+yOz", ">= 3x"),
             ("AUV hull, axisymmetric", revolution(myring, 0.0, 2.0, 64, 48), "rotation-48",
              ">= 10x")]
    print(f"added-mass --mesh against plain capytaine ({REPEATS} interleaved repeats, "
          f"threads as installed: {threads()}; load average {os.getloadavg()[0]:.1f})")
    for name, mesh, sym, target in cases:
        ours_a = bem.solve(mesh, 1025.0)                 # imports and first calls: untimed
        assert ours_a.symmetry == sym, ours_a.symmetry
        solved = {}
        t = interleaved({"plain": lambda: solved.setdefault("plain", plain_capytaine(mesh)),
                         "ours": lambda: bem.solve(mesh, 1025.0)}, REPEATS)
        plain_a = solved["plain"]
        diff = np.max(np.abs(ours_a.added_mass - plain_a)) / np.max(np.abs(np.diag(plain_a)))
        print(f"{name}: {len(mesh.faces)} panels, symmetry {sym}")
        print(line("plain capytaine", t["plain"]))
        print(line("auvmodel --mesh", t["ours"]))
        print(ratio("speed-up (median)", t["plain"], t["ours"], target))
        print(check(f"  {'max difference':28s} {diff:8.1e}", diff, "<= 1e-5"))
    return exit_code()


if __name__ == "__main__":
    sys.exit(main())
