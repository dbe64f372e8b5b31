"""The YAML vehicle spec: schema, load, dump, and the ownership rule for updates.

The spec is a plain mapping tree (so that ``load(dump(spec)) == spec`` is exact) with one
frame, one fluid and SI units for the whole file.  Damping is stored as positive D-matrix
entries, τ_damp = −(D_L + D_Q|ν|)ν, under ``linear`` and ``quadratic`` per DOF; the SNAME
derivatives are their negatives (X_u = −linear, X_u|u| = −quadratic for surge, Y_v, Z_w, K_p,
M_q, N_r likewise), as the header comment of every written file says.

Ownership: every source block names its ``owner`` (the command that wrote it).  A command
replaces only the blocks it owns; a DOF's nominal and margins are re-merged whenever one of
its sources changes.
"""
from __future__ import annotations

import math
from pathlib import Path
from typing import Any

import yaml

from auvmodel.parsers.errors import ParseError, SpecError
from auvmodel.parsers.plausibility import WATER_RHO, allowed, check_density
from auvmodel.parsers.records import DOFS
from auvmodel.parsers.yamlfile import Located, load as load_located

from auvmodel.pipeline.core.blocks import (AddedMassBlock, CompensatorBlock, DampingEntry,
                                           DampingMatrixBlock, RigidBodyBlock, Where)
from auvmodel.pipeline.core.ownership import put_block
from auvmodel.pipeline.core.blocks import ActuatorsBlock


SCHEMA_VERSION = 1
TOOL_NAME = "auvmodel"

HEADER = """\
# auvmodel vehicle spec, schema 1.
# Frame: Fossen body axes (x forward, y starboard, z down) at frame.reference_point; SI units
#   (m, s, kg, N, rad).  Positive direction of a DOF = +x/+y/+z or right-handed rotation.
# Damping: positive D-matrix entries, tau_damp = -(D_L + D_Q|nu|) nu, per DOF:
#   linear [N s/m | N m s/rad], quadratic [N s^2/m^2 | N m s^2/rad^2].
#   SNAME derivatives are their negatives: X_u = -surge.linear, X_u|u| = -surge.quadratic;
#   Y_v, Y_v|v| (sway); Z_w, Z_w|w| (heave); K_p, K_p|p| (roll); M_q, M_q|q| (pitch);
#   N_r, N_r|r| (yaw).
# Margins: interval spanned by the sources; percent = max |source - nominal| / nominal.
"""

#: The name of a reference point nobody named (every command and the manifest use it).
DEFAULT_REFERENCE_NAME = "origin"

CONVENTIONS = {
    "frame": "Fossen body axes (x forward, y starboard, z down)",
    "damping": "tau = -(D_L + D_Q|nu|) nu; positive D entries",
    "units": "SI (m, s, kg, N, rad)",
}
def new_spec(vehicle: str | None = None, rho: float | None = None, g: float | None = None,
             reference_point: dict | None = None) -> dict:
    """An empty spec.  ``reference_point``: {name, position [m], assumed, note}."""
    return {
        "auvmodel_spec": SCHEMA_VERSION,
        "vehicle": vehicle,
        "conventions": dict(CONVENTIONS),
        "frame": {"reference_point": reference_point or {
            "name": DEFAULT_REFERENCE_NAME, "position": [0.0, 0.0, 0.0], "assumed": True,
            "note": "no reference point given: the inputs' origin"}},
        "fluid": {"rho": rho, "g": g},
        "damping": {},
        "provenance": {"assumptions": [], "commands": []},
        "tool": {"name": TOOL_NAME, "version": tool_version()},
    }


def tool_version() -> str:
    from importlib.metadata import PackageNotFoundError, version
    try:
        return version("auvmodel")
    except PackageNotFoundError:
        return "unknown"


# --- dump ----------------------------------------------------------------------------

class _Dumper(yaml.SafeDumper):
    pass


def _is_scalar(v) -> bool:
    return v is None or isinstance(v, (str, int, float, bool))


def _is_short(v) -> bool:
    """A value that reads well inside a flow collection: a number or a short word."""
    return v is None or isinstance(v, (int, float, bool)) or (isinstance(v, str) and len(v) <= 24)


def _repr_list(dumper, data):
    flow = all(_is_short(v) for v in data)
    return dumper.represent_sequence("tag:yaml.org,2002:seq", data, flow_style=flow)


def _repr_dict(dumper, data):
    # small mappings of numbers (nominal, intervals, points) on one line; the rest as blocks
    flow = {"speed", "force", "residual"} <= set(data) or (len(data) <= 6 and all(_is_short(v) or (isinstance(v, list) and len(v) <= 3
                                                    and all(_is_short(x) for x in v))
                                   for v in data.values())
            and sum(len(str(k)) + len(str(v)) for k, v in data.items()) < 110)
    return dumper.represent_mapping("tag:yaml.org,2002:map", data.items(), flow_style=flow)


