"""UUV Simulator export: the ``libuuv_underwater_object_ros_plugin.so`` block with a
``fossen`` hydrodynamic model, and the trajectory controllers' ``params.yaml``.

Conversions (shared reference simulators.md §3.2):

* The plugin converts velocities FLU → FRD itself, so the matrices stay in **Fossen FRD axes**:
  ``added_mass`` 36 values row-major, positive (as in the spec); ``linear_damping`` 36 values,
  negative; ``quadratic_damping`` 6 values, negative — the plugin uses only the diagonal, so
  off-diagonal quadratic terms are dropped with a warning.
* ``center_of_buoyancy`` is applied with ``AddForceAtRelativePosition`` in the Gazebo link
  frame (FLU, z up) *relative to the CG* (Gazebo classic's ODE body sits at the CG,
  ``gazebo/physics/ode/ODELink.cc``): cob = FLU(r_b − r_g).  The link origin is the CG by
  default (the plugin applies its wrench there); any other point is warned about.
  ``volume``, ``center_of_buoyancy`` and ``<box>`` are written at link level; without a
  volume the export is refused unless the vehicle is declared neutrally buoyant.
* The file's root is ``<robot>``: standalone (``xacro FILE``) it carries its link; through
  ``xacro:include`` (with the standalone arg set false) its ``<gazebo>`` lands under the
  including ``<robot>``, the only place the URDF → SDF converter reads it.
* params.yaml (``uuv_control_interfaces/vehicle.py``): ``mass``, ``inertial`` about the CG in
  FLU, ``cog``/``cob`` in FLU, ``volume``, ``density``, ``Ma`` (6×6, positive),
  ``linear_damping`` (6×6, negative), ``quad_damping`` (6, negative), ``base_link``; ``cog``
  and ``volume`` always (``vehicle.py`` reads ``cob`` only when ``cog`` is given); written to
  ``params_path`` (default: ``<stem>_params.yaml`` beside the plugin file; False: none).
"""
from __future__ import annotations

import xml.etree.ElementTree as ET
from pathlib import Path

import numpy as np
import yaml

from auvmodel.pipeline.core.atomic import write_atomic
from auvmodel.parsers.records import DOFS

from auvmodel.pipeline.exports.common import (ExportError, ExportReport, cob_of, fmt, model_of,
                                              rounded_tree, vec_flu, volume_of)
from auvmodel.pipeline.exports.xml_text import numbers, sub

PLUGIN_FILE = "libuuv_underwater_object_ros_plugin.so"


def default_params_path(path: Path) -> Path:
    return path.with_name(path.name.split(".")[0] + "_params.yaml")


