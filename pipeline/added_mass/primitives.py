"""A first-guess 6×6 added mass from primitives (the idea of MIT's AMASS applet, seed 002
Fig. 12): spheres, prolate spheroids and circular cylinders, each placed and oriented in
Fossen body axes, moved to the reference point with A' = H(r)ᵀ·A·H(r) (Fossen 2021
eq. 7.18) and summed.

Per part, about its own centre, with the axis of symmetry as local x:

* sphere of radius r: A11 = A22 = A33 = ⅔πρr³ (Lamb 1932 §92), no rotational terms;
* prolate spheroid with semi-axes a > b: Lamb's k₁, k₂, k′ (Lamb 1932 §373; Fossen 2021
  §6.4.3, MSS ``spheroid``): A11 = k₁m, A22 = A33 = k₂m, A55 = A66 = k′I_y with m = ⁴⁄₃πρab²
  and I_y = m(a² + b²)/5; A44 = 0;
* circular cylinder of radius r and length L, strip theory: πρr² per unit length across the
  axis, so A22 = A33 = πρr²L and A55 = A66 = πρr²L³/12; axial added mass A11 and the end
  effects (which lower the cross-flow value of a short cylinder) are neglected.

Boxes and plates are not offered: the published 3D block coefficients (DNV-RP-C205 App. D)
cover square sections moving along one axis only, too little for a full 6×6 block.
Interaction between parts is neglected: a part shields its neighbours, so the sum tends to
overestimate where parts are close.

SHAPES.yaml::

    auvmodel_primitives: 1
    rho: 1025.0                  # kg/m^3
    parts:                       # centre [m]: Fossen body axes, relative to the reference point
      - {name: hull, type: spheroid, centre: [0, 0, 0], axis: x, half_length: 0.8, radius: 0.1}
      - {name: float, type: sphere, centre: [0.2, 0, -0.3], radius: 0.1}
      - {name: bar, type: cylinder, centre: [0, 0, 0.1], axis: y, radius: 0.02, length: 0.5}
"""
from __future__ import annotations

import itertools
import warnings
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from auvmodel.parsers import schema
from auvmodel.parsers.errors import AssumptionWarning
from auvmodel.parsers.yamlfile import load

from auvmodel.pipeline.vehicle.matrix_checks import definiteness, transfer
from auvmodel.pipeline.added_mass.mesh_shapes import lamb_spheroid

TYPES = ("sphere", "spheroid", "cylinder")
TOP_KEYS = {"auvmodel_primitives", "rho", "parts", "reference_point", "vehicle"}
PART_KEYS = {"sphere": {"radius"}, "spheroid": {"half_length", "radius"},
             "cylinder": {"radius", "length"}}
COMMON_KEYS = {"name", "type", "centre", "axis"}
# proper rotations taking the local symmetry axis (local x) to a body axis
AXES = {"x": np.eye(3),
        "y": np.array([[0.0, -1.0, 0.0], [1.0, 0.0, 0.0], [0.0, 0.0, 1.0]]),
        "z": np.array([[0.0, 0.0, -1.0], [0.0, 1.0, 0.0], [1.0, 0.0, 0.0]])}

STATEMENTS = (
    "interaction between parts neglected (each part in unbounded fluid; the sum tends to "
    "overestimate where parts shield each other)",
    "cylinders: strip theory, pi*rho*r^2 per unit length across the axis; axial added mass "
    "and end effects neglected",
    "spheroids: Lamb's k1, k2, k' (Lamb 1932 section 373; Fossen 2021 section 6.4.3)",
    "spheres: 2/3*pi*rho*r^3 in each translation, no rotational added mass",
    "boxes and plates not offered: DNV-RP-C205 block coefficients cover one direction of "
    "square sections only",
    "each part moved to the reference point with H(r)^T A H(r) (Fossen 2021 eq. 7.18)",
)
# which statement is about what: a statement is made (and warned) only when its subject is
# in the file; ``None`` marks a statement of method, recorded but not warned about
_ABOUT = {STATEMENTS[0]: "several parts", STATEMENTS[1]: "cylinder", STATEMENTS[2]: None,
          STATEMENTS[3]: "sphere", STATEMENTS[4]: "never", STATEMENTS[5]: None}
_SUBJECT = {STATEMENTS[2]: "spheroid", STATEMENTS[5]: "several parts"}


def statements_for(kinds: list[str]) -> tuple[str, ...]:
    """The statements that concern the parts present (kinds: one entry per part)."""
    present = set(kinds) | ({"several parts"} if len(kinds) > 1 else set())
    return tuple(st for st in STATEMENTS
                 if (_ABOUT[st] or _SUBJECT.get(st)) in present)


def assumptions_for(kinds: list[str]) -> tuple[str, ...]:
    """The statements that are assumptions (neglected terms) about the parts present: the
    ones a user is warned about."""
    return tuple(st for st in statements_for(kinds) if _ABOUT[st] is not None)


