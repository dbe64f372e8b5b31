"""Added mass of a body near the free surface (capytaine ≥ 3, extra ``bem``), and the depth study.

Set-up from the shared reference (capytaine.md §2): the real free surface (``free_surface=0``)
in infinite water depth, ``method="direct"``.  ``omega = 0`` is the rigid-wall image (the
low-frequency limit A(0)), ``omega = inf`` the pressure-release image (the high-frequency limit
A(∞)); a finite omega gives A(ω) and the wave damping B(ω).  These need the Delhommeau
tabulation (about 16 s on first use, then read from an ``.npz`` in the cache folder, which is
explicit here and recorded in the result).

Conventions: the mesh is in z-up axes (as WAMIT); ``depth`` is the depth of the body origin
below the free surface z = 0, so the mesh is translated by −depth in z.  A depth ≤ 0, or one
that leaves any vertex on or above the surface, is refused (capytaine would clip the body
silently).  All matrices are 6×6, positive, in the mesh's axes about ``rotation_center``
(given in the mesh's axes, before the translation); the conversion to Fossen axes is left to
the pipeline.  The unbounded-fluid matrix from :func:`bem.solve` on the same panels is kept
as the reference, so that the ratios compare like with like (the mesh error cancels).
"""
from __future__ import annotations

import os
import time
from dataclasses import dataclass, field

import numpy as np

from auvmodel.parsers.errors import AuvModelError

from auvmodel.pipeline.added_mass.bem import solver as bem
from auvmodel.pipeline.core.progress import Reporter, Task
from auvmodel.pipeline.added_mass.mesh_checks import SolverMesh, check

DIAGONAL = ("A11", "A22", "A33", "A44", "A55", "A66")
# a diagonal smaller than this fraction of (translational scale, × length² for rotations) is
# numerical noise (a sphere's rotations): its relative difference is not defined
_NEGLIGIBLE = 1e-3


@dataclass(frozen=True, eq=False)
class NearSurfaceResult:
    depth: float                    # of the body origin below z = 0 [m]
    rho: float
    rotation_center: np.ndarray     # mesh axes, before the translation
    panels: int
    a0: np.ndarray                  # A(ω = 0), rigid-wall image
    a_inf: np.ndarray               # A(ω = ∞), pressure-release image
    unbounded: np.ndarray           # A in an unbounded fluid, same panels
    unbounded_symmetry: str
    omegas: tuple[float, ...] = ()
    a_omega: tuple[np.ndarray, ...] = ()
    b_omega: tuple[np.ndarray, ...] = ()
    cache_dir: str = ""
    tabulation_computed: bool = False   # True when this call built the Green-function table
    seconds: float = 0.0
    warnings: tuple[str, ...] = field(default_factory=tuple)
    length_scale: float = 1.0           # mesh length [m], scales the rotational diagonal

    @property
    def relative_a0(self) -> np.ndarray:
        """(A(0)_ii − A_ii) / A_ii for the diagonal; NaN where A_ii is negligible."""
        return _relative(self.a0, self.unbounded, self.length_scale)

    @property
    def relative_a_inf(self) -> np.ndarray:
        return _relative(self.a_inf, self.unbounded, self.length_scale)

    def as_block(self) -> dict:
        return {
            "depth_m": self.depth,
            "rho_kg_m3": self.rho,
            "rotation_center_m": [float(x) for x in self.rotation_center],
            "axes": "mesh (z up), about rotation_center",
            "free_surface": "z = 0, infinite water depth",
            "panels": self.panels,
            "A0": _matrix(self.a0),
            "A_inf": _matrix(self.a_inf),
            "A_unbounded": _matrix(self.unbounded),
            "unbounded_symmetry": self.unbounded_symmetry,
            "relative_difference_A0": _named(self.relative_a0),
            "relative_difference_A_inf": _named(self.relative_a_inf),
            "frequencies": [{"omega_rad_s": w, "A": _matrix(a), "B": _matrix(b)}
                            for w, a, b in zip(self.omegas, self.a_omega, self.b_omega)],
            "green_function_cache_dir": self.cache_dir,
            "tabulation_computed": self.tabulation_computed,
            "seconds": round(self.seconds, 3),
            "warnings": list(self.warnings),
        }


