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
* Link origin = the spec's reference point unless ``link_origin`` is given (see exports.py).
* ``<inertial>``: mass, pose = r_g in FLU, inertia tensor about the CG in FLU (SDF's ixy is
  the tensor element).
"""
from __future__ import annotations

import xml.etree.ElementTree as ET
from pathlib import Path
from typing import Literal

import numpy as np

from auvmodel.pipeline.core.atomic import write_atomic
from auvmodel.pipeline.exports.common import ExportError, ExportReport, fmt, model_of, to_flu, vec_flu
from auvmodel.pipeline.vehicle.matrix_checks import symmetrize

AXES = "xyzkmn"
VELS = "UVWPQR"
FLUID_KEYS = ("xx", "xy", "xz", "xp", "xq", "xr", "yy", "yz", "yp", "yq", "yr", "zz", "zp",
              "zq", "zr", "pp", "pq", "pr", "qq", "qr", "rr")
DEFAULT_MAX_ASYMMETRY = 0.05


def _sub(parent, tag, text=None, **attrib):
    e = ET.SubElement(parent, tag, attrib)
    if text is not None:
        e.text = text
    return e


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
              added_mass: Literal["fluid", "legacy"] = "fluid",
              max_asymmetry: float = DEFAULT_MAX_ASYMMETRY, link_origin=None,
              disable_coriolis: bool = False, gz_version: str | None = None,
              namespace: str | None = None) -> ExportReport:
    if added_mass not in ("fluid", "legacy"):
        raise ExportError(f"added_mass must be 'fluid' or 'legacy', not '{added_mass}'")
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

    root = ET.Element("sdf", version="1.11")
    model = _sub(root, "model", name=model_name or m.name)
    link = _sub(model, "link", name=link_name)
    inertial = _sub(link, "inertial")
    if m.mass is not None:
        if m.r_g is not None:
            _sub(inertial, "pose", " ".join(fmt(v) for v in vec_flu(m.r_g)) + " 0 0 0")
        _sub(inertial, "mass", fmt(m.mass))
        if m.inertia_cg is not None:
            i_flu = np.diag([1.0, -1.0, -1.0]) @ m.inertia_cg @ np.diag([1.0, -1.0, -1.0])
            it = _sub(inertial, "inertia")
            for k, (a, b) in zip(("ixx", "ixy", "ixz", "iyy", "iyz", "izz"),
                                 ((0, 0), (0, 1), (0, 2), (1, 1), (1, 2), (2, 2))):
                _sub(it, k, fmt(i_flu[a, b]))
    else:
        report.warn("no rigid_body mass in the spec: <inertial> has no <mass>/<inertia>")
    if m_a_flu is not None and added_mass == "fluid":
        fam = _sub(inertial, "fluid_added_mass")
        iu = np.triu_indices(6)
        for key, i, j in zip(FLUID_KEYS, *iu):
            _sub(fam, key, fmt(m_a_flu[i, j]))

    plugin = _sub(model, "plugin", filename="gz-sim-hydrodynamics-system",
                  name="gz::sim::systems::Hydrodynamics")
    _sub(plugin, "link_name", link_name)
    if namespace:
        _sub(plugin, "namespace", namespace)
    legacy = m_a_flu if added_mass == "legacy" else None
    if added_mass == "legacy" and m_a_flu is None:
        legacy = np.zeros((6, 6))
    for name, value in plugin_terms(d_lin, d_quad, legacy):
        _sub(plugin, name, fmt(value))
    _sub(plugin, "disable_added_mass", "true" if added_mass == "fluid" else "false")
    _sub(plugin, "disable_coriolis", "true" if disable_coriolis else "false")

    ET.indent(root)
    head = ("<?xml version=\"1.0\"?>\n<!-- auvmodel gz-sim export of "
            f"{m.name}: link frame FLU at the link origin {report.link_origin} (FRD, relative to "
            f"the spec reference point '{m.reference_point.get('name', '')}'); damping negative "
            "(Fossen derivatives); fluid_added_mass positive, symmetrised; target gz-sim "
            f"{gz_version or 'unstated'} -->\n")
    for n in report.notes:
        head += f"<!-- {n.replace('--', '-')} -->\n"
    write_atomic(path, head + ET.tostring(root, encoding="unicode") + "\n")
    report.files.append(str(Path(path)))
    return report
