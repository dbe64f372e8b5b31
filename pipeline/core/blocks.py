"""Typed sections of the vehicle spec: frozen records with ``from_block()`` / ``to_block()``.

On disk the spec is plain YAML; in code each owned section is one of these records.  A
record validates its block when it is built (``from_block``: every number finite, every
matrix 6×6, every owner named, errors with the spec's ``path:line``), and gives back the
same plain mapping (``to_block``: every key, in its order, so ``load(dump(spec))`` and
``diff`` are unchanged).  Keys a record does not type are kept verbatim in ``raw``: the
typed fields are what the rest of the program relies on, ``raw`` is what it must not lose.

Sections and where they live in the spec:

===========================  ====================================  =========================
record                       spec path                             written by (owner)
===========================  ====================================  =========================
``DampingSource``            ``damping.<dof>.sources.<name>``      fit-damping, experiment,
                                                                   cfd pmm
``DampingEntry``             ``damping.<dof>``                     derived: the merge
``AddedMassSource``          ``added_mass.sources.<name>``         added-mass, cfd pmm
``AddedMassExperiment``      ``added_mass.experiments.<name>``     experiment (decay)
``AddedMassBlock``           ``added_mass``                        derived: the mean matrix
``RigidBodyBlock``           ``rigid_body``                        rigid-body
``CompensatorBlock``         ``compensator.<dof>``                 compensate
``DampingMatrixSource``      ``damping_matrix.sources.<name>``     cfd steady, import, build
``DampingMatrixBlock``       ``damping_matrix``                    derived: the coupling mean
``ActuatorsBlock``           ``actuators``                         thrusters, build
``InputRecord``              ``…inputs[i]`` of any source          the source's owner
===========================  ====================================  =========================
"""
from __future__ import annotations

import copy
import math
from dataclasses import dataclass, field
from types import MappingProxyType
from typing import Any, ClassVar, Mapping

from auvmodel.parsers.errors import SpecError
from auvmodel.parsers.records import DOFS, ROTATIONAL
from auvmodel.parsers.schema import short
from auvmodel.parsers.yamlfile import Located


UNITS = {
    "translational": {"linear": "N s/m", "quadratic": "N s^2/m^2"},
    "rotational": {"linear": "N m s/rad", "quadratic": "N m s^2/rad^2"},
}


def empty_damping_entry(dof: str) -> dict:
    """A DOF's damping entry before its first source: the merge fills nominal and margin."""
    return {"nominal": None,
            "units": dict(UNITS["rotational" if dof in ROTATIONAL else "translational"]),
            "margin": None, "weights": {}, "sources": {}}


class Where:
    """Where a block sits: the loaded document (for its lines) and the key path into it."""

    def __init__(self, doc: Located | None = None, keys: tuple = ()):
        self.doc, self.keys = doc, tuple(keys)

    def __truediv__(self, key) -> "Where":
        return Where(self.doc, self.keys + (key,))

    @property
    def dotted(self) -> str:
        return ".".join(map(str, self.keys)) or "the spec"

    def error(self, message: str, hint: str | None = None) -> SpecError:
        if self.doc is None:
            return SpecError(f"{self.dotted}: {message}", hint=hint)
        return self.doc.error(f"{self.dotted}: {message}", *self.keys, hint=hint, cls=SpecError)


def _mapping(w: Where, v) -> Mapping:
    if not isinstance(v, Mapping):
        raise w.error(f"must be a mapping, not {type(v).__name__}")
    return v


def _number(w: Where, v, *, optional=False, nonnegative=False, positive=False) -> float | None:
    if v is None and optional:
        return None
    if isinstance(v, bool) or not isinstance(v, (int, float)) or not math.isfinite(v):
        raise w.error(f"must be a finite number, not {short(v)}")
    if positive and v <= 0:
        raise w.error(f"must be positive, not {short(v)}")
    if nonnegative and v < 0:
        raise w.error(f"must be a non-negative number, not {short(v)}")
    return float(v)