def _repr_float(dumper, data):
    if math.isnan(data):
        return dumper.represent_scalar("tag:yaml.org,2002:float", ".nan")
    if math.isinf(data):
        return dumper.represent_scalar("tag:yaml.org,2002:float",
                                       ".inf" if data > 0 else "-.inf")
    text = repr(float(data))
    if "e" in text and "." not in text.split("e")[0]:
        mant, exp = text.split("e")
        text = f"{mant}.0e{exp}"         # YAML 1.1 needs a dot for a float with exponent
    return dumper.represent_scalar("tag:yaml.org,2002:float", text)


_Dumper.add_representer(list, _repr_list)
_Dumper.add_representer(dict, _repr_dict)
_Dumper.add_representer(float, _repr_float)


def plain(obj: Any) -> Any:
    """numpy scalars, tuples and arrays → plain Python types that YAML writes as such."""
    if isinstance(obj, dict):
        return {str(k): plain(v) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [plain(v) for v in obj]
    if hasattr(obj, "tolist"):
        return plain(obj.tolist())
    if isinstance(obj, bool) or obj is None or isinstance(obj, str):
        return obj
    if isinstance(obj, int):
        return int(obj)
    if isinstance(obj, float):
        return float(obj) + 0.0          # -0.0 → 0.0
    raise TypeError(f"cannot write {type(obj).__name__} into a spec")


def dump_plain(doc: dict) -> str:
    """Any document in the spec's YAML style (flow rows for numbers), without the header."""
    return yaml.dump(plain(doc), Dumper=_Dumper, sort_keys=False, allow_unicode=True, width=100)


def dump(spec: dict) -> str:
    """The spec's text; a NaN or infinity anywhere is refused (no command could read the
    file back, and a model with one is not a model)."""
    refuse_non_finite(spec)
    return HEADER + dump_plain(mark_allowed_density(spec))


def first_non_finite(doc: Any, where: tuple = ()) -> tuple[tuple, float] | None:
    """(key path, value) of the first NaN or infinity in ``doc``, or None."""
    if isinstance(doc, dict):
        items = doc.items()
    elif isinstance(doc, (list, tuple)) or hasattr(doc, "tolist"):
        listed = doc.tolist() if hasattr(doc, "tolist") else doc
        if not isinstance(listed, list):
            return first_non_finite(listed, where)
        items = enumerate(listed)
    else:
        return (where, doc) if isinstance(doc, float) and not math.isfinite(doc) else None
    for k, v in items:
        found = first_non_finite(v, (*where, k))
        if found is not None:
            return found
    return None


def _key_text(where: tuple) -> str:
    return "".join(f"[{k}]" if isinstance(k, int) else f".{k}" for k in where).lstrip(".")


def refuse_non_finite(doc: Any) -> None:
    """``SpecError`` naming the key path of the first NaN or infinity in ``doc`` (a spec
    about to be written)."""
    found = first_non_finite(doc)
    if found is not None:
        where, value = found
        raise SpecError(f"refusing to write a spec with {value!r} at "
                        f"{_key_text(where) or 'the top'}: every number in a spec must be "
                        "finite", hint="check the inputs and options that produced this value "
                                       "(nothing was written)")


# --- load ----------------------------------------------------------------------------

def loads(text: str, path: str = "<spec>") -> dict:
    return _validated(load_located(path, text))


def load(path: str | Path) -> dict:
    return _validated(load_located(path))


def _validated(doc: Located) -> dict:
    data = doc.data
    if not isinstance(data, dict) or "auvmodel_spec" not in data:
        raise SpecError("not an auvmodel spec: 'auvmodel_spec' is missing", doc.path, 1,
                        hint="write specs with auvmodel commands (-o SPEC)")
    if data["auvmodel_spec"] != SCHEMA_VERSION:
        raise doc.error(f"spec schema {data['auvmodel_spec']!r} is not supported (only "
                        f"{SCHEMA_VERSION})", "auvmodel_spec", cls=SpecError)
    for key in ("frame", "fluid", "damping", "provenance"):
        if not isinstance(data.get(key), dict):
            raise doc.error(f"'{key}' must be a mapping", key, cls=SpecError)
    found = first_non_finite(data)
    if found is not None:                     # any number, derived ones (margins) included
        where, value = found
        raise doc.error(f"{_key_text(where)}: {value!r} is not a finite number", *where,
                        hint="every number in a spec is finite; repair the value or "
                             "re-create the spec with the command that wrote it",
                        cls=SpecError)
    for key in ("rho", "g"):
        v = data["fluid"].get(key)
        if v is not None and (not isinstance(v, (int, float)) or isinstance(v, bool)
                              or not math.isfinite(v) or v <= 0):
            raise doc.error(f"fluid.{key} must be a finite positive number or null", "fluid",
                            key, cls=SpecError)
    if not isinstance(data["fluid"].get("allow_density", False), bool):
        raise doc.error("fluid.allow_density must be true or false", "fluid", "allow_density",
                        cls=SpecError)
    check_fluid_density(data, doc.path, doc.line("fluid", "rho"))
    rp = data["frame"].get("reference_point")
    if not isinstance(rp, dict) or not _vector3(rp.get("position")):
        raise doc.error("frame.reference_point.position must be three numbers [m]", "frame",
                        "reference_point", cls=SpecError)
    # every owned section through its typed record: the same checks as when it is written
    for dof, block in data["damping"].items():
        DampingEntry.from_block(block, Where(doc, ("damping", dof)))
    if data.get("added_mass") is not None:
        AddedMassBlock.from_block(data["added_mass"], Where(doc, ("added_mass",)))
    if data.get("rigid_body") is not None:
        RigidBodyBlock.from_block(data["rigid_body"], Where(doc, ("rigid_body",)))
    if data.get("damping_matrix") is not None:
        DampingMatrixBlock.from_block(data["damping_matrix"], Where(doc, ("damping_matrix",)))
    if data.get("actuators") is not None:                       # thrusters
        ActuatorsBlock.from_block(data["actuators"], Where(doc, ("actuators",)))
    if data.get("compensator") is not None:
        comp = data["compensator"]
        if not isinstance(comp, dict):
            raise doc.error("'compensator' must be a mapping of DOFs", "compensator",
                            cls=SpecError)
        for dof, block in comp.items():
            if dof not in DOFS:
                raise doc.error(f"unknown DOF '{dof}' under compensator", "compensator", dof,
                                hint=f"use one of {', '.join(DOFS)}", cls=SpecError)
            CompensatorBlock.from_block(block, Where(doc, ("compensator", dof)))
    return data


def _vector3(v) -> bool:
    return (isinstance(v, list) and len(v) == 3
            and all(isinstance(x, (int, float)) and not isinstance(x, bool)
                    and math.isfinite(x) for x in v))


# --- updates -------------------------------------------------------------------------

def put_damping_source(spec: dict, dof: str, name: str, block: dict, owner: str) -> dict:
    """A new spec with one damping source of a DOF created or replaced (``put_block``)."""
    return put_block(spec, f"damping.{dof}", name, block, owner)


def record_command(spec: dict, command: str, assumptions: list[str]) -> None:
    prov = spec.setdefault("provenance", {"assumptions": [], "commands": []})
    known = prov.setdefault("assumptions", [])
    for a in assumptions:
        if a not in known:
            known.append(a)
    prov.setdefault("commands", []).append(command)
    spec["tool"] = {"name": TOOL_NAME, "version": tool_version()}


def check_fluid_density(spec: dict, path: str | None = None, line: int | None = None) -> None:
    """The spec's fluid.rho within water's range (a density typed in g/cm^3 makes every
    buoyancy and added-mass scaling 1000x off), unless the spec says ``allow_density: true``
    under ``fluid:`` (written by a command run with ``--allow-density``) or the running
    command was given ``--allow-density``."""
    fluid = spec.get("fluid") or {}
    # how the density was (or can be) allowed, for the warning or the refusal's hint
    if fluid.get("allow_density") is True:
        switch = "the spec's fluid.allow_density"
    elif allowed("density"):
        switch = "--allow-density"
    else:
        switch = "--allow-density or `allow_density: true` under the spec's `fluid:`"
    check_density(fluid.get("rho"), "the spec's fluid.rho", path, line,
                  allow=fluid.get("allow_density") is True or allowed("density"), switch=switch)


def mark_allowed_density(spec: dict) -> dict:
    """``spec`` with ``fluid.allow_density: true`` when its density lies outside water and
    the running command allowed that: the spec says it was meant, so the commands that read
    it next accept it without the flag."""
    rho = (spec.get("fluid") or {}).get("rho")
    if (isinstance(rho, (int, float)) and not WATER_RHO[0] <= rho <= WATER_RHO[1]
            and allowed("density") and not spec["fluid"].get("allow_density")):
        spec = {**spec, "fluid": {**spec["fluid"], "allow_density": True}}
    return spec


def require_same_fluid(spec: dict, rho: float | None, what: str) -> None:
    have = spec["fluid"].get("rho")
    if rho is not None and have is not None and not math.isclose(rho, have, rel_tol=1e-12):
        raise SpecError(f"{what} asks for rho = {rho:g} but the spec's fluid has rho = "
                        f"{have:g} kg/m^3", hint="drop --rho or start a new spec")


def read_spec_for_update(path: str | Path) -> dict | None:
    """The spec at ``path`` for an ``-o`` update, or ``None`` when it does not exist yet.

    Inside a command (an open ``atomic.OutputSet``) this takes the spec's advisory lock
    first — before looking whether the file exists, since a concurrent command may be
    creating it — and holds it until the updated spec has been renamed into place, so two
    concurrent updates never lose one another's sources."""
    from auvmodel.pipeline.core.atomic import current_output_set
    p = Path(path)
    outputs = current_output_set()
    if outputs is not None:
        outputs.hold_lock(p)
        outputs.allow_in_place(p)
    if not p.exists():
        return None
    if p.is_dir():
        raise ParseError("is a directory, not a spec file", p)
    return load(p)
