"""Free-decay rig files: the YAML that describes a pendulum or torsion-spring decay test.

::

    auvmodel_decay_setup: 1
    dof: surge                    # the DOF the model swings in
    rig: pendulum                 # pendulum | torsion (a torsion spring, roll/pitch/yaw)
    fluid: {rho: 998.2}           # [kg/m^3], never assumed
    frame_rate: 30.0              # [1/s] the camera's measured rate
    track: {file: surge_tracker.txt, name: mass_A}      # optional, relative to this file
    y_up: true                    # optional: the track's y axis points up
    scale: {factor: 0.001}        # [m per track unit], or
    # scale: {points: [[102, 40], [902, 40]], distance: 0.80}   # track units, [m]
    pivot: [0.0, 0.0]             # [track units] the pivot in the track's raw coordinates
    rod: {length: 0.50, mass: 0.080, inertia: 0.00667, cg_from_pivot: 0.25}
    model: {mass: 0.600, inertia: 0.0012, displaced_volume: 5.5e-4,
            cg_from_pivot: 0.52, cb_from_pivot: 0.515}
    spring: {torsion_constant: 0.12}                    # [N·m/rad], torsion rigs only
    tank: {length: 0.60, width: 0.40, depth: 0.50, clearances: {bottom: 0.10, wall: 0.08}}

SI numbers, or a string with a unit for lengths, masses and densities (``"500 mm"``; the
units of parsers/units.py: m, mm, cm, ft, in, kg, kg/m^3).  rod.inertia is about the pivot;
model.inertia about the model's own centre of gravity, for the swing axis [kg·m²];
``*_from_pivot`` are distances along the rod [m]; displaced volumes [m³].  A pendulum needs
pivot, rod.length, rod.mass and model.mass; a torsion rig needs spring.torsion_constant, a
rotational DOF and model.mass.  Every value keeps its file line (``DecaySetup.lines``).
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field
from pathlib import Path
from typing import Literal, Mapping

from . import schema
from .errors import ParseError
from .plausibility import check_density
from .records import ROTATIONAL
from .registry import register_format
from .units import lookup
from .yamlfile import Located, load

VERSION_KEY = "auvmodel_decay_setup"
TOP = {VERSION_KEY, "dof", "rig", "fluid", "frame_rate", "track", "y_up", "scale", "pivot",
       "rod", "model", "spring", "tank", "notes"}
ROD = {"length", "mass", "inertia", "cg_from_pivot", "displaced_volume"}
MODEL = {"mass", "inertia", "displaced_volume", "cg_from_pivot", "cb_from_pivot"}
TANK = {"length", "width", "depth", "clearances"}
Rig = Literal["pendulum", "torsion"]


@dataclass(frozen=True)
class Rod:
    length: float                          # [m]
    mass: float                            # [kg]
    inertia: float | None = None           # [kg m^2] about the pivot
    cg_from_pivot: float | None = None     # [m]
    displaced_volume: float | None = None  # [m^3]


@dataclass(frozen=True)
class DecayModel:
    mass: float                            # [kg]
    inertia: float | None = None           # [kg m^2] about its CG, swing axis
    displaced_volume: float | None = None  # [m^3]
    cg_from_pivot: float | None = None     # [m]
    cb_from_pivot: float | None = None     # [m]


@dataclass(frozen=True)
class DecayScale:
    """Metres per track unit: a factor, or two reference points [track units] ``distance``
    [m] apart."""
    factor: float | None = None
    points: tuple[tuple[float, float], tuple[float, float]] | None = None
    distance: float | None = None

    @property
    def metres_per_unit(self) -> float:
        if self.factor is not None:
            return self.factor
        (x0, y0), (x1, y1) = self.points
        return self.distance / math.hypot(x1 - x0, y1 - y0)


@dataclass(frozen=True)
class Tank:
    length: float | None = None            # [m]
    width: float | None = None
    depth: float | None = None
    clearances: Mapping[str, float] = field(default_factory=dict)   # [m] by name


@dataclass(frozen=True)
class DecaySetup:
    path: str
    dof: str
    rig: Rig
    rho: float                             # [kg/m^3]
    frame_rate: float                      # [1/s]
    model: DecayModel
    pivot: tuple[float, float] | None = None   # [track units]
    rod: Rod | None = None
    spring_constant: float | None = None   # [N m/rad]
    scale: DecayScale | None = None
    y_up: bool | None = None
    tank: Tank | None = None
    track_file: str | None = None          # absolute path
    track_name: str | None = None
    track_format: str | None = None
    notes: str = ""
    lines: Mapping[str, int] = field(default_factory=dict)   # "rod.length" -> file line
    format: str = "decay-setup"


def _value(doc: Located, value, keys, dimension=None, positive=True):
    """A number [SI], or ``"<number> <unit>"`` for a known unit of ``dimension``; positive
    unless ``positive`` is False (coordinates)."""
    name = ".".join(map(str, keys))
    if isinstance(value, str) and dimension is not None:
        parts = value.strip().split(None, 1)
        unit = lookup(parts[1]) if len(parts) == 2 else None
        try:
            number = float(parts[0])
        except (ValueError, IndexError):
            number = None
        if unit is None or number is None or unit.dimension != dimension:
            raise doc.error(f"'{name}': {value!r} is not a {dimension} with a known unit",
                            *keys, hint="write an SI number or e.g. '500 mm'")
        value = number * unit.factor
    elif isinstance(value, str):
        raise doc.error(f"'{name}' must be a number in SI, not {value!r}", *keys)
    return schema.number(doc, value, *keys, positive=positive)


def _point(doc, value, *keys):
    if not isinstance(value, list) or len(value) != 2:
        raise doc.error(f"'{'.'.join(map(str, keys))}' must be [x, y] in track units", *keys)
    return tuple(_value(doc, v, keys + (i,), positive=False) for i, v in enumerate(value))


def _block(doc, data, key, allowed, dims, required=()):
    raw = schema.mapping(doc, data.get(key), key, allowed=allowed)
    for k in required:
        if k not in raw:
            raise doc.error(f"'{key}' needs '{k}'", key, hint=f"give {key}.{k} "
                            f"[{'m' if dims.get(k) == 'length' else 'SI'}]")
    return {k: _value(doc, v, (key, k), dims.get(k)) for k, v in raw.items()}


def read_decay_setup(path: str | Path) -> DecaySetup:
    """Read and validate a free-decay rig file; every error names ``path:line``."""
    doc = load(path)
    schema.version(doc, VERSION_KEY)
    data = schema.mapping(doc, doc.data, allowed=TOP)
    for key in ("dof", "rig", "fluid", "frame_rate", "model"):
        if key not in data:
            raise doc.error(f"the key '{key}' is missing", hint="see the decay-setup format "
                            "in parsers/decay_setup.py")
    dof = schema.dof(doc, data["dof"], "dof")
    rig = data["rig"]
    if rig not in ("pendulum", "torsion"):
        raise doc.error(f"rig must be 'pendulum' or 'torsion', not {rig!r}", "rig")
    fluid = schema.mapping(doc, data["fluid"], "fluid", allowed={"rho", "name"})
    if "rho" not in fluid:
        raise doc.error("'fluid' needs 'rho' [kg/m^3]", "fluid",
                        hint="the density is never assumed (fresh water ≈ 998, sea ≈ 1025)")
    rho = _value(doc, fluid["rho"], ("fluid", "rho"), "density")
    check_density(rho, "fluid.rho", doc.path, doc.line("fluid", "rho"))
    frame_rate = schema.number(doc, data["frame_rate"], "frame_rate", positive=True)
    dims = {"length": "length", "cg_from_pivot": "length", "cb_from_pivot": "length",
            "mass": "mass"}
    model = DecayModel(**_block(doc, data, "model", MODEL, dims, ("mass",)))
    rod = pivot = spring = None
    if rig == "pendulum":
        if "spring" in data:
            raise doc.error("'spring' belongs to a torsion rig", "spring",
                            hint="set 'rig: torsion' or delete the spring")
        for key in ("pivot", "rod"):
            if key not in data:
                raise doc.error(f"a pendulum needs '{key}'", "rig")
        pivot = _point(doc, data["pivot"], "pivot")
        rod = Rod(**_block(doc, data, "rod", ROD, dims, ("length", "mass")))
    else:
        if dof not in ROTATIONAL:
            raise doc.error(f"a torsion rig turns in roll, pitch or yaw, not {dof}", "dof",
                            hint="use 'rig: pendulum' for a translational DOF")
        spring_raw = schema.mapping(doc, data.get("spring") or {}, "spring",
                                    allowed={"torsion_constant"})
        if "torsion_constant" not in spring_raw:
            raise doc.error("a torsion rig needs spring.torsion_constant [N m/rad]",
                            "spring" if "spring" in data else "rig")
        spring = _value(doc, spring_raw["torsion_constant"], ("spring", "torsion_constant"))
        if "rod" in data:
            rod = Rod(**_block(doc, data, "rod", ROD, dims, ("length", "mass")))
        if "pivot" in data:
            pivot = _point(doc, data["pivot"], "pivot")
    return DecaySetup(
        str(path), dof, rig, rho, frame_rate, model, pivot, rod, spring,
        _scale(doc, data.get("scale")), _y_up(doc, data.get("y_up")),
        _tank(doc, data.get("tank")), *_track(doc, data.get("track"), path),
        str(data.get("notes") or ""),
        {".".join(map(str, k)): v for k, v in doc.lines.items() if k})


def _y_up(doc, value):
    if value is not None and not isinstance(value, bool):
        raise doc.error(f"y_up must be true or false, not {value!r}", "y_up")
    return value


def _scale(doc, raw):
    if raw is None:
        return None
    raw = schema.mapping(doc, raw, "scale", allowed={"factor", "points", "distance"})
    if ("factor" in raw) == ("points" in raw or "distance" in raw):
        raise doc.error("scale needs either 'factor' or 'points' and 'distance'", "scale",
                        hint="factor [m per track unit], or two reference points [track "
                             "units] and their distance [m]")
    if "factor" in raw:
        return DecayScale(factor=_value(doc, raw["factor"], ("scale", "factor")))
    pts = raw.get("points")
    if not isinstance(pts, list) or len(pts) != 2 or "distance" not in raw:
        raise doc.error("scale.points must be two points [[x, y], [x, y]] with a distance",
                        "scale", "points")
    points = tuple(_point(doc, p, "scale", "points", i) for i, p in enumerate(pts))
    if points[0] == points[1]:
        raise doc.error("the two scale points are the same point", "scale", "points")
    return DecayScale(points=points,
                      distance=_value(doc, raw["distance"], ("scale", "distance"), "length"))


def _tank(doc, raw):
    if raw is None:
        return None
    raw = schema.mapping(doc, raw, "tank", allowed=TANK)
    sizes = {k: _value(doc, v, ("tank", k), "length") for k, v in raw.items()
             if k != "clearances"}
    clear = schema.mapping(doc, raw.get("clearances") or {}, "tank", "clearances")
    return Tank(**sizes, clearances={str(k): _value(doc, v, ("tank", "clearances", k),
                                                    "length") for k, v in clear.items()})


def _track(doc, raw, path):
    if raw is None:
        return None, None, None
    if isinstance(raw, str):
        raw = {"file": raw}
    raw = schema.mapping(doc, raw, "track", allowed={"file", "name", "format"})
    if "file" not in raw:
        raise doc.error("'track' needs 'file'", "track")
    file = (Path(path).resolve().parent / str(raw["file"])).resolve()
    if not file.is_file():
        raise ParseError(f"track file '{raw['file']}' does not exist", doc.path,
                         doc.line("track", "file"), hint="paths are relative to the setup file")
    name, fmt = raw.get("name"), raw.get("format")
    return str(file), None if name is None else str(name), None if fmt is None else str(fmt)


def _sniff(lines: list[str]) -> float:
    return 1.0 if any(x.startswith(VERSION_KEY + ":") for x in lines[:40]) else 0.0


register_format("decay-setup", (".yaml", ".yml"), read_decay_setup, _sniff,
                description="auvmodel free-decay rig file (YAML: pendulum or torsion rig, "
                            "fluid, frame rate, scale)", family="decay-setup")