def export_uuv(spec: dict, path, *, link_name: str = "base_link", params_path=None,
               flow_velocity_topic: str = "hydrodynamics/current_velocity", link_origin="cg",
               dimensions=None, model_name: str | None = None, namespace: str | None = None,
               neutrally_buoyant: bool = False, drop_quadratic_cross: bool = False
               ) -> ExportReport:
    """Write the UUV Simulator plugin block (a ``<robot>`` xacro) and ``params.yaml``.

    Parameters
    ----------
    link_origin : "cg" | "reference" | (x, y, z)
        Default the CG: Gazebo classic's ODE body sits at the CG and the plugin applies its
        wrench there (``AddRelativeForce``), so matrices about any other point put a moment
        error r_g × F on the vehicle (warned).
    dimensions : (length, width, height) [m], optional
        For ``<box>`` (default the spec's ``rigid_body.dimensions``); the plugin reads only
        the height (partial submergence) and the x·y product (surface vessels).
    namespace : str, optional
        The link is named ``<namespace>/<link_name>``, as UUV descriptions do.
    neutrally_buoyant : bool
        Without a volume in the spec, write ``neutrally_buoyant`` 1 instead of refusing.
    drop_quadratic_cross : bool
        The plugin uses only diag(D_Q): with off-diagonal D_Q in the spec the export is
        refused unless this is set, then what is dropped is warned about.
    """
    path = Path(path)
    report = ExportReport("uuv")
    if link_origin == "cg" and ((spec.get("rigid_body") or {}).get("r_g") is None):
        report.warn("no r_g in the spec: the link origin stays at the reference point")
        link_origin = "reference"
    m = model_of(spec, report, link_origin, consumer="uuv")
    off = m.d_quad - np.diag(np.diag(m.d_quad))
    if np.any(off != 0):
        pairs = ", ".join(f"{DOFS[i]}-{DOFS[j]} {m.d_quad[i, j]:.4g}"
                          for i, j in zip(*np.nonzero(off)))
        if not drop_quadratic_cross:
            raise ExportError("UUV Simulator uses only the diagonal of quadratic_damping; "
                              f"the spec's off-diagonal D_Q terms ({pairs}) cannot be carried",
                              hint="export with --drop-quadratic-cross to drop them, or to "
                                   "gz-sim, which applies them")
        report.warn(f"off-diagonal quadratic damping dropped (UUV Simulator uses only the "
                    f"diagonal): {pairs}")
    if m.r_g is not None and np.any(np.abs(m.r_g) > 0):
        report.warn(f"the link origin is not at the CG (r_g = {m.r_g.tolist()} m from it, FRD): "
                    "Gazebo classic applies the plugin's wrench at the CG, so its moment is off "
                    "by r_g x F; export with the default link origin (the CG)")
    m_a = np.zeros((6, 6)) if m.m_a is None else m.m_a
    lin = -m.d_lin + 0.0
    quad = -np.diag(m.d_quad) + 0.0
    volume = volume_of(m, report)
    if volume is None and not neutrally_buoyant:
        raise ExportError("the spec has no displaced volume (rigid_body.volume or buoyancy)",
                          hint="give the displaced volume and the centre of buoyancy "
                               "(auvmodel rigid-body --volume V --cb X Y Z), or declare the "
                               "vehicle neutrally buoyant (--neutrally-buoyant)")
    r_g = np.zeros(3) if m.r_g is None else m.r_g
    r_b = cob_of(m, report)
    cob = vec_flu(r_b - r_g)                  # BuoyantObject: relative to the CG, FLU
    dims = dimensions if dimensions is not None else m.dimensions
    full_link = f"{namespace}/{link_name}" if namespace else link_name

    robot = ET.Element("robot", {"name": model_name or m.name,
                                 "xmlns:xacro": "http://www.ros.org/wiki/xacro"})
    flag = f"{_ident(model_name or m.name)}_standalone"
    sub(robot, "xacro:arg", name=flag, default="true")
    standalone = sub(robot, "xacro:if", value=f"$(arg {flag})")
    _standalone_link(standalone, full_link, m, dims)
    gz = sub(robot, "gazebo")
    plugin = sub(gz, "plugin", name=f"{_ident(full_link)}_uuv_plugin", filename=PLUGIN_FILE)
    sub(plugin, "fluid_density", fmt(m.rho))
    sub(plugin, "flow_velocity_topic", flow_velocity_topic)
    sub(plugin, "debug", "0")
    link = sub(plugin, "link", name=full_link)
    sub(link, "neutrally_buoyant", "1" if volume is None else "0")
    if volume is not None:
        sub(link, "volume", fmt(volume))
    else:
        report.warn("no volume in the spec: neutrally_buoyant = 1 (declared)")
    if dims is not None:
        box = sub(link, "box")
        sub(box, "width", fmt(dims[1]))
        sub(box, "length", fmt(dims[0]))
        sub(box, "height", fmt(dims[2]))
    else:
        report.warn("no vehicle dimensions: no <box> (the plugin then takes Gazebo's bounding "
                    "box, which it notes is unreliable, for partial submergence)")
    sub(link, "center_of_buoyancy", numbers(cob))
    hm = sub(link, "hydrodynamic_model")
    sub(hm, "type", "fossen")
    sub(hm, "added_mass", numbers(m_a))
    sub(hm, "linear_damping", numbers(lin))
    sub(hm, "quadratic_damping", numbers(quad))
    if spec.get("actuators"):                 # thrusters: pipeline/exports/thrusters.py
        from auvmodel.pipeline.exports.thrusters import add_uuv_thrusters
        add_uuv_thrusters(robot, spec, full_link, report)
    ET.indent(robot)
    head = ("<?xml version=\"1.0\"?>\n<!-- auvmodel UUV Simulator export of "
            f"{m.name}: hydrodynamic matrices in Fossen FRD axes at the link origin "
            f"{report.link_origin} (FRD, from the spec reference point); damping negative, "
            "added mass positive; center_of_buoyancy in the FLU link frame relative to the CG "
            "(Gazebo classic's ODE body sits at the CG). Standalone: `xacro FILE` gives a URDF "
            f"with the link; through xacro:include, declare <xacro:arg name=\"{flag}\" "
            "default=\"false\"/> first (the link is yours) and the <gazebo> block lands under "
            "your <robot>, where the URDF-to-SDF converter reads it -->\n")
    head += "".join(f"<!-- {n.replace('--', '-')} -->\n" for n in report.notes)
    write_atomic(path, head + ET.tostring(robot, encoding="unicode") + "\n")
    report.files.append(str(path))

    if params_path is not False:
        pp = default_params_path(path) if params_path is None else Path(params_path)
        # vehicle.py reads cob only when cog is given: both always, about the link origin
        params = {"mass": m.mass, "volume": volume if volume is not None else (
                      None if m.mass is None else m.mass / m.rho),
                  "density": m.rho, "base_link": full_link,
                  "cog": vec_flu(r_g).tolist(), "cob": vec_flu(r_b).tolist(),
                  "Ma": m_a.tolist(), "linear_damping": lin.tolist(),
                  "quad_damping": quad.tolist()}
        if m.inertia_cg is not None:
            i_flu = np.diag([1.0, -1.0, -1.0]) @ m.inertia_cg @ np.diag([1.0, -1.0, -1.0])
            params["inertial"] = {k: float(i_flu[a, b]) for k, (a, b) in zip(
                ("ixx", "iyy", "izz", "ixy", "ixz", "iyz"),
                ((0, 0), (1, 1), (2, 2), (0, 1), (0, 2), (1, 2)))}
        if dims is not None:
            params.update(zip(("length", "width", "height"), map(float, dims)))
        text = ("# auvmodel UUV Simulator controller model: Ma positive, damping negative, "
                "Fossen FRD axes; cog/cob in the FLU link frame, relative to the link origin\n"
                + yaml.safe_dump(rounded_tree({k: v for k, v in params.items()
                                               if v is not None}), sort_keys=False))
        write_atomic(pp, text)
        report.files.append(str(pp))
    return report


def _ident(name: str) -> str:
    return "".join(c if c.isalnum() else "_" for c in name).strip("_") or "vehicle"


def _standalone_link(parent, name: str, m, dims) -> None:
    """The link for standalone use (a URDF needs one): inertial at the CG, FLU."""
    link = sub(parent, "link", name=name)
    if m.mass is None:
        return
    inertial = sub(link, "inertial")
    r_g = np.zeros(3) if m.r_g is None else m.r_g
    sub(inertial, "origin", xyz=numbers(vec_flu(r_g)), rpy="0 0 0")
    sub(inertial, "mass", value=fmt(m.mass))
    if m.inertia_cg is not None:
        i = np.diag([1.0, -1.0, -1.0]) @ m.inertia_cg @ np.diag([1.0, -1.0, -1.0])
        sub(inertial, "inertia", ixx=fmt(i[0, 0]), ixy=fmt(i[0, 1]), ixz=fmt(i[0, 2]),
             iyy=fmt(i[1, 1]), iyz=fmt(i[1, 2]), izz=fmt(i[2, 2]))
    if dims is not None:
        geom = sub(sub(link, "collision"), "geometry")
        sub(geom, "box", size=numbers(dims))