def _text(w: Where, v, *, optional=False) -> str | None:
    if v is None and optional:
        return None
    if not isinstance(v, str) or not v:
        raise w.error(f"must be a non-empty text, not {short(v)}")
    return v


def _vector(w: Where, v, n: int, *, optional=False) -> tuple[float, ...] | None:
    if v is None and optional:
        return None
    if not isinstance(v, (list, tuple)) or len(v) != n:
        raise w.error(f"must be a list of {n} numbers, not {short(v)}")
    return tuple(_number(w / i, x) for i, x in enumerate(v))


def _matrix(w: Where, v, n: int, *, optional=False) -> tuple[tuple[float, ...], ...] | None:
    if v is None and optional:
        return None
    if not isinstance(v, (list, tuple)) or len(v) != n:
        raise w.error(f"must be a {n}x{n} matrix (a list of {n} rows)")
    return tuple(_vector(w / i, row, n) for i, row in enumerate(v))


def _owner(w: Where, raw: Mapping) -> str:
    if "owner" not in raw:
        raise w.error("needs an 'owner' (the command that wrote it)",
                      hint="write this block with an auvmodel command")
    return _text(w / "owner", raw["owner"])


@dataclass(frozen=True, eq=False)
class Block:
    """Base: the plain mapping (read-only view) plus the typed fields of a subclass."""
    raw: Mapping[str, Any] = field(repr=False)

    SECTION: ClassVar[str] = ""

    @classmethod
    def from_block(cls, data: Mapping, where: Where | None = None):
        where = where or Where(keys=tuple(cls.SECTION.split(".")))
        data = _mapping(where, data)
        return cls(raw=MappingProxyType(copy.deepcopy(dict(data))), **cls._typed(data, where))

    @classmethod
    def _typed(cls, data: Mapping, where: Where) -> dict:
        return {}

    def to_block(self) -> dict:
        """The plain mapping, every key in its order (a deep copy: safe to change)."""
        return copy.deepcopy(dict(self.raw))

    def isclose(self, other: "Block") -> bool:
        return type(self) is type(other) and self.to_block() == other.to_block()


@dataclass(frozen=True, eq=False)
class InputRecord(Block):
    """One input file of a block's provenance: path, content hash, how it was read."""
    path: str = ""
    sha256: str | None = None
    read_as: str | None = None
    SECTION: ClassVar[str] = "inputs"

    @classmethod
    def _typed(cls, d, w):
        return {"path": _text(w / "path", d.get("path")),
                "sha256": _text(w / "sha256", d.get("sha256"), optional=True),
                "read_as": d.get("read_as") if isinstance(d.get("read_as"), str) else None}


def _inputs(d: Mapping, w: Where) -> tuple[InputRecord, ...]:
    items = d.get("inputs") or []
    if not isinstance(items, list):
        raise (w / "inputs").error("must be a list of input records")
    return tuple(InputRecord.from_block(x, w / "inputs" / i) for i, x in enumerate(items))


