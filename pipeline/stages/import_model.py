"""``import``: a simulator's model file → a spec, converted back to the spec's convention.

What is converted (the inverse of each exporter, shared reference simulators.md §3):

* frame: gz-sim's FLU link frame → Fossen FRD, P = T·P_FLU·T with T = diag(1, −1, −1, 1,
  −1, −1), positions (x, −y, −z), the inertia tensor diag(1, −1, −1)·I·diag(1, −1, −1);
* sign: Fossen derivatives (negative damping, legacy ``<xDotU>``) → positive D and M_A;
* point: the spec's reference point is the file's link origin; UUV Simulator's centre of
  buoyancy is relative to the CG, so r_b = r_g + FRD(cob) (r_g from the mass properties, or
  the CG at the link origin — UUV's own convention — recorded as assumed).

The file becomes sources like any other (owner ``import``, kind ``import``, with the file's
hash): one damping source per DOF (the diagonal), a ``damping_matrix`` source (the coupling),
an added-mass source, and the rigid body from the file or from ``MassProperties`` (a manifest
or options: mass properties the files often lack).  What neither gave is reported.
"""
from __future__ import annotations

import os
import warnings
from dataclasses import dataclass, field

import numpy as np

from auvmodel.parsers import registry
from auvmodel.parsers.errors import AssumptionWarning, AuvModelError
from auvmodel.parsers.plausibility import check_density
from auvmodel.parsers.records import DOFS

from auvmodel.pipeline.added_mass.sources import AddedMassSource, checks_block
from auvmodel.pipeline.core import spec as specs
from auvmodel.pipeline.core.provenance import InputFile, display_path
from auvmodel.pipeline.stages import damping_merge
from auvmodel.pipeline.stages.added_mass_spec import update_spec
from auvmodel.pipeline.stages.damping_matrix import put_coupling
from auvmodel.pipeline.stages.rigid_body import put_rigid_body

OWNER = "import"
T6 = np.diag([1.0, -1.0, -1.0, 1.0, -1.0, -1.0])
T3 = np.diag([1.0, -1.0, -1.0])


@dataclass(frozen=True)
class MassProperties:
    """What a simulator file may lack, given on the side [SI, Fossen axes from the link
    origin]: mass [kg], CG [m], principal moments about the CG [kg m²] (or ``inertia_tensor``
    3×3), volume [m³], CB [m], ρ [kg/m³], g [m/s²]."""
    mass: float | None = None
    cg: tuple[float, float, float] | None = None
    inertia: tuple[float, float, float] | None = None
    inertia_tensor: tuple | None = None
    volume: float | None = None
    cb: tuple[float, float, float] | None = None
    rho: float | None = None
    g: float | None = None
    neutrally_buoyant: bool = False
    source: str | None = None        # where they came from (a manifest's path)


@dataclass
class ImportReport:
    path: str
    format: str
    not_found: list[str] = field(default_factory=list)
    readings: list[str] = field(default_factory=list)
    assumed: list[str] = field(default_factory=list)


def read_mass_properties(path: str) -> MassProperties:
    """A mass-properties file: ``auvmodel_mass_properties: 1`` with mass, cg, inertia
    (or inertia_tensor), volume, cb, rho, g, neutrally_buoyant."""
    from auvmodel.parsers import schema
    from auvmodel.parsers.yamlfile import load
    doc = load(path)
    schema.version(doc, "auvmodel_mass_properties")
    d = doc.data
    known = set(MassProperties.__dataclass_fields__) - {"source"}
    for k in d:
        if k not in known | {"auvmodel_mass_properties", "note"}:
            raise doc.error(f"unknown key '{k}'", k, hint=f"allowed: {', '.join(sorted(known))}")
    t = lambda k: schema.numbers(doc, d.get(k), k, length=3, optional=True)  # noqa: E731
    num = lambda k: schema.number(doc, d.get(k), k, optional=True)           # noqa: E731
    tensor = d.get("inertia_tensor")
    if tensor is not None:
        if not isinstance(tensor, list) or len(tensor) != 3:
            raise doc.error("'inertia_tensor' must be 3 rows of 3 numbers", "inertia_tensor")
        tensor = tuple(schema.numbers(doc, r, "inertia_tensor", i, length=3)
                       for i, r in enumerate(tensor))
    return MassProperties(num("mass"), t("cg"), t("inertia"), tensor,
                          num("volume"), t("cb"), num("rho"), num("g"),
                          bool(d.get("neutrally_buoyant", False)), str(path))


