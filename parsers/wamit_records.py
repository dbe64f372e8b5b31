"""Records of a WAMIT run: the coefficients per frequency, the ``.out`` summary, the
low-order panel geometry (shared reference ``wamit.md`` §2).

:class:`HydroCoefficients` holds the added mass and radiation damping of every period a
``.1`` file (or the ``.out`` tables) gives, nondimensional as written or in SI after
:meth:`~HydroCoefficients.dimensional`; one period is a :class:`Block`, one matrix taken out
of it a :class:`~.matrix.Matrix6`.  The scaling table, frames and sign forms are
:mod:`.matrix`.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field, replace
from typing import Literal, Mapping

import numpy as np

from .errors import ConventionError, ParseError
from .matrix import (ADDED_MASS, NONDIMENSIONAL, RADIATION_DAMPING, SI, WAMIT_ORIGIN, WAMIT_ZUP,
                     Matrix6, Quantity, check_positive, dof_labels, scale)
from .records import frozen_array


@dataclass(frozen=True, eq=False)
class Block:
    """The coefficients of one WAMIT period: A, and B for wave frequencies.

    ``omega`` [rad/s]: 0.0 for the zero-frequency limit (PER = -1), ``inf`` for the
    infinite-frequency limit (PER = 0).  ``b`` is None where the file wrote no damping.
    """
    omega: float
    a: np.ndarray
    b: np.ndarray | None
    present: np.ndarray
    lines: np.ndarray

    def __post_init__(self):
        object.__setattr__(self, "a", frozen_array(self.a))
        if self.b is not None:
            object.__setattr__(self, "b", frozen_array(self.b))
        object.__setattr__(self, "present", frozen_array(self.present, bool))
        object.__setattr__(self, "lines", frozen_array(self.lines, np.int64))

    @property
    def kind(self) -> Literal["zero", "infinite", "wave"]:
        return "zero" if self.omega == 0.0 else "infinite" if math.isinf(self.omega) else "wave"

    @property
    def period(self) -> float:
        """[s]; inf at the zero-frequency limit, 0 at the infinite-frequency limit."""
        return math.inf if self.omega == 0.0 else 2.0 * math.pi / self.omega

    @property
    def first_line(self) -> int:
        written = self.lines[self.lines > 0]
        return int(written.min()) if written.size else 0

    def label(self) -> str:
        return {"zero": "PER = -1 (zero-frequency limit)",
                "infinite": "PER = 0 (infinite-frequency limit)"}.get(
            self.kind, f"omega = {self.omega:.6g} rad/s (PER = {self.period:.6g} s)")

    def isclose(self, other: "Block", rtol: float = 1e-9, atol: float = 0.0) -> bool:
        if (self.b is None) != (other.b is None) or not np.array_equal(self.present,
                                                                      other.present):
            return False
        ok = math.isclose(self.omega, other.omega, rel_tol=rtol) and np.allclose(
            self.a, other.a, rtol=rtol, atol=atol)
        return bool(ok and (self.b is None or np.allclose(self.b, other.b, rtol=rtol,
                                                           atol=atol)))


@dataclass(frozen=True, eq=False)
class HydroCoefficients:
    """Added mass and radiation damping of a WAMIT ``.1`` file (or ``.out`` tables).

    ``units`` is ``nondimensional`` as the file wrote it (Abar = A / rho L^k, Bbar =
    B / rho omega L^k), or ``SI`` after :meth:`dimensional`, which records ``rho``
    [kg/m^3] and ``length`` = ULEN [m].  ``blocks`` are the wave frequencies, ascending
    omega, whatever order the file used.  Axes and origin: :data:`WAMIT_ZUP`,
    :data:`WAMIT_ORIGIN`.
    """
    path: str
    format: str
    n_dof: int
    units: str
    zero: Block | None
    infinite: Block | None
    blocks: tuple[Block, ...]
    rho: float | None = None
    length: float | None = None
    frame: str = WAMIT_ZUP
    reference_point: str = WAMIT_ORIGIN
    column1: Literal["period", "frequency"] = "period"
    header: str | None = None
    provenance: Mapping[str, str] = field(default_factory=dict)

    def __post_init__(self):
        object.__setattr__(self, "blocks", tuple(sorted(self.blocks, key=lambda b: b.omega)))
        object.__setattr__(self, "provenance", dict(self.provenance))

    @property
    def n_bodies(self) -> int:
        return self.n_dof // 6

    @property
    def dofs(self) -> tuple[str, ...]:
        return dof_labels(self.n_dof)

    @property
    def omegas(self) -> np.ndarray:
        """[rad/s] of the wave-frequency blocks, ascending."""
        return frozen_array([b.omega for b in self.blocks])

    @property
    def periods(self) -> np.ndarray:
        """[s] of the wave-frequency blocks (descending, as omega ascends)."""
        return frozen_array([b.period for b in self.blocks])

    def all_blocks(self) -> tuple[Block, ...]:
        return tuple(b for b in (self.zero, self.infinite) if b is not None) + self.blocks

    def block(self, at: Literal["zero", "infinite"] | float) -> Block:
        """The block at a limit (``"zero"``, ``"infinite"``) or at omega [rad/s] (rtol 1e-9)."""
        if at in ("zero", "infinite"):
            found = self.zero if at == "zero" else self.infinite
        else:
            found = next((b for b in self.blocks if math.isclose(b.omega, float(at),
                                                                 rel_tol=1e-9)), None)
        if found is None:
            have = [b.label() for b in self.all_blocks()]
            more = " …" if len(have) > 6 else ""
            raise ParseError(f"no block at {at!r} in this file", self.path,
                             hint=f"the file has {', '.join(have[:6])}{more}")
        return found

    def _matrix(self, block: Block, quantity: Quantity, values) -> Matrix6:
        return Matrix6(values, quantity, self.frame, self.reference_point, self.units,
                       self.path, self.format, block.lines, block.present, block.omega,
                       provenance=self.provenance)

    def added_mass(self, at: Literal["zero", "infinite"] | float = "infinite") -> Matrix6:
        """The added-mass matrix at a limit or at omega [rad/s]."""
        block = self.block(at)
        return self._matrix(block, ADDED_MASS, block.a)

    def damping(self, at: float) -> Matrix6:
        """The radiation-damping matrix at omega [rad/s]."""
        block = self.block(at)
        if block.b is None:
            raise ParseError(f"the {block.label()} block has no damping", self.path,
                             block.first_line, hint="damping exists at wave frequencies only")
        return self._matrix(block, RADIATION_DAMPING, block.b)

    def _rescaled(self, rho: float, length: float, inverse: bool) -> tuple[Block, ...]:
        out = []
        for blk in self.all_blocks():
            fa = scale(ADDED_MASS, self.n_dof, rho, length)
            b = None
            if blk.b is not None and blk.kind == "wave":
                fb = scale(RADIATION_DAMPING, self.n_dof, rho, length, blk.omega)
                b = blk.b / fb if inverse else blk.b * fb
            elif blk.b is not None and inverse:
                b = blk.b
            out.append(Block(blk.omega, blk.a / fa if inverse else blk.a * fa, b,
                             blk.present, blk.lines))
        return tuple(out)

    def _with_blocks(self, blocks: tuple[Block, ...], **changes) -> "HydroCoefficients":
        zero = next((b for b in blocks if b.kind == "zero"), None)
        inf = next((b for b in blocks if b.kind == "infinite"), None)
        waves = tuple(b for b in blocks if b.kind == "wave")
        return replace(self, zero=zero, infinite=inf, blocks=waves, **changes)

    def dimensional(self, rho: float | None, length: float | None,
                    provenance: Mapping[str, str] | None = None) -> "HydroCoefficients":
        """SI coefficients: A = rho L^k Abar [kg, kg.m, kg.m^2], B = rho omega L^k Bbar
        [kg/s, kg.m/s, kg.m^2/s] (WAMIT manual Ch. 3; k from :data:`SCALING`).

        ``rho`` [kg/m^3] and ``length`` = ULEN [m] have no default.  Damping written at
        the limits (a rare fifth column) is dropped: B is 0 at both limits.
        """
        if self.units != NONDIMENSIONAL:
            raise ConventionError("the coefficients are already dimensional", self.path,
                                  hint="call dimensional() on the file's own record")
        if rho is None:
            raise ConventionError(
                "the water density rho is unknown: WAMIT numeric files are nondimensional "
                "(A / rho L^k) and do not contain it", self.path,
                hint="give it (rho=1025 [kg/m^3], CLI --rho 1025) or pass the run's .out "
                     "(out=RUN.out) when it prints 'Water density'")
        if length is None:
            raise ConventionError(
                "the length scale ULEN is unknown: WAMIT numeric files do not contain it",
                self.path, hint="give it (length=1.0 [m], CLI --length) or pass the run's "
                                ".out (out=RUN.out, 'Length scale:') or .gdf (gdf=BODY.gdf)")
        rho = check_positive(rho, "rho", self.path, "give the water density in kg/m^3")
        length = check_positive(length, "length (ULEN)", self.path, "give ULEN in metres")
        prov = dict(self.provenance) | dict(provenance or {})
        return self._with_blocks(self._rescaled(rho, length, False), units=SI, rho=rho,
                                 length=length, provenance=prov)

    def nondimensional(self) -> "HydroCoefficients":
        """The inverse of :meth:`dimensional`, with the rho and L it recorded."""
        if self.units == NONDIMENSIONAL:
            return self
        return self._with_blocks(self._rescaled(self.rho, self.length, True),
                                 units=NONDIMENSIONAL, rho=None, length=None)

    def isclose(self, other: "HydroCoefficients", rtol: float = 1e-9,
                atol: float = 0.0) -> bool:
        """Same conventions, same blocks and numerically equal coefficients."""
        mine, theirs = self.all_blocks(), other.all_blocks()
        same = (self.n_dof, self.units, self.frame, self.reference_point) == (
            other.n_dof, other.units, other.frame, other.reference_point)
        return same and len(mine) == len(theirs) and all(
            a.kind == b.kind and a.isclose(b, rtol, atol) for a, b in zip(mine, theirs))

    @classmethod
    def from_arrays(cls, *, zero=None, infinite=None, omegas=(), a=(), b=(),
                    units: str = SI, rho: float | None = None, length: float | None = None,
                    present=None, path: str = "<arrays>", format: str = "arrays",
                    frame: str = WAMIT_ZUP, reference_point: str = WAMIT_ORIGIN,
                    ) -> "HydroCoefficients":
        """Coefficients from arrays (e.g. a BEM run), for :func:`~.wamit.format_wamit_1`.

        ``zero``/``infinite``: n x n added mass at the limits; ``omegas`` [rad/s] with
        ``a`` and ``b`` of shape (len(omegas), n, n); ``present``: n x n mask of the
        entries a file would write (default all).
        """
        arrays = [m for m in (zero, infinite) if m is not None] + list(a)
        if not arrays:
            raise ValueError("no coefficients given")
        n = np.asarray(arrays[0]).shape[0]
        mask = np.ones((n, n), bool) if present is None else np.asarray(present, bool)
        none = np.zeros((n, n), np.int64)
        blocks = [Block(0.0, zero, None, mask, none)] if zero is not None else []
        if infinite is not None:
            blocks.append(Block(math.inf, infinite, None, mask, none))
        blocks += [Block(float(w), aw, bw, mask, none) for w, aw, bw in zip(omegas, a, b)]
        rec = cls(path, format, n, NONDIMENSIONAL, None, None, (), frame=frame,
                  reference_point=reference_point)
        rec = rec._with_blocks(tuple(blocks), units=units, rho=rho, length=length)
        if units == SI:
            check_positive(rho, "rho", path, "give the density used for the SI values")
            check_positive(length, "length", path, "give the length scale ULEN in metres")
        return rec


@dataclass(frozen=True, eq=False)
class WamitRun:
    """What a WAMIT ``.out`` says about its run (shared reference ``wamit.md`` §2.4).

    Lengths are in metres (converted with the unit GRAV implies); ``depth`` [m] is inf for
    infinite depth; ``rho`` [kg/m^3] is None when the ``.out`` does not print it.  Per body:
    ``xbody`` (XBODY, YBODY, ZBODY [m], PHIBODY [deg]), ``volumes`` (VOLX, VOLY, VOLZ)
    [m^3], ``buoyancy_centre`` and ``gravity_centre`` [m, body axes], ``restoring``: the
    nondimensional C(i, j) printed, keyed by 1-based (i, j).  ``coefficients``: the
    added-mass and damping tables, nondimensional.  ``lines``: file line of each scalar.
    """
    path: str
    version: str | None
    method: str | None
    gdf_files: tuple[str, ...]
    gravity: float | None
    length: float | None
    length_unit: str | None
    depth: float | None
    rho: float | None
    symmetry: tuple[str, ...]
    xbody: tuple[tuple[float, ...], ...]
    volumes: tuple[tuple[float, ...], ...]
    buoyancy_centre: tuple[tuple[float, ...], ...]
    gravity_centre: tuple[tuple[float, ...], ...]
    restoring: tuple[Mapping[tuple[int, int], float], ...]
    coefficients: HydroCoefficients | None
    lines: Mapping[str, int] = field(default_factory=dict)
    format: str = "wamit-out"

    @property
    def n_bodies(self) -> int | None:
        return len(self.gdf_files) or len(self.xbody) or None


@dataclass(frozen=True, eq=False)
class PanelMesh:
    """Low-order WAMIT geometry: quadrilateral panels, a triangle repeats a vertex.

    ``vertices`` (n, 4, 3) [m], WAMIT body axes (z up, relative to XBODY), numbered
    counter-clockwise seen from the fluid, so (v3 - v1) x (v4 - v2) points into the fluid
    (WAMIT manual Ch. 3; checked against ``tanker.out`` volumes).  ``isx``/``isy`` = 1: the
    x = 0 / y = 0 plane is a symmetry plane and only x >= 0 / y >= 0 is described.
    ``ulen`` [m], ``gravity`` [m/s^2]; ``length_unit``: the unit the file's numbers are in.
    ``lines``: file line where each panel starts.
    """
    path: str
    header: str
    ulen: float
    gravity: float
    length_unit: str
    isx: int
    isy: int
    vertices: np.ndarray
    lines: np.ndarray
    format: str = "wamit-gdf"

    def __post_init__(self):
        object.__setattr__(self, "vertices", frozen_array(self.vertices).reshape(-1, 4, 3))
        object.__setattr__(self, "lines", frozen_array(self.lines, np.int64))

    @property
    def n_panels(self) -> int:
        return self.vertices.shape[0]

    @property
    def triangles(self) -> np.ndarray:
        """Mask of the panels with a repeated vertex."""
        v = self.vertices
        return np.any([np.all(v[:, k] == v[:, (k + 1) % 4], axis=1) for k in range(4)], axis=0)

    def full(self) -> "PanelMesh":
        """The whole body: mirrored about the symmetry planes, vertex order reversed."""
        v, lines = self.vertices, self.lines
        for flag, sign in ((self.isx, (-1.0, 1.0, 1.0)), (self.isy, (1.0, -1.0, 1.0))):
            if flag:
                v = np.concatenate([v, v[:, ::-1] * np.array(sign)])
                lines = np.concatenate([lines, lines])
        return replace(self, isx=0, isy=0, vertices=v, lines=lines)

    def in_plane(self, z: float, tol: float = 1e-6) -> np.ndarray:
        """Mask of the panels lying in the plane z [m] (interior free-surface "lid" panels
        of an IRR = 1 run lie in the waterplane; exclude them from the wetted surface)."""
        return np.all(np.abs(self.vertices[:, :, 2] - z) <= tol, axis=1)

    def without(self, mask) -> "PanelMesh":
        keep = ~np.asarray(mask, bool)
        return replace(self, vertices=self.vertices[keep], lines=self.lines[keep])

    def _triangles(self):
        v = self.full().vertices
        for a, b, c in ((0, 1, 2), (0, 2, 3)):          # exact for flat triangles
            yield (0.5 * np.cross(v[:, b] - v[:, a], v[:, c] - v[:, a]),
                   (v[:, a] + v[:, b] + v[:, c]) / 3.0)

    def volumes(self, waterline_z: float = 0.0) -> tuple[float, float, float]:
        """(VOLX, VOLY, VOLZ) [m^3] of the whole body by the divergence theorem, the surface
        closed by the plane z = ``waterline_z`` [m] (WAMIT ``.out`` "Volumes")."""
        tot = np.zeros(3)
        for s, c in self._triangles():
            tot += (np.sum(s[:, 0] * c[:, 0]), np.sum(s[:, 1] * c[:, 1]),
                    np.sum(s[:, 2] * (c[:, 2] - waterline_z)))
        return tuple(float(x) for x in tot)

    def isclose(self, other: "PanelMesh", rtol: float = 1e-9, atol: float = 0.0) -> bool:
        """Same symmetry flags and numerically equal vertices [m]."""
        return bool((self.isx, self.isy) == (other.isx, other.isy)
                    and self.vertices.shape == other.vertices.shape
                    and np.allclose(self.vertices, other.vertices, rtol=rtol, atol=atol))

    def waterplane_area(self) -> float:
        """[m^2] of the whole body: minus the z component of the wetted area vector."""
        return float(-sum(np.sum(s[:, 2]) for s, _ in self._triangles()))