def _directions(w: Where, dirs) -> None:
    """The per-direction fits of a source, as the damping report and merge read them."""
    if dirs is None:
        return
    for key, fit in _mapping(w, dirs).items():
        fw = w / key
        _mapping(fw, fit)
        for term in ("linear", "quadratic"):
            if term not in fit:
                raise fw.error(f"needs '{term}' (the direction's fit of that term)")
            tw = fw / term
            c = _mapping(tw, fit[term])
            _text(tw / "state", c.get("state"))
            for k in ("value", "unconstrained", "stderr"):
                _number(tw / k, c.get(k), optional=True)
            _vector(tw / "ci95", c.get("ci95"), 2, optional=True)
        for k in ("rmse", "rms"):
            _number(fw / k, fit.get(k), optional=True)
        if "n_points" in fit:
            for k in ("n_points", "n_observations", "p"):
                _number(fw / k, fit.get(k))
            for k in ("rmse", "rms"):                   # null when undefined, never absent
                if k not in fit:
                    raise fw.error(f"needs '{k}' beside n_points (null when undefined)")
            _vector(fw / "speed_range", fit.get("speed_range"), 2)
        points = fit.get("points")
        binned = fit.get("points_binned")
        if binned is not None:
            _mapping(fw / "points_binned", binned)
            _number(fw / "points_binned" / "rows", binned.get("rows"))
            points = binned.get("bins")
            pw = fw / "points_binned" / "bins"
        else:
            pw = fw / "points"
        if points is not None:
            if not isinstance(points, list):
                raise pw.error("must be a list of points")
            for i, pt in enumerate(points):
                _mapping(pw / i, pt)
                for k in ("speed", "residual"):
                    _number(pw / i / k, pt.get(k))


@dataclass(frozen=True, eq=False)
class DampingSource(Block):
    """One damping source of one DOF: its symmetric fit (positive D entries) and owner."""
    owner: str = ""
    kind: str | None = None
    linear: float = 0.0
    quadratic: float = 0.0
    rho: float | None = None
    informs: tuple[str, ...] = ("linear", "quadratic")
    inputs: tuple[InputRecord, ...] = ()
    SECTION: ClassVar[str] = "damping.<dof>.sources"

    @classmethod
    def _typed(cls, d, w):
        sym = _mapping(w / "symmetric", d.get("symmetric"))
        informs = tuple(sym.get("informs") or ("linear", "quadratic"))
        if not set(informs) <= {"linear", "quadratic"}:
            raise (w / "symmetric" / "informs").error("must name linear and/or quadratic")
        _directions(w / "directions", d.get("directions"))
        sw = w / "symmetric"                # what the merge reads beside the two values
        _vector(sw / "half_difference", sym.get("half_difference"), 2, optional=True)
        _vector(sw / "speed_range", sym.get("speed_range"), 2, optional=True)
        _number(sw / "rmse", sym.get("rmse"), optional=True)
        _number(w / "rmse", d.get("rmse"), optional=True)
        if sym.get("ci95") is not None:
            for term, pair in _mapping(sw / "ci95", sym["ci95"]).items():
                _vector(sw / "ci95" / term, pair, 2, optional=True)
        return {"owner": _owner(w, d), "kind": d.get("kind"),
                "linear": _number(w / "symmetric" / "linear", sym.get("linear"),
                                  nonnegative=True),
                "quadratic": _number(w / "symmetric" / "quadratic", sym.get("quadratic"),
                                     nonnegative=True),
                "rho": _number(w / "rho", d.get("rho"), optional=True, positive=True),
                "informs": informs, "inputs": _inputs(d, w)}


@dataclass(frozen=True, eq=False)
class DampingEntry(Block):
    """A DOF's damping: nominal and margins (derived by the merge) and its sources."""
    dof: str = ""
    nominal: tuple[float, float] | None = None
    sources: Mapping[str, DampingSource] = field(default_factory=dict)
    SECTION: ClassVar[str] = "damping.<dof>"

    @classmethod
    def _typed(cls, d, w):
        dof = w.keys[-1] if w.keys else None
        if dof not in DOFS:
            raise w.error(f"unknown DOF {dof!r}", hint=f"use one of {', '.join(DOFS)}")
        srcs = _mapping(w / "sources", d.get("sources"))
        nominal = d.get("nominal")
        if nominal is not None:
            nw = w / "nominal"
            _mapping(nw, nominal)
            nominal = (_number(nw / "linear", nominal.get("linear"), nonnegative=True),
                       _number(nw / "quadratic", nominal.get("quadratic"), nonnegative=True))
        margin = d.get("margin")
        if margin is not None:              # the plant reads each term's interval
            mw = w / "margin"
            _mapping(mw, margin)
            for term in ("linear", "quadratic"):
                if margin.get(term):
                    _mapping(mw / term, margin[term])
                    _vector(mw / term / "interval", margin[term].get("interval"), 2)
        return {"dof": dof, "nominal": nominal, "sources": MappingProxyType(
            {n: DampingSource.from_block(s, w / "sources" / n) for n, s in srcs.items()})}