@dataclass(frozen=True, eq=False)
class Part:
    name: str
    type: str
    centre: np.ndarray            # [m], body axes, relative to the reference point
    axis: str
    dimensions: dict
    local: np.ndarray             # 6×6 about the part's centre, body axes
    at_reference: np.ndarray      # 6×6 about the reference point

    def __post_init__(self):
        for key in ("centre", "local", "at_reference"):
            a = np.array(getattr(self, key), float)
            a.setflags(write=False)
            object.__setattr__(self, key, a)

    def as_block(self) -> dict:
        return {"name": self.name, "type": self.type, "centre": self.centre.tolist(),
                "axis": self.axis, "dimensions": dict(self.dimensions),
                "about_centre": self.local.tolist(), "about_reference": self.at_reference.tolist()}


@dataclass(frozen=True, eq=False)
class PrimitivesEstimate:
    rho: float
    matrix: np.ndarray            # 6×6, positive, Fossen body axes, about the reference point
    parts: tuple[Part, ...]
    statements: tuple[str, ...] = STATEMENTS
    warnings: tuple[str, ...] = field(default_factory=tuple)
    path: str | None = None

    def __post_init__(self):
        a = np.array(self.matrix, float)
        a.setflags(write=False)
        object.__setattr__(self, "matrix", a)

    def isclose(self, other: "PrimitivesEstimate", rtol=1e-9, atol=1e-12) -> bool:
        return bool(np.allclose(self.matrix, other.matrix, rtol=rtol, atol=atol))

    def as_block(self) -> dict:
        eig = definiteness(self.matrix)
        return {"kind": "primitives", "file": self.path, "rho": self.rho,
                "conventions": {"frame": "Fossen body axes (x fwd, y stbd, z down)",
                                "reference_point": "origin of the part centres",
                                "added_mass": "positive", "units": "SI"},
                "matrix": self.matrix.tolist(),
                "parts": [p.as_block() for p in self.parts],
                "checks": {"eigenvalues": eig.eigenvalues.tolist(),
                           "positive_definite": eig.positive_definite},
                "statements": list(self.statements), "warnings": list(self.warnings)}

    def as_source(self, name: str = "primitives"):
        """The estimate as an added-mass source, for the usual source comparison."""
        from auvmodel.pipeline.added_mass.sources import AddedMassSource
        return AddedMassSource(name, self.matrix, self.as_block(), self.assumptions)

    @property
    def assumptions(self) -> tuple[str, ...]:
        """The neglected terms that concern the parts present (warned about)."""
        return assumptions_for([p.type for p in self.parts])

    def at_density(self, rho: float) -> "PrimitivesEstimate":
        """The same shapes in a fluid of density ``rho``: every entry is ρ times a geometric
        factor, so the matrix scales by ρ/ρ_file exactly."""
        k = rho / self.rho
        parts = tuple(Part(p.name, p.type, p.centre, p.axis, p.dimensions, p.local * k,
                           p.at_reference * k) for p in self.parts)
        return PrimitivesEstimate(float(rho), self.matrix * k, parts, self.statements,
                                  self.warnings, self.path)


def local_matrix(kind: str, dims: dict, rho: float) -> np.ndarray:
    """6×6 added mass of one part about its centre, symmetry axis along local x."""
    a = np.zeros((6, 6))
    if kind == "sphere":
        a[0, 0] = a[1, 1] = a[2, 2] = 2.0 / 3.0 * np.pi * rho * dims["radius"] ** 3
    elif kind == "spheroid":
        lamb = lamb_spheroid(dims["half_length"], dims["radius"], rho)
        a[0, 0] = lamb["A11"]
        a[1, 1] = a[2, 2] = lamb["A22"]
        a[4, 4] = a[5, 5] = lamb["A55"]
    elif kind == "cylinder":
        per_length = np.pi * rho * dims["radius"] ** 2
        a[1, 1] = a[2, 2] = per_length * dims["length"]
        a[4, 4] = a[5, 5] = per_length * dims["length"] ** 3 / 12.0
    else:
        raise ValueError(f"unknown primitive {kind!r}")
    return a


def _inside(kind: str, dims: dict, pts: np.ndarray) -> np.ndarray:
    """Which local-frame points lie inside the part."""
    x, rr = pts[:, 0], np.hypot(pts[:, 1], pts[:, 2])
    if kind == "sphere":
        return np.linalg.norm(pts, axis=1) < dims["radius"]
    if kind == "spheroid":
        return (x / dims["half_length"]) ** 2 + (rr / dims["radius"]) ** 2 < 1.0
    return (np.abs(x) < dims["length"] / 2) & (rr < dims["radius"])


def _samples(kind: str, dims: dict, n: int = 11) -> np.ndarray:
    r = dims["radius"]
    along = {"sphere": r, "spheroid": dims.get("half_length"),
             "cylinder": dims.get("length", 0.0) / 2}[kind]
    half = (along, r, r)
    g = [np.linspace(-h, h, n) * 0.999 for h in half]
    pts = np.array(list(itertools.product(*g)))
    return pts[_inside(kind, dims, pts)]