def _frd(model) -> dict:
    """The record's numbers in Fossen FRD, positive."""
    flu6 = model.frame == "FLU"
    flu_pos = model.frame in ("FLU", "FLU-positions")
    sign = -1.0 if model.sign == "derivative" else 1.0

    def mat(m, s):
        if m is None:
            return None
        m = np.asarray(m, float) * s
        return (T6 @ m @ T6 if flu6 else m) + 0.0

    def vec(v):
        return None if v is None else (np.asarray(v, float) * np.diag(T3) if flu_pos
                                       else np.asarray(v, float)) + 0.0
    inertia = None if model.inertia_cg is None else (
        T3 @ model.inertia_cg @ T3 if flu_pos else np.asarray(model.inertia_cg, float))
    return {"d_lin": mat(model.d_lin, sign), "d_quad": mat(model.d_quad, sign),
            "m_a": mat(model.m_a, -1.0 if model.m_a_sign == "derivative" else 1.0),
            "r_g": vec(model.r_g), "inertia": inertia,
            # UUV's center_of_buoyancy is FLU (AddForceAtRelativePosition) in an FRD model
            "r_b": (np.asarray(model.cob, float) * np.diag(T3) + 0.0
                    if model.format == "uuv-xacro" and model.cob is not None
                    else vec(model.cob))}