@dataclass(frozen=True, eq=False)
class AddedMassSource(Block):
    """One 6×6 added-mass source (positive M_A, Fossen axes at the reference point)."""
    owner: str = ""
    kind: str | None = None
    matrix: tuple[tuple[float, ...], ...] = ()
    entries: tuple[tuple[int, int], ...] | None = None
    inputs: tuple[InputRecord, ...] = ()
    SECTION: ClassVar[str] = "added_mass.sources"

    @classmethod
    def _typed(cls, d, w):
        entries = d.get("entries")
        if entries is not None:
            if not isinstance(entries, list):
                raise (w / "entries").error("must be a list of 1-based [row, column] pairs")
            pairs = []
            for i, e in enumerate(entries):
                ij = _vector(w / "entries" / i, e, 2)
                if not all(float(x).is_integer() and 1 <= x <= 6 for x in ij):
                    raise (w / "entries" / i).error("must be a 1-based pair of DOF indices")
                pairs.append((int(ij[0]), int(ij[1])))
            entries = tuple(pairs)
        return {"owner": _owner(w, d), "kind": d.get("kind"),
                "matrix": _matrix(w / "matrix", d.get("matrix"), 6), "entries": entries,
                "inputs": _inputs(d, w)}


@dataclass(frozen=True, eq=False)
class AddedMassExperiment(Block):
    """A free-decay result for one DOF, kept beside the matrix and compared with it."""
    owner: str = ""
    dof: str | None = None
    SECTION: ClassVar[str] = "added_mass.experiments"

    @classmethod
    def _typed(cls, d, w):
        dof = d.get("dof")
        if dof is not None and dof not in DOFS:
            raise (w / "dof").error(f"unknown DOF {dof!r}", hint=f"use one of {', '.join(DOFS)}")
        return {"owner": _owner(w, d), "dof": dof}


@dataclass(frozen=True, eq=False)
class AddedMassBlock(Block):
    """The added-mass section: the merged matrix (derived), its sources and experiments."""
    matrix: tuple[tuple[float, ...], ...] | None = None
    sources: Mapping[str, AddedMassSource] = field(default_factory=dict)
    experiments: Mapping[str, AddedMassExperiment] = field(default_factory=dict)
    SECTION: ClassVar[str] = "added_mass"

    @classmethod
    def _typed(cls, d, w):
        srcs = _mapping(w / "sources", d.get("sources") or {})
        exps = _mapping(w / "experiments", d.get("experiments") or {})
        margin = d.get("margin")          # the plant reads its interval bounds
        if margin is not None:
            _mapping(w / "margin", margin)
            for bound in ("interval_low", "interval_high"):
                _matrix(w / "margin" / bound, margin.get(bound), 6, optional=True)
        return {"matrix": _matrix(w / "matrix", d.get("matrix"), 6, optional=True),
                "sources": MappingProxyType({n: AddedMassSource.from_block(
                    s, w / "sources" / n) for n, s in srcs.items()}),
                "experiments": MappingProxyType({n: AddedMassExperiment.from_block(
                    s, w / "experiments" / n) for n, s in exps.items()})}


