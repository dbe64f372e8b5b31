"""Thruster layout files: where each thruster sits, where it pushes, and its thrust curve.

YAML; paths relative to the file; positions about the spec's reference point in Fossen body
axes (x forward, y starboard, z down) [m]::

    auvmodel_thrusters: 1
    defaults:                      # keys every thruster takes unless it gives its own
      bollard: propeller_bollard.csv
      time_constant: 0.15          # [s], first-order lag of the command (optional)
    thrusters:
      - {name: H1, position: [0.15, 0.15, 0.0], direction: [1, -1, 0]}
      - {name: V1, position: [0.0, -0.16, 0.0], azimuth_deg: 0, elevation_deg: 90}

Direction: ``direction`` (any non-zero vector, normalised and said so) or ``azimuth_deg``
(from +x towards +y, starboard) and ``elevation_deg`` (towards +z, down):
d = (cos e cos a, cos e sin a, sin e).  Positive thrust pushes the vehicle along d.

Thrust curve, exactly one of:

* ``bollard: FILE`` — a propeller bollard table (:mod:`auvmodel.parsers.propeller_thrust`);
  ``dead_band`` may be given here when the file does not say it;
* ``quadratic: [K_FORWARD, K_REVERSE]`` — thrust = K·n|n| [N per command unit²], K_REVERSE
  for n < 0 (a published fit);
* ``thrust_coefficient: C`` and ``propeller_diameter: D`` — gz-sim's law
  thrust = C·ρ·D⁴·ω|ω| with ω in rad/s (``fluid_density`` [kg/m³], else the spec's ρ).

Limits: ``command_limits: [LOW, HIGH]`` (command units; for a table, inside it: tables are
never extrapolated), ``thrust_limits: [LOW, HIGH]`` [N] (narrow what the curve gives).
``fins:`` is refused: control surfaces are not modelled (their force needs the speed through
the water and a lift slope, which no reader here provides).
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path

from . import schema
from .plausibility import check_density
from .propeller_thrust import PropellerThrust, read_propeller_thrust
from .registry import register_format
from .yamlfile import Located, load

THRUSTER_KEYS = ("name", "position", "direction", "azimuth_deg", "elevation_deg", "bollard",
                 "dead_band", "quadratic", "thrust_coefficient", "propeller_diameter",
                 "fluid_density", "command_unit", "command_limits", "thrust_limits",
                 "time_constant")
DIRECTION_KEYS = ("direction", "azimuth_deg", "elevation_deg")
CURVE_KEYS = ("bollard", "dead_band", "quadratic", "thrust_coefficient", "propeller_diameter",
              "fluid_density")
TOP_KEYS = ("auvmodel_thrusters", "vehicle", "defaults", "thrusters", "fins")
FINS_REFUSED = ("control surfaces (fins) are not modelled: a fin's force is "
                "½·ρ·U²·S·C_Lα·δ, it needs the speed through the water and a lift slope, "
                "and the allocation here is for thrusters whose force does not depend on "
                "speed")


@dataclass(frozen=True, eq=False)
class ThrusterEntry:
    """One thruster as written (SI, Fossen axes about the reference point)."""
    name: str
    position: tuple[float, float, float]                  # [m]
    direction: tuple[float, float, float]                 # unit vector
    direction_note: str | None                            # how d was obtained, if not as given
    curve: str                                            # "table" | "quadratic" | "gz"
    bollard: PropellerThrust | None = None
    dead_band: float | None = None                        # [command units]
    quadratic: tuple[float, float] | None = None          # K forward, K reverse
    gz: tuple[float, float, float | None] | None = None   # C, D [m], rho [kg/m^3] or None
    command_unit: str | None = None
    command_limits: tuple[float, float] | None = None
    thrust_limits: tuple[float, float] | None = None      # [N]
    time_constant: float | None = None                    # [s]
    line: int = 0


@dataclass(frozen=True, eq=False)
class ThrusterLayout:
    path: str
    format: str
    vehicle: str | None
    thrusters: tuple[ThrusterEntry, ...]


def _vec(doc: Located, v, n: int, *keys) -> tuple[float, ...]:
    if not isinstance(v, list) or len(v) != n:
        raise doc.error(f"'{'.'.join(map(str, keys))}' must be a list of {n} numbers, not "
                        f"{v!r}", *keys)
    return tuple(schema.number(doc, x, *keys, i) for i, x in enumerate(v))


def _ordered(doc: Located, v, *keys) -> tuple[float, float] | None:
    if v is None:
        return None
    lo, hi = _vec(doc, v, 2, *keys)
    if not lo < hi:
        raise doc.error(f"'{'.'.join(map(str, keys))}' [{lo:g}, {hi:g}] is empty or reversed",
                        *keys, hint="give [LOW, HIGH] with LOW < HIGH")
    return lo, hi


def _direction(doc: Located, item: dict, keys) -> tuple[tuple[float, ...], str | None]:
    angles = [k for k in ("azimuth_deg", "elevation_deg") if item.get(k) is not None]
    if item.get("direction") is not None and angles:
        raise doc.error("a thruster gives both direction and azimuth/elevation", *keys,
                        angles[0], hint="give one of them")
    if angles:
        a = math.radians(schema.number(doc, item.get("azimuth_deg", 0.0), *keys, "azimuth_deg"))
        e = math.radians(schema.number(doc, item.get("elevation_deg", 0.0), *keys,
                                       "elevation_deg"))
        d = (math.cos(e) * math.cos(a), math.cos(e) * math.sin(a), math.sin(e))
        # exact zeros where the angle is a multiple of 90° (cos 90° is 6e-17 in floats)
        return tuple(0.0 if abs(c) < 1e-15 else c for c in d), "from azimuth and elevation"
    if item.get("direction") is None:
        raise doc.error("a thruster needs a direction", *keys,
                        hint="give `direction: [x, y, z]` or `azimuth_deg` / `elevation_deg`")
    d = _vec(doc, item["direction"], 3, *keys, "direction")
    norm = math.sqrt(sum(c * c for c in d))
    if norm == 0:
        raise doc.error("the direction is the zero vector", *keys, "direction",
                        hint="give the thrust direction in Fossen body axes")
    if abs(norm - 1.0) <= 1e-12:
        return d, None
    return tuple(c / norm for c in d), f"normalised from {list(d)} (length {norm:.6g})"


def _curve(doc: Located, item: dict, keys, base: Path):
    given = [k for k in ("bollard", "quadratic", "thrust_coefficient") if item.get(k) is not None]
    if len(given) != 1:
        raise doc.error(f"a thruster gives {' and '.join(given) or 'no thrust curve'}", *keys,
                        *(given[1:2] or ()), hint="give exactly one of `bollard: FILE`, "
                        "`quadratic: [K_FORWARD, K_REVERSE]` and `thrust_coefficient` with "
                        "`propeller_diameter`")
    kind = given[0]
    out: dict = {}
    if kind != "bollard" and item.get("dead_band") is not None:
        raise doc.error("dead_band is for a bollard table", *keys, "dead_band",
                        hint="a fitted curve k·n|n| has no dead band; remove it")
    if kind == "bollard":
        raw = item["bollard"]
        if not isinstance(raw, str) or not raw.strip():
            raise doc.error("'bollard' must be a file path", *keys, "bollard")
        path = (base / raw).resolve()
        if not path.exists():
            raise doc.error(f"'{raw}' does not exist", *keys, "bollard",
                            hint="paths are relative to the layout file")
        table = read_propeller_thrust(path)
        band = schema.number(doc, item.get("dead_band"), *keys, "dead_band", optional=True)
        if band is not None and band < 0:
            raise doc.error("dead_band must be ≥ 0 [command units]", *keys, "dead_band")
        if band is not None and table.dead_band is not None and band != table.dead_band:
            raise doc.error(f"dead_band {band:g} disagrees with the table's {table.dead_band:g}",
                            *keys, "dead_band", hint="give it in one place")
        out.update(curve="table", bollard=table,
                   dead_band=band if band is not None else table.dead_band)
        unit = item.get("command_unit", table.command_unit)
    elif kind == "quadratic":
        kf, kr = _vec(doc, item["quadratic"], 2, *keys, "quadratic")
        if kf <= 0 or kr < 0:
            raise doc.error("quadratic coefficients must be K_FORWARD > 0 and K_REVERSE ≥ 0 "
                            "[N per command unit squared]", *keys, "quadratic")
        out.update(curve="quadratic", quadratic=(kf, kr))
        unit = item.get("command_unit")
    else:
        c = schema.number(doc, item["thrust_coefficient"], *keys, "thrust_coefficient",
                          positive=True)
        if item.get("propeller_diameter") is None:
            raise doc.error("thrust_coefficient needs propeller_diameter [m]", *keys,
                            "thrust_coefficient", hint="gz-sim's law is C·ρ·D⁴·ω|ω|")
        dia = schema.number(doc, item["propeller_diameter"], *keys, "propeller_diameter",
                            positive=True)
        rho = schema.number(doc, item.get("fluid_density"), *keys, "fluid_density",
                            positive=True, optional=True)
        check_density(rho, "fluid_density", doc.path, doc.line(*keys, "fluid_density"))
        unit = item.get("command_unit", "rad/s")
        if unit != "rad/s":
            raise doc.error(f"gz-sim's law takes ω in rad/s, not {unit!r}", *keys,
                            "command_unit", hint="remove command_unit or write rad/s")
        out.update(curve="gz", gz=(c, dia, rho))
    if unit is not None and (not isinstance(unit, str) or not unit.strip()):
        raise doc.error("command_unit must be a text", *keys, "command_unit")
    out["command_unit"] = unit
    return out


def read_thruster_layout(path: str | Path) -> ThrusterLayout:
    """Read a thruster layout (module docstring); bollard tables are read with it."""
    path = str(path)
    doc = load(path)
    schema.version(doc, "auvmodel_thrusters")
    data = schema.mapping(doc, doc.data, allowed=set(TOP_KEYS))
    if data.get("fins") is not None:
        raise doc.error(FINS_REFUSED, "fins", hint="remove `fins:`; model the fins' forces "
                        "outside auvmodel (e.g. gz-sim's LiftDrag system)")
    defaults = schema.mapping(doc, data.get("defaults") or {}, "defaults",
                              allowed=set(THRUSTER_KEYS) - {"name", "position"})
    items = data.get("thrusters")
    if not isinstance(items, list) or not items:
        raise doc.error("'thrusters' must be a non-empty list", "thrusters",
                        hint="one `- {name: ..., position: ..., direction: ...}` per thruster")
    base = Path(path).resolve().parent
    out, names = [], set()
    for i, raw in enumerate(items):
        keys = ("thrusters", i)
        schema.mapping(doc, raw, *keys, allowed=set(THRUSTER_KEYS))
        item = dict(defaults)
        for group in (DIRECTION_KEYS, CURVE_KEYS):     # a thruster's own group replaces
            if any(k in raw for k in group):           # the defaults' group as a whole
                for k in group:
                    item.pop(k, None)
        item.update(raw)
        name = raw.get("name")
        if not isinstance(name, str) or not name.strip():
            raise doc.error("a thruster needs a `name:`", *keys)
        if name in names:
            raise doc.error(f"thruster name '{name}' is given twice", *keys, "name")
        names.add(name)
        if raw.get("position") is None:
            raise doc.error(f"thruster '{name}' needs a position [x, y, z] (m, about the "
                            "reference point)", *keys)
        pos = _vec(doc, raw["position"], 3, *keys, "position")
        d, note = _direction(doc, item, keys)
        curve = _curve(doc, item, keys, base)
        tc = schema.number(doc, item.get("time_constant"), *keys, "time_constant",
                           optional=True)
        if tc is not None and tc < 0:
            raise doc.error("time_constant must be ≥ 0 [s]", *keys, "time_constant")
        thrust_limits = _ordered(doc, item.get("thrust_limits"), *keys, "thrust_limits")
        if thrust_limits is not None and not thrust_limits[0] <= 0 <= thrust_limits[1]:
            raise doc.error("thrust_limits must include 0 [N]", *keys, "thrust_limits",
                            hint="[LOW ≤ 0, HIGH ≥ 0]: the reverse and forward limits")
        out.append(ThrusterEntry(
            name, pos, d, note, line=doc.line(*keys), time_constant=tc,
            command_limits=_ordered(doc, item.get("command_limits"), *keys, "command_limits"),
            thrust_limits=thrust_limits, **curve))
    vehicle = data.get("vehicle")
    return ThrusterLayout(path, "thruster-layout", vehicle if isinstance(vehicle, str) else None,
                          tuple(out))


def _sniff(lines: list[str]) -> float:
    return 0.95 if any(line.startswith("auvmodel_thrusters:") for line in lines[:40]) else 0.0


register_format("thruster-layout", (".yaml", ".yml"), read_thruster_layout, _sniff,
                description="thruster layout: positions, directions, thrust curves and limits "
                            "(YAML)", family="thruster-layout")