def import_model(path: str, spec: dict | None, command: str, *, format: str | None = None,
                 mass_properties: MassProperties | None = None, source: str | None = None,
                 legacy_quadratic: str = "abs", namespace: str | None = None
                 ) -> tuple[dict, ImportReport]:
    """Read a simulator model file into ``spec`` (or a new spec); see the module docstring.

    Returns the new spec and what the import took, assumed and did not find.
    """
    opts = {"legacy_quadratic": legacy_quadratic} if (format or registry.detect(
        path, ("simulator-model",)).name) == "gz-sdf" else {}
    if namespace is not None and (format or registry.detect(path).name) == "uuv-xacro":
        opts["namespace"] = namespace
    model = registry.read(path, format=format, families=("simulator-model",), **opts)
    mp = mass_properties or MassProperties()
    rep = ImportReport(display_path(path), model.format, readings=list(model.notes))
    n = _frd(model)
    name = source or os.path.splitext(os.path.basename(path))[0].split(".")[0]
    sha = InputFile.of(path, "").sha256
    inputs = [{"path": display_path(path), "sha256": sha, "read_as": model.format}]
    rho = mp.rho if mp.rho is not None else model.rho
    check_density(rho, "rho" if mp.rho is not None else "the model's fluid density",
                  None if mp.rho is not None else path)
    g = mp.g
    out = spec if spec is not None else specs.new_spec(
        mp.__dict__.get("vehicle") or model.model_name or name, rho, g,
        {"name": "link origin", "position": [0.0, 0.0, 0.0], "assumed": False,
         "note": f"the link origin of {display_path(path)}"})
    if g is None:
        rep.not_found.append("g (give it: weight and buoyancy need it)")
    if rho is None:
        rep.not_found.append("rho")

    # damping: the diagonal per DOF, the coupling as a damping_matrix source
    for term in ("d_lin", "d_quad"):
        if n[term] is not None and np.any(np.diag(n[term]) < 0):
            bad = [DOFS[i] for i in range(6) if n[term][i, i] < 0]
            raise AuvModelError(f"the file's {'linear' if term == 'd_lin' else 'quadratic'} "
                                f"damping pushes the vehicle along its motion in "
                                f"{', '.join(bad)} (after the sign convention "
                                f"{model.sign})", path, hint="check the file's signs")
    lin = np.zeros((6, 6)) if n["d_lin"] is None else n["d_lin"]
    quad = np.zeros((6, 6)) if n["d_quad"] is None else n["d_quad"]
    if n["d_lin"] is None and n["d_quad"] is None:
        rep.not_found.append("damping")
    else:
        for k, dof in enumerate(DOFS):
            out = specs.put_damping_source(out, dof, name, {
                "kind": "import", "symmetric": {
                    "linear": float(lin[k, k]), "quadratic": float(quad[k, k]),
                    "half_difference": [0.0, 0.0], "speed_range": None,
                    "ci95": {"linear": None, "quadratic": None}},
                "rho": rho, "inputs": inputs,
                "conventions": {"read_as": model.format, "frame": model.frame,
                                "sign_in_file": model.sign}}, OWNER)
            damping_merge.remerge(out, dof)
        off = lambda m: m - np.diag(np.diag(m))                      # noqa: E731
        if np.any(off(lin)) or np.any(off(quad)):
            out = put_coupling(out, name, off(lin) if np.any(off(lin)) else None,
                               off(quad) if np.any(off(quad)) else None, OWNER, "import",
                               {"inputs": inputs})

    # rigid body: the file's, else the mass properties given
    mass = mp.mass if mp.mass is not None else model.mass
    r_g = np.asarray(mp.cg, float) if mp.cg is not None else n["r_g"]
    inertia = (np.asarray(mp.inertia_tensor, float) if mp.inertia_tensor is not None else
               np.diag(mp.inertia) if mp.inertia is not None else n["inertia"])
    if r_g is None and mass is not None:
        r_g = np.zeros(3)
        rep.assumed.append("CG at the link origin (the file gives none: UUV Simulator's "
                           "convention)")
    volume = mp.volume if mp.volume is not None else model.volume
    if volume is None and (mp.neutrally_buoyant or model.neutrally_buoyant) and mass and rho:
        volume = mass / rho
        rep.assumed.append(f"neutrally buoyant: volume = mass / rho = {volume:.6g} m^3")
    r_b = np.asarray(mp.cb, float) if mp.cb is not None else n["r_b"]
    if r_b is not None and mp.cb is None and model.cob_from == "cg":
        r_b = (np.zeros(3) if r_g is None else r_g) + r_b     # UUV: cob from the CG
    if mass is None or inertia is None:
        rep.not_found.append("mass and inertia: no rigid_body written (give them in a "
                             "mass-properties file or as options)")
    else:
        out = put_rigid_body(out, OWNER, rho=None if out["fluid"].get("rho") else rho,
                             g=None if out["fluid"].get("g") else g, mass=float(mass),
                             r_g=tuple(r_g), moments=tuple(np.diag(inertia)),
                             products=(inertia[0, 1], inertia[0, 2], inertia[1, 2]),
                             products_sign="tensor", about="cg",
                             volume=None if volume is None else float(volume),
                             r_b=None if r_b is None else tuple(r_b),
                             dimensions=model.dimensions)
    if volume is None:
        rep.not_found.append("displaced volume")

    # added mass: one source, positive, Fossen axes at the link origin
    if n["m_a"] is not None:
        a = n["m_a"]
        block = {"kind": "import", "format": model.format, "matrix": a.tolist(),
                 "conventions": {"axes": "fossen", "transfer": {
                     "r": [0.0, 0.0, 0.0], "assumed": False,
                     "rule": "none: the file's link origin is the reference point"},
                     "read_as": f"{model.frame}, {model.m_a_sign}"},
                 "checks": checks_block(a, 0.01), "inputs": inputs}
        out = update_spec(out, [AddedMassSource(name, a, block)], command)
    rep.not_found = [x for x in model.not_found if not _given(x, mp, mass, inertia, volume,
                                                                rho)] + rep.not_found
    prov = out.setdefault("provenance", {"assumptions": [], "commands": []})
    prov.setdefault("imports", []).append({
        "file": display_path(path), "sha256": sha, "read_as": model.format,
        "mass_properties": mp.source, "readings": rep.readings, "assumed": rep.assumed,
        "not_found": rep.not_found})
    specs.record_command(out, command, rep.assumed)
    for msg in rep.readings + rep.assumed:
        warnings.warn(f"import {display_path(path)}: {msg}", AssumptionWarning, stacklevel=2)
    return out, rep


def _given(what: str, mp: MassProperties, mass, inertia, volume, rho) -> bool:
    """Whether a file's 'not found' item was supplied on the side."""
    w = what.lower()
    if w.startswith(("mass", "link")):
        return mass is not None and inertia is not None
    if "volume" in w:
        return volume is not None
    if "density" in w or w == "rho":
        return rho is not None
    return False