@dataclass(frozen=True, eq=False)
class RigidBodyBlock(Block):
    """M_RB about the reference point, the CG, and (when known) the volume and the CB."""
    owner: str = ""
    mass: float = 0.0
    r_g: tuple[float, float, float] = (0.0, 0.0, 0.0)
    inertia_about_reference: tuple[tuple[float, ...], ...] = ()
    inertia_about_cg: tuple[tuple[float, ...], ...] | None = None
    mass_matrix: tuple[tuple[float, ...], ...] | None = None
    volume: float | None = None
    r_b: tuple[float, float, float] | None = None
    SECTION: ClassVar[str] = "rigid_body"

    @classmethod
    def _typed(cls, d, w):
        return {"owner": _owner(w, d),
                "mass": _number(w / "mass", d.get("mass"), positive=True),
                "r_g": _vector(w / "r_g", d.get("r_g"), 3),
                "inertia_about_reference": _matrix(w / "inertia_about_reference",
                                                   d.get("inertia_about_reference"), 3),
                # read by the exports and the report: checked here as the rest
                "inertia_about_cg": _matrix(w / "inertia_about_cg", d.get("inertia_about_cg"),
                                            3, optional=True),
                "mass_matrix": _matrix(w / "mass_matrix", d.get("mass_matrix"), 6,
                                       optional=True),
                "volume": _number(w / "volume", d.get("volume"), optional=True, positive=True),
                "r_b": _vector(w / "r_b", d.get("r_b"), 3, optional=True)}


@dataclass(frozen=True, eq=False)
class CompensatorBlock(Block):
    """A DOF's nonlinear damping compensator (seed 000 eq. 21–23) and its margins."""
    owner: str = ""
    d_la: float = 0.0
    speed_range: tuple[float, float] = (0.0, 0.0)
    SECTION: ClassVar[str] = "compensator"

    @classmethod
    def _typed(cls, d, w):
        return {"owner": _owner(w, d), "d_la": _number(w / "d_la", d.get("d_la")),
                "speed_range": _vector(w / "range", d.get("range"), 2)}


def _off_diagonal(w: Where, v) -> tuple[tuple[float, ...], ...] | None:
    m = _matrix(w, v, 6, optional=True)
    if m is not None and any(m[i][i] != 0 for i in range(6)):
        raise w.error("has a non-zero diagonal entry",
                      hint="a DOF's own damping belongs to damping.<dof> (its sources and "
                           "merge); damping_matrix holds only the coupling terms")
    return m


@dataclass(frozen=True, eq=False)
class DampingMatrixSource(Block):
    """Off-diagonal damping of one source: D_L(i, j) and D_Q(i, j) (multiplying |ν_j|ν_j),
    positive-D convention, i ≠ j; ``entries`` (1-based pairs) are the terms it informs."""
    owner: str = ""
    kind: str | None = None
    linear: tuple[tuple[float, ...], ...] | None = None
    quadratic: tuple[tuple[float, ...], ...] | None = None
    inputs: tuple[InputRecord, ...] = ()
    SECTION: ClassVar[str] = "damping_matrix.sources"

    @classmethod
    def _typed(cls, d, w):
        lin = _off_diagonal(w / "linear", d.get("linear"))
        quad = _off_diagonal(w / "quadratic", d.get("quadratic"))
        if lin is None and quad is None:
            raise w.error("needs a 'linear' or a 'quadratic' 6x6 matrix")
        return {"owner": _owner(w, d), "kind": d.get("kind"), "linear": lin,
                "quadratic": quad, "inputs": _inputs(d, w)}


@dataclass(frozen=True, eq=False)
class DampingMatrixBlock(Block):
    """The coupling damping: the merged off-diagonal matrices (derived) and their sources."""
    linear: tuple[tuple[float, ...], ...] | None = None
    quadratic: tuple[tuple[float, ...], ...] | None = None
    sources: Mapping[str, DampingMatrixSource] = field(default_factory=dict)
    SECTION: ClassVar[str] = "damping_matrix"

    @classmethod
    def _typed(cls, d, w):
        srcs = _mapping(w / "sources", d.get("sources") or {})
        return {"linear": _off_diagonal(w / "linear", d.get("linear")),
                "quadratic": _off_diagonal(w / "quadratic", d.get("quadratic")),
                "sources": MappingProxyType({n: DampingMatrixSource.from_block(
                    s, w / "sources" / n) for n, s in srcs.items()})}


