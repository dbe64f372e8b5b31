"""gz-sim export: an SDF model with one link and the Hydrodynamics system plugin.

Conversions (shared reference simulators.md §3.0–3.1):

* The plugin works on the link's velocity in the link frame, FLU for a Gazebo link: every
  6×6 becomes T·P·T with T = diag(1, −1, −1, 1, −1, −1) (off-diagonal (i, j) flips sign when
  exactly one of i, j is a y/z/q/r DOF); quadratic-abs term (i, j)·|v_j| takes T_i·T_j.
* Damping written negative (Fossen derivatives): ``<xU>`` = −D_L(1,1), ``<xUabsU>`` =
  −D_Q(1,1); never ``<xUU>`` (u·u since gz-sim PR #1784).  Every diagonal term is written,
  zero or not (older plugins default unspecified terms to non-zero values); off-diagonal terms
  only when non-zero.
* Added mass (default ``added_mass="fluid"``): ``<fluid_added_mass>`` on the link's
  ``<inertial>``, positive, the 21 upper-triangular entries of ½(M_A + M_Aᵀ) in FLU about the
  link origin, with ``<disable_added_mass>true`` in the plugin.  What symmetrising dropped is
  reported; above ``max_asymmetry`` (largest antisymmetric entry / largest diagonal entry) the
  export is refused.  ``added_mass="legacy"`` writes ``<xDotU>``-style terms (negative).
* Link origin = the spec's reference point unless ``link_origin`` is given (see common.py).
* Release (``gz_version``, ``gz_targets.py``): SDF version, plugin names, added-mass path;
  the target and the physics engine it needs are written in the file's header comment.
* Buoyancy: a ``<collision>`` sphere of volume ∇ centred on r_b (FLU), the only place gz-sim's
  Buoyancy system reads a volume from; refused when ∇ is unknown and the vehicle is not
  declared neutrally buoyant.
* ``<inertial>``: mass, pose = r_g in FLU, inertia tensor about the CG in FLU (SDF's ixy is
  the tensor element).
"""
from __future__ import annotations

import xml.etree.ElementTree as ET
from pathlib import Path
from typing import Literal

import numpy as np

from auvmodel.pipeline.core.atomic import write_atomic
from auvmodel.pipeline.exports.common import (ExportError, ExportReport, cob_of, fmt, model_of,
                                              to_flu, vec_flu)
from auvmodel.pipeline.exports.gz_targets import displaced_volume, sphere_radius, target
from auvmodel.pipeline.vehicle.matrix_checks import symmetrize
from auvmodel.pipeline.exports.xml_text import sub

AXES = "xyzkmn"
VELS = "UVWPQR"
FLUID_KEYS = ("xx", "xy", "xz", "xp", "xq", "xr", "yy", "yz", "yp", "yq", "yr", "zz", "zp",
              "zq", "zr", "pp", "pq", "pr", "qq", "qr", "rr")
DEFAULT_MAX_ASYMMETRY = 0.05
FLUID_NOTE = ("<fluid_added_mass> on the inertial, positive, symmetrised, FLU about the link "
              "origin; plugin added mass disabled")
LEGACY_NOTE = "plugin <xDotU>-style terms, Fossen sign (negative), FLU, about the link origin"


def plugin_terms(d_lin_flu: np.ndarray, d_quad_flu: np.ndarray,
                 m_a_legacy_flu: np.ndarray | None = None) -> list[tuple[str, float]]:
    """(element name, value) of the plugin's coefficients, Fossen (negative) signs."""
    terms = []
    for mat, name in ((d_lin_flu, lambda i, j: f"{AXES[i]}{VELS[j]}"),
                      (d_quad_flu, lambda i, j: f"{AXES[i]}{VELS[j]}abs{VELS[j]}"),
                      (m_a_legacy_flu, lambda i, j: f"{AXES[i]}Dot{VELS[j]}")):
        if mat is None:
            continue
        for i in range(6):
            for j in range(6):
                if i == j or mat[i, j] != 0:
                    terms.append((name(i, j), -float(mat[i, j]) + 0.0))
    return terms