@dataclass(frozen=True, eq=False)
class DepthStudy:
    depths: tuple[float, ...]
    tolerance: float
    results: tuple[NearSurfaceResult, ...]
    converged_depth: float | None   # smallest studied depth from which on both limits are within

    @property
    def unbounded(self) -> np.ndarray:
        return self.results[0].unbounded

    def within(self) -> list[bool]:
        return [_within(r, self.tolerance) for r in self.results]

    def as_block(self) -> dict:
        first = self.results[0]
        return {
            "tolerance": self.tolerance,
            "rho_kg_m3": first.rho,
            "rotation_center_m": [float(x) for x in first.rotation_center],
            "panels": first.panels,
            "unbounded_diagonal": _named(np.diag(first.unbounded)),
            "depths": [{"depth_m": r.depth,
                        "A0_diagonal": _named(np.diag(r.a0)),
                        "A_inf_diagonal": _named(np.diag(r.a_inf)),
                        "relative_difference_A0": _named(r.relative_a0),
                        "relative_difference_A_inf": _named(r.relative_a_inf),
                        "within_tolerance": ok}
                       for r, ok in zip(self.results, self.within())],
            "converged_depth_m": self.converged_depth,
            "green_function_cache_dir": first.cache_dir,
            "seconds": round(sum(r.seconds for r in self.results), 3),
        }


def _matrix(a: np.ndarray) -> list[list[float]]:
    return [[float(x) for x in row] for row in np.asarray(a)]


def _named(d: np.ndarray) -> dict:
    return {k: (None if not np.isfinite(x) else float(x)) for k, x in zip(DIAGONAL, d)}


def _relative(a: np.ndarray, ref: np.ndarray, length: float) -> np.ndarray:
    d, r = np.diag(a), np.diag(ref)
    out = np.full(6, np.nan)
    trans = np.max(np.abs(r[:3]))
    for i in range(6):
        scale = trans if i < 3 else trans * length ** 2
        if abs(r[i]) > _NEGLIGIBLE * scale:
            out[i] = (d[i] - r[i]) / r[i]
    return out


def _within(r: NearSurfaceResult, tolerance: float) -> bool:
    rel = np.concatenate([r.relative_a0, r.relative_a_inf])
    rel = rel[np.isfinite(rel)]
    return bool(np.all(np.abs(rel) <= tolerance))


def _cache(cpt, cache_dir) -> str:
    if cache_dir is None:
        from capytaine.tools.cache_on_disk import cache_directory
        cache_dir = cache_directory()
    cache_dir = os.path.abspath(os.fspath(cache_dir))
    try:
        os.makedirs(cache_dir, exist_ok=True)
    except OSError as exc:
        raise AuvModelError(f"the Green-function cache folder {cache_dir} cannot be created "
                            f"({exc.strerror})", hint="give a writable cache folder") from None
    return cache_dir


def _submerged(mesh: SolverMesh, depth) -> SolverMesh:
    if depth is None or not np.isfinite(depth) or depth <= 0:
        raise AuvModelError(f"the depth must be positive (got {depth}): it is the depth of the "
                            "body origin below the free surface z = 0",
                            hint="give --depth in metres, positive downwards")
    top = float(np.max(mesh.vertices[:, 2])) - depth
    if top >= 0:
        raise AuvModelError(f"at depth {depth:g} m the mesh reaches {top:+.4g} m above the "
                            "free surface: the body must be fully submerged (it is not clipped)",
                            mesh.path, hint=f"give a depth greater than "
                            f"{float(np.max(mesh.vertices[:, 2])):.4g} m (the mesh's top, z up)")
    v = np.array(mesh.vertices)
    v[:, 2] -= depth
    return SolverMesh(v, mesh.faces, mesh.path)


class _Solver:
    """One Green function (tabulated once) and one BEM solver, shared between depths."""

    def __init__(self, cpt, cache_dir):
        self.cpt = cpt
        self.cache_dir = _cache(cpt, cache_dir)
        before = set(os.listdir(self.cache_dir))
        gf = cpt.Delhommeau(tabulation_cache_dir=self.cache_dir)
        self.tabulation_computed = bool(
            {f for f in os.listdir(self.cache_dir) if f.endswith(".npz")} - before)
        self.solver = cpt.BEMSolver(green_function=gf, method="direct")

    def solve(self, mesh: SolverMesh, center, rho, omega):
        cpt = self.cpt
        body = cpt.FloatingBody(mesh=bem.plain_mesh(cpt, mesh), dofs=cpt.rigid_body_dofs(
            rotation_center=tuple(map(float, center))))
        problems = [cpt.RadiationProblem(body=body, free_surface=0.0, water_depth=np.inf,
                                         omega=float(omega), radiating_dof=d, rho=rho)
                    for d in bem.CAPYTAINE_DOFS]
        a = np.full((6, 6), np.nan)
        b = np.full((6, 6), np.nan)
        for r in self.solver.solve_all(problems, progress_bar=False):
            j = bem.CAPYTAINE_DOFS.index(r.radiating_dof)
            for i, d in enumerate(bem.CAPYTAINE_DOFS):
                a[i, j] = r.added_mass[d]
                b[i, j] = r.radiation_damping[d]
        if np.isnan(a).any() or np.isnan(b).any():
            raise AuvModelError(f"a near-surface BEM problem failed at omega = {omega} rad/s "
                                "(capytaine returned NaN)",
                                hint="check the mesh for degenerate or overlapping panels")
        if omega == 0 or np.isinf(omega):
            b = np.zeros((6, 6))
        return a, b


