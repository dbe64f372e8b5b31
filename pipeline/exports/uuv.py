"""UUV Simulator export: the ``libuuv_underwater_object_ros_plugin.so`` block with a
``fossen`` hydrodynamic model, and the trajectory controllers' ``params.yaml``.

Conversions (shared reference simulators.md §3.2):

* The plugin converts velocities FLU → FRD itself, so the matrices stay in **Fossen FRD axes**:
  ``added_mass`` 36 values row-major, positive (as in the spec); ``linear_damping`` 36 values,
  negative; ``quadratic_damping`` 6 values, negative — the plugin uses only the diagonal, so
  off-diagonal quadratic terms are dropped with a warning.
* ``center_of_buoyancy`` is applied in the Gazebo link frame (FLU, z up): r_b → (x, −y, −z).
  ``volume`` and ``center_of_buoyancy`` are written at link level; without a volume or
  buoyancy in the spec ``neutrally_buoyant`` is 1 (volume := mass/ρ in the plugin).
* params.yaml (``uuv_control_interfaces/vehicle.py``): ``mass``, ``inertial`` about the CG in
  FLU, ``cog``/``cob`` in FLU, ``volume``, ``density``, ``Ma`` (6×6, positive),
  ``linear_damping`` (6×6, negative), ``quad_damping`` (6, negative), ``base_link``; written to
  ``params_path`` (default: ``<stem>_params.yaml`` beside the plugin file; False: none).
"""
from __future__ import annotations

import xml.etree.ElementTree as ET
from pathlib import Path

import numpy as np
import yaml

from auvmodel.pipeline.core.atomic import write_atomic
from auvmodel.pipeline.exports.common import ExportReport, cob_of, fmt, model_of, vec_flu, volume_of

PLUGIN_FILE = "libuuv_underwater_object_ros_plugin.so"


def _sub(parent, tag, text=None, **attrib):
    e = ET.SubElement(parent, tag, attrib)
    if text is not None:
        e.text = text
    return e


def _nums(a) -> str:
    return " ".join(fmt(v) for v in np.asarray(a, float).ravel())


def default_params_path(path: Path) -> Path:
    return path.with_name(path.name.split(".")[0] + "_params.yaml")


def export_uuv(spec: dict, path, *, link_name: str = "base_link", params_path=None,
               flow_velocity_topic: str = "hydrodynamics/current_velocity", link_origin=None,
               dimensions=None) -> ExportReport:
    path = Path(path)
    report = ExportReport("uuv")
    m = model_of(spec, report, link_origin)
    off = m.d_quad - np.diag(np.diag(m.d_quad))
    if np.any(off != 0):
        report.warn("the spec has off-diagonal quadratic damping terms; UUV Simulator uses only "
                    "the diagonal of quadratic_damping, so they are not exported")
    m_a = np.zeros((6, 6)) if m.m_a is None else m.m_a
    lin = -m.d_lin + 0.0
    quad = -np.diag(m.d_quad) + 0.0
    volume = volume_of(m, report)
    cob = vec_flu(cob_of(m, report))

    gz = ET.Element("gazebo")
    plugin = _sub(gz, "plugin", name=f"{link_name}_uuv_plugin", filename=PLUGIN_FILE)
    _sub(plugin, "fluid_density", fmt(m.rho))
    _sub(plugin, "flow_velocity_topic", flow_velocity_topic)
    _sub(plugin, "debug", "0")
    link = _sub(plugin, "link", name=link_name)
    if volume is None:
        report.warn("no volume or buoyancy in the spec: neutrally_buoyant = 1")
    _sub(link, "neutrally_buoyant", "1" if volume is None else "0")
    if volume is not None:
        _sub(link, "volume", fmt(volume))
    _sub(link, "center_of_buoyancy", _nums(cob))
    hm = _sub(link, "hydrodynamic_model")
    _sub(hm, "type", "fossen")
    _sub(hm, "added_mass", _nums(m_a))
    _sub(hm, "linear_damping", _nums(lin))
    _sub(hm, "quadratic_damping", _nums(quad))
    ET.indent(gz)
    head = ("<?xml version=\"1.0\"?>\n<!-- auvmodel UUV Simulator export of "
            f"{m.name}: hydrodynamic matrices in Fossen FRD axes at the link origin "
            f"{report.link_origin}; center_of_buoyancy in the FLU link frame; damping negative, "
            "added mass positive -->\n")
    write_atomic(path, head + ET.tostring(gz, encoding="unicode") + "\n")
    report.files.append(str(path))

    if params_path is not False:
        pp = default_params_path(path) if params_path is None else Path(params_path)
        params = {"mass": m.mass, "volume": volume, "density": m.rho, "base_link": link_name,
                  "cog": None if m.r_g is None else vec_flu(m.r_g).tolist(),
                  "cob": cob.tolist(), "Ma": m_a.tolist(), "linear_damping": lin.tolist(),
                  "quad_damping": quad.tolist()}
        if m.inertia_cg is not None:
            i_flu = np.diag([1.0, -1.0, -1.0]) @ m.inertia_cg @ np.diag([1.0, -1.0, -1.0])
            params["inertial"] = {k: float(i_flu[a, b]) for k, (a, b) in zip(
                ("ixx", "iyy", "izz", "ixy", "ixz", "iyz"),
                ((0, 0), (1, 1), (2, 2), (0, 1), (0, 2), (1, 2)))}
        if dimensions is not None:
            params.update(zip(("length", "width", "height"), map(float, dimensions)))
        text = ("# auvmodel UUV Simulator controller model: Ma positive, damping negative, "
                "Fossen FRD axes; cog/cob in the FLU link frame\n"
                + yaml.safe_dump({k: v for k, v in params.items() if v is not None},
                                 sort_keys=False))
        write_atomic(pp, text)
        report.files.append(str(pp))
    return report