def _overlaps(parts: list[tuple[str, dict, np.ndarray, np.ndarray, str]]) -> list[str]:
    """Pairs of parts sharing volume, found by sampling each part's interior."""
    found = []
    for (ni, ki, di, ci, ri), (nj, kj, dj, cj, rj) in itertools.combinations(parts, 2):
        body = _samples(ki, di) @ ri.T + ci            # points of part i, body axes
        local_j = (body - cj) @ rj                      # into part j's frame
        if np.any(_inside(kj, dj, local_j)):
            found.append(f"parts '{ni}' and '{nj}' overlap: the shared volume is counted "
                         f"twice and interaction is neglected")
    return found


def estimate(parts: list[dict], rho: float, path: str | None = None) -> PrimitivesEstimate:
    """Sum the parts (each {type, centre, axis, dimensions...}, already checked)."""
    out, geo, notes = [], [], []
    for i, p in enumerate(parts):
        kind = p["type"]
        dims = {k: float(p[k]) for k in PART_KEYS[kind]}
        axis = p.get("axis", "x")
        rot = AXES[axis]
        t = np.zeros((6, 6))
        t[:3, :3] = t[3:, 3:] = rot
        local = t @ local_matrix(kind, dims, rho) @ t.T
        centre = np.asarray(p.get("centre", (0.0, 0.0, 0.0)), float)
        name = str(p.get("name", f"part{i + 1}"))
        out.append(Part(name, kind, centre, axis, dims, local, transfer(local, centre)))
        geo.append((name, kind, dims, centre, rot))
    for msg in _overlaps(geo):
        notes.append(msg)
        warnings.warn(msg, AssumptionWarning, stacklevel=2)
    total = sum((p.at_reference for p in out), np.zeros((6, 6)))
    kinds = [p.type for p in out]
    return PrimitivesEstimate(float(rho), total, tuple(out), statements_for(kinds),
                              tuple(notes), path)


def primitives_added_mass(path: str | Path, text: str | None = None) -> PrimitivesEstimate:
    """Read SHAPES.yaml (see module text) and build the first-guess added mass.

    Returns the 6×6 matrix (positive, Fossen body axes, about the reference point [SI]),
    per-part contributions and the statements of what was neglected.  Errors name
    ``path:line``; overlapping parts warn :class:`AssumptionWarning`.
    """
    doc = load(path, text)
    schema.version(doc, "auvmodel_primitives")
    data = schema.mapping(doc, doc.data, allowed=TOP_KEYS)
    if "rho" not in data:
        raise doc.error("the key 'rho' is missing", hint="give the fluid density [kg/m^3]")
    rho = schema.number(doc, data["rho"], "rho", positive=True)
    raw = data.get("parts")
    if not isinstance(raw, list) or not raw:
        raise doc.error("'parts' must be a non-empty list", "parts",
                        hint="list the spheres, spheroids and cylinders")
    parts = []
    for i, p in enumerate(raw):
        where = ("parts", i)
        schema.mapping(doc, p, *where)
        kind = p.get("type")
        if kind == "box":
            raise doc.error("boxes are not supported", *where, "type",
                            hint="published block coefficients (DNV-RP-C205) cover too few "
                                 "directions; approximate it by a spheroid or cylinder")
        if kind not in TYPES:
            raise doc.error(f"unknown primitive type {kind!r}", *where, "type",
                            hint=f"use one of {', '.join(TYPES)}")
        allowed = COMMON_KEYS | PART_KEYS[kind]
        schema.mapping(doc, p, *where, allowed=allowed)
        for key in sorted(PART_KEYS[kind]):
            if key not in p:
                raise doc.error(f"a {kind} needs '{key}' [m]", *where)
            schema.number(doc, p[key], *where, key, positive=True)
        centre = p.get("centre", [0.0, 0.0, 0.0])
        if not isinstance(centre, list) or len(centre) != 3:
            raise doc.error("'centre' must be three numbers [m]", *where, "centre")
        for k in range(3):
            schema.number(doc, centre[k], *where, "centre", k)
        axis = p.get("axis", "x")
        if kind != "sphere" and "axis" not in p:
            raise doc.error(f"a {kind} needs 'axis'", *where,
                            hint="the body axis its length lies along: x, y or z")
        if axis not in AXES:
            raise doc.error(f"axis {axis!r} is not x, y or z", *where, "axis")
        if kind == "spheroid" and not p["half_length"] > p["radius"]:
            raise doc.error("a spheroid needs half_length > radius (prolate)", *where,
                            "half_length", hint="use a sphere when they are equal")
        parts.append({**p, "centre": [float(c) for c in centre], "axis": axis})
    return estimate(parts, rho, str(path))