__all__ = ["Where", "Block", "InputRecord", "DampingSource", "DampingEntry", "AddedMassSource",
           "AddedMassExperiment", "AddedMassBlock", "RigidBodyBlock", "CompensatorBlock",
           "DampingMatrixSource", "DampingMatrixBlock"]


# --- actuators (thrusters) ----------------------------------------------------------------

_CURVE_NUMBERS = {"quadratic": ("k_forward", "k_reverse"),
                  "gz": ("thrust_coefficient", "propeller_diameter", "fluid_density")}
FINS_REFUSED = ("control surfaces (fins) are not modelled: their force needs the speed "
                "through the water and a lift slope")


def _thrust_curve(w: Where, c) -> None:
    c = _mapping(w, c)
    kind = c.get("kind")
    if kind == "table":
        _number(w / "dead_band", c.get("dead_band"), optional=True, nonnegative=True)
        for side in ("forward", "reverse"):
            pts = c.get(side)
            if pts is None and side == "reverse":
                continue
            sw = w / side
            pts = _mapping(sw, pts)
            cmd, thr = pts.get("commands"), pts.get("thrust")
            if not isinstance(cmd, list) or not isinstance(thr, list) or len(cmd) != len(thr) \
                    or len(cmd) < 2:
                raise sw.error("needs 'commands' and 'thrust' lists of the same length (≥ 2)")
            for i, (a, b) in enumerate(zip(cmd, thr)):
                _number(sw / "commands" / i, a, nonnegative=True)
                _number(sw / "thrust" / i, b, nonnegative=True)
    elif kind in _CURVE_NUMBERS:
        for k in _CURVE_NUMBERS[kind]:
            _number(w / k, c.get(k), nonnegative=True)
    else:
        raise (w / "kind").error(f"unknown thrust curve kind {kind!r}",
                                 hint="table, quadratic or gz")


@dataclass(frozen=True, eq=False)
class ActuatorsBlock(Block):
    """The thrusters: position [m] (Fossen axes about the reference point), unit direction,
    thrust curve, command and thrust limits, time constant; T and what it controls."""
    owner: str = ""
    names: tuple[str, ...] = ()
    SECTION: ClassVar[str] = "actuators"

    @classmethod
    def _typed(cls, d, w):
        if d.get("fins") is not None:
            raise (w / "fins").error(FINS_REFUSED, hint="remove the fins from the block")
        thrusters = _mapping(w / "thrusters", d.get("thrusters"))
        if not thrusters:
            raise (w / "thrusters").error("has no thruster")
        for name, t in thrusters.items():
            tw = w / "thrusters" / name
            t = _mapping(tw, t)
            _vector(tw / "position", t.get("position"), 3)
            direction = _vector(tw / "direction", t.get("direction"), 3)
            if abs(math.sqrt(sum(x * x for x in direction)) - 1.0) > 1e-9:
                raise (tw / "direction").error("must be a unit vector")
            lo, hi = _vector(tw / "command_limits", t.get("command_limits"), 2)
            if not lo < hi:
                raise (tw / "command_limits").error("must be [low, high] with low < high")
            f_lo, f_hi = _vector(tw / "thrust_limits", t.get("thrust_limits"), 2)
            if not f_lo <= 0.0 <= f_hi or f_lo == f_hi:
                raise (tw / "thrust_limits").error("must be [low <= 0, high >= 0] [N]")
            _number(tw / "time_constant", t.get("time_constant"), optional=True,
                    nonnegative=True)
            _thrust_curve(tw / "curve", t.get("curve"))
        return {"owner": _owner(w, d), "names": tuple(thrusters)}


__all__ += ["ActuatorsBlock"]