def export_gz(spec: dict, path, *, link_name: str = "base_link", model_name: str | None = None,
              added_mass: Literal["fluid", "legacy"] | None = None,
              max_asymmetry: float = DEFAULT_MAX_ASYMMETRY, link_origin=None,
              disable_coriolis: bool = False, gz_version: str | None = None,
              namespace: str | None = None, neutrally_buoyant: bool = False) -> ExportReport:
    """Write the spec as a gz-sim SDF model for one release (``gz_version``).

    Parameters
    ----------
    spec : dict
        The vehicle spec (Fossen axes, positive matrices; see ``exports/common.py``).
    path : path-like
        The ``.sdf`` to write (atomically; nothing is written when the export is refused).
    link_name, model_name, namespace : str
        Names in the file; ``namespace`` sets the plugin's current topic
        ``/model/<namespace>/ocean_current``.
    added_mass : {"fluid", "legacy"}, optional
        ``<fluid_added_mass>`` (Harmonic, DART) or the plugin's ``<xDotU>`` terms; default
        fluid where the target has it, else legacy.
    gz_version : {"fortress", "garden", "harmonic"}, optional
        The release (``gz_targets.TARGETS``): SDF version, plugin names, added-mass path.
    link_origin : "reference" | "cg" | (x, y, z), optional
        Where the link frame sits [m, FRD from the reference point]; default the reference
        point (gz-sim applies the wrench and DART the spatial inertia at the link origin,
        with the CG at ``<inertial><pose>``, so any point is exact but for D_Q).
    neutrally_buoyant : bool
        Without a volume in the spec, take ∇ = m/ρ instead of refusing.
    """
    tgt = target(gz_version)
    added_mass = added_mass or ("fluid" if tgt.fluid_added_mass else "legacy")
    if added_mass not in ("fluid", "legacy"):
        raise ExportError(f"added_mass must be 'fluid' or 'legacy', not '{added_mass}'")
    if added_mass == "fluid" and not tgt.fluid_added_mass:
        raise ExportError(f"<fluid_added_mass> needs SDFormat 1.11 (Harmonic); "
                          f"{tgt.release} reads {tgt.sdf_version} at most",
                          hint="use --legacy-added-mass or --gz-version harmonic")
    report = ExportReport("gz-sim")
    m = model_of(spec, report, link_origin)
    m_a_flu = None
    if m.m_a is not None:
        sym, dropped = symmetrize(m.m_a)
        report.symmetrization = {"dropped_relative": dropped,
                                 "dropped_max_abs": float(np.max(np.abs(m.m_a - sym))),
                                 "threshold": max_asymmetry}
        if dropped > max_asymmetry:
            raise ExportError(
                f"added_mass.matrix is too asymmetric for a symmetric export: symmetrising "
                f"drops {100 * dropped:.3g} % of the largest diagonal entry (> "
                f"{100 * max_asymmetry:.3g} %)", hint="check the source, or raise max_asymmetry")
        if dropped > 0:
            report.notes.append(f"added mass symmetrised: dropped up to {100 * dropped:.3g} % "
                                "of the largest diagonal entry")
        m_a_flu = to_flu(sym)
    d_lin, d_quad = to_flu(m.d_lin), to_flu(m.d_quad)
    volume = displaced_volume(m, report, neutrally_buoyant)
    cob = cob_of(m, report)

    root = ET.Element("sdf", version=tgt.sdf_version)
    model = sub(root, "model", name=model_name or m.name)
    link = sub(model, "link", name=link_name)
    inertial = sub(link, "inertial")
    if m.mass is not None:
        if m.r_g is not None:
            sub(inertial, "pose", " ".join(fmt(v) for v in vec_flu(m.r_g)) + " 0 0 0")
        sub(inertial, "mass", fmt(m.mass))
        if m.inertia_cg is not None:
            i_flu = np.diag([1.0, -1.0, -1.0]) @ m.inertia_cg @ np.diag([1.0, -1.0, -1.0])
            it = sub(inertial, "inertia")
            for k, (a, b) in zip(("ixx", "ixy", "ixz", "iyy", "iyz", "izz"),
                                 ((0, 0), (0, 1), (0, 2), (1, 1), (1, 2), (2, 2))):
                sub(it, k, fmt(i_flu[a, b]))
    else:
        report.warn("no rigid_body mass in the spec: <inertial> has no <mass>/<inertia>")
    if m_a_flu is not None and added_mass == "fluid":
        fam = sub(inertial, "fluid_added_mass")
        iu = np.triu_indices(6)
        for key, i, j in zip(FLUID_KEYS, *iu):
            sub(fam, key, fmt(m_a_flu[i, j]))
    # the Buoyancy system's volume and centre of volume (the sphere stands for the hull)
    coll = sub(link, "collision", name="buoyancy_volume")
    sub(coll, "pose", " ".join(fmt(v) for v in vec_flu(cob)) + " 0 0 0")
    sub(sub(sub(coll, "geometry"), "sphere"), "radius", fmt(sphere_radius(volume)))
    # bitmask 0: the sphere takes part in no contact, it is only a volume
    sub(sub(sub(coll, "surface"), "contact"), "collide_bitmask", "0")

    plugin = sub(model, "plugin", filename=tgt.hydrodynamics[0], name=tgt.hydrodynamics[1])
    sub(plugin, "link_name", link_name)
    if namespace:
        sub(plugin, "namespace", namespace)
    legacy = m_a_flu if added_mass == "legacy" else None
    if legacy is None:
        # every diagonal written, zero here: pre-#1784 plugins default xDotU = 5 ...
        legacy = np.zeros((6, 6))
    for name, value in plugin_terms(d_lin, d_quad, legacy):
        sub(plugin, name, fmt(value))
    sub(plugin, "disable_added_mass", "true" if added_mass == "fluid" else "false")
    sub(plugin, "disable_coriolis", "true" if disable_coriolis else "false")
    if spec.get("actuators"):                 # thrusters: pipeline/exports/thrusters.py
        from auvmodel.pipeline.exports.thrusters import add_gz_thrusters
        add_gz_thrusters(model, spec, link_name, m.rho, report)

    ET.indent(root)
    lines = [
        f"auvmodel gz-sim export of {m.name}",
        f"target: {tgt.release}; SDF {tgt.sdf_version} ({tgt.sdformat}); plugin "
        f"{tgt.hydrodynamics[0]} / {tgt.hydrodynamics[1]}",
        f"physics engine: {tgt.physics(added_mass)}",
        "added mass: " + (FLUID_NOTE if added_mass == "fluid" else LEGACY_NOTE),
        f"link frame FLU at the link origin {report.link_origin} (FRD, relative to the spec "
        f"reference point '{m.reference_point.get('name', '')}'); damping negative (Fossen "
        "derivatives), every diagonal term written",
        f"buoyancy: the collision 'buoyancy_volume' is a sphere of volume {fmt(volume)} m^3 "
        "centred on the centre of buoyancy, only for the Buoyancy system (it reads volume and "
        "centre of volume from collisions); the world needs <plugin filename=\""
        f"{tgt.buoyancy[0]}\" name=\"{tgt.buoyancy[1]}\"><uniform_fluid_density>"
        f"{fmt(m.rho)}</uniform_fluid_density></plugin>"]
    head = "<?xml version=\"1.0\"?>\n" + "".join(
        f"<!-- {x.replace('--', '-')} -->\n" for x in lines + report.notes)
    write_atomic(path, head + ET.tostring(root, encoding="unicode") + "\n")
    report.files.append(str(Path(path)))
    return report