def _near_surface(gs: _Solver, mesh, rho, depth, center, omegas, reference, warnings,
                  tracker=None):
    t0 = time.perf_counter()
    moved = _submerged(mesh, depth)
    c = np.array(center, float)
    c_moved = c - np.array([0.0, 0.0, depth])
    def solved(omega):
        pair = gs.solve(moved, c_moved, rho, omega)
        if tracker is not None:
            tracker.advance(note=f"depth {depth:g} m, omega {omega:g} rad/s")
        return pair

    with bem.solving():
        a0, _ = solved(0.0)
        a_inf, _ = solved(np.inf)
        pairs = [solved(w) for w in omegas]
    return NearSurfaceResult(
        depth=float(depth), rho=float(rho), rotation_center=c, panels=len(mesh.faces),
        a0=a0, a_inf=a_inf, unbounded=reference.added_mass,
        unbounded_symmetry=reference.symmetry, omegas=tuple(float(w) for w in omegas),
        a_omega=tuple(p[0] for p in pairs), b_omega=tuple(p[1] for p in pairs),
        cache_dir=gs.cache_dir, tabulation_computed=gs.tabulation_computed,
        seconds=time.perf_counter() - t0, warnings=tuple(warnings),
        length_scale=max(mesh.length, 1e-12))


def _prepare(mesh, rho, depths, rotation_center, unbounded_symmetry, progress=None):
    if rho is None or rho <= 0:
        raise AuvModelError("the fluid density is needed for the added mass",
                            hint="give --rho (kg/m^3)")
    for d in depths:
        _submerged(mesh, d)                  # refuse before any (slow) solve
    warnings = check(mesh)
    reference = bem.solve(mesh, rho, rotation_center, symmetry=unbounded_symmetry,
                          progress=progress, label="unbounded reference")
    return warnings, reference


def _omegas(omegas) -> tuple[float, ...]:
    out = tuple(float(w) for w in omegas)
    for w in out:
        if not np.isfinite(w) or w <= 0:
            raise AuvModelError(f"a wave frequency must be positive and finite (got {w})",
                                hint="the limits ω = 0 and ω = ∞ are always given")
    return out


def solve_near_surface(mesh: SolverMesh, rho: float, depth: float,
                       rotation_center=(0.0, 0.0, 0.0), omegas=(), cache_dir=None,
                       unbounded_symmetry: str = "none",
                       progress: Reporter | None = None) -> NearSurfaceResult:
    """A(0), A(∞), A(ω), B(ω) of ``mesh`` with its origin ``depth`` below the free surface.

    ``cache_dir``: folder of the Green-function tabulation (default: capytaine's, which
    follows ``CAPYTAINE_CACHE_DIR``).  ``unbounded_symmetry``: ``none`` (the same panels as
    the free-surface solves: the mesh error cancels in the ratios) or ``detect``.
    """
    omegas = _omegas(omegas)
    warnings, reference = _prepare(mesh, rho, (depth,), rotation_center, unbounded_symmetry,
                                   progress)
    cpt = bem._capytaine()
    gs = _Solver(cpt, cache_dir)
    with Task(progress, f"free-surface solves at depth {depth:g} m",
              total=2 + len(omegas)) as tracker:
        return _near_surface(gs, mesh, rho, depth, rotation_center, omegas, reference,
                             warnings, tracker)


def depth_study(mesh: SolverMesh, rho: float, depths, tolerance: float = 0.01,
                rotation_center=(0.0, 0.0, 0.0), cache_dir=None,
                unbounded_symmetry: str = "none",
                progress: Reporter | None = None) -> DepthStudy:
    """The diagonals of A(0) and A(∞) against submergence, and the depth of convergence.

    ``converged_depth``: the smallest studied depth at and beyond which (among the depths
    studied) every defined relative difference of both limits is within ``tolerance`` of the
    unbounded value; ``None`` if even the deepest is not.
    """
    depths = sorted(float(d) for d in depths)
    if not depths:
        raise AuvModelError("the depth study needs at least one depth",
                            hint="give --depth-study D1 D2 ... in metres")
    if not tolerance > 0:
        raise AuvModelError(f"the tolerance must be positive (got {tolerance})")
    warnings, reference = _prepare(mesh, rho, depths, rotation_center, unbounded_symmetry,
                                   progress)
    cpt = bem._capytaine()
    gs = _Solver(cpt, cache_dir)
    with Task(progress, f"depth study: {len(depths)} depths", total=2 * len(depths)) as tracker:
        results = tuple(_near_surface(gs, mesh, rho, d, rotation_center, (), reference,
                                      warnings, tracker) for d in depths)
    converged = None
    for r in reversed(results):
        if not _within(r, tolerance):
            break
        converged = r.depth
    return DepthStudy(tuple(depths), float(tolerance), results, converged)
