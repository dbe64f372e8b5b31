"""Thruster blocks of the simulator exports: gz-sim's Thruster system, UUV Simulator's thruster
plugin.  Called by ``gz_sim.export_gz`` and ``uuv.export_uuv`` (one hook line each) when the spec has an
``actuators`` block.

gz-sim (``src/systems/thruster/Thruster.cc``; plugin ``gz-sim-thruster-system``,
``gz::sim::systems::Thruster``)
    Per thruster a propeller link ``thruster_<name>`` posed at the thruster's position (FLU,
    no rotation), a revolute joint ``thruster_<name>_joint`` (parent the hull link) whose
    axis is the thrust direction in FLU, and one plugin.  The system applies
    ``unitVector * thrust`` with ``Link::AddWorldWrench`` at the propeller link's origin,
    ``unitVector`` the joint axis rotated to the world.  Force mode (the default,
    ``use_angvel_cmd`` false): the command is the thrust [N], clamped to
    [``min_thrust_cmd``, ``max_thrust_cmd``] — written as the thrust limits, since the
    defaults are ±1000 N.  Angular-velocity mode (``command="angvel"``, gz-form curves
    only): thrust = ``thrust_coefficient``·``fluid_density``·``propeller_diameter``⁴·ω|ω|
    (``AngularVelToThrust``), ω clamped to the command limits [rad/s].  The coefficient is
    written whenever it is known: without it the newer system recomputes it from
    ``alpha_1``/``alpha_2`` and the wake fraction.  gz-sim has no thruster lag: a time
    constant is reported, not exported.
UUV Simulator (``uuv_gazebo_plugins/src/ThrusterPlugin.cc``, ``ThrusterConversionFcn.cc``,
``Dynamics.cc``; ``libuuv_thruster_ros_plugin.so``)
    In the export's ``<robot>``: per thruster a link ``thruster_<name>`` (inertial at
    its origin), a continuous joint from the hull link whose ``<origin>`` puts the link at the
    thruster's position (FLU) with its x axis along the thrust direction (rpy = 0, −asin d_z,
    atan2(d_y, d_x)), and the plugin: command clamped to [``clampMin``, ``clampMax``] (the
    command limits), × ``gain`` (1), ``dynamics`` (``FirstOrder`` with ``timeConstant``, or
    ``ZeroOrder``), ``conversion`` to thrust, clamped to [``thrustMin``, ``thrustMax``],
    applied as ``AddRelativeForce((thrust, 0, 0))`` along the link's x axis at its CoG.
    Conversions: a table → ``LinearInterp`` of the curve sampled between its points (the
    largest gap to the PCHIP curve is reported); k·n|n| → ``Basic`` (``rotorConstant``),
    asymmetric → ``Bessa`` with deltaL = deltaR = 0 (kL for n < 0, kR for n > 0).
"""
from __future__ import annotations

import math

import numpy as np

from auvmodel.pipeline.exports.common import ExportError, ExportReport, fmt, vec_flu
from auvmodel.pipeline.vehicle.thrusters import Thruster, thrusters_from_block
from auvmodel.pipeline.exports.xml_text import numbers, sub

PROPELLER_MASS = 1e-3          # [kg] per propeller link (UUV Simulator's snippet uses 0.001)
PROPELLER_INERTIA = 1e-6       # [kg m^2]
GZ_PLUGIN = ("gz-sim-thruster-system", "gz::sim::systems::Thruster")
UUV_PLUGIN = "libuuv_thruster_ros_plugin.so"


def _thrusters(spec: dict, report: ExportReport):
    th = thrusters_from_block(spec["actuators"])
    origin = np.asarray(report.link_origin, float)
    if np.any(origin != 0):
        report.notes.append("thruster positions taken relative to the link origin")
    return th, origin


def _inertial(link, sdf: bool) -> None:
    inertial = sub(link, "inertial")
    if sdf:
        sub(inertial, "mass", fmt(PROPELLER_MASS))
        it = sub(inertial, "inertia")
        for k in ("ixx", "iyy", "izz"):
            sub(it, k, fmt(PROPELLER_INERTIA))
        for k in ("ixy", "ixz", "iyz"):
            sub(it, k, "0")
        return
    sub(inertial, "origin", xyz="0 0 0", rpy="0 0 0")
    sub(inertial, "mass", value=fmt(PROPELLER_MASS))
    sub(inertial, "inertia", ixx=fmt(PROPELLER_INERTIA), iyy=fmt(PROPELLER_INERTIA),
         izz=fmt(PROPELLER_INERTIA), ixy="0", ixz="0", iyz="0")


def add_gz_thrusters(model, spec: dict, link_name: str, rho: float, report: ExportReport,
                     command: str = "force") -> None:
    """Append the propeller links, joints and Thruster plugins to an SDF ``<model>``."""
    if command not in ("force", "angvel"):
        raise ExportError(f"gz-sim thruster command must be 'force' or 'angvel', not "
                          f"{command!r}")
    th, origin = _thrusters(spec, report)
    for t in th.thrusters:
        link_n, joint_n = f"thruster_{t.name}", f"thruster_{t.name}_joint"
        link = sub(model, "link", name=link_n)
        sub(link, "pose", numbers(vec_flu(t.position - origin)) + " 0 0 0")
        _inertial(link, sdf=True)
        joint = sub(model, "joint", name=joint_n, type="revolute")
        sub(joint, "parent", link_name)
        sub(joint, "child", link_n)
        axis = sub(joint, "axis")
        sub(axis, "xyz", numbers(vec_flu(t.direction)))
        lim = sub(axis, "limit")
        sub(lim, "lower", "-1e+16")
        sub(lim, "upper", "1e+16")
        plugin = sub(model, "plugin", filename=GZ_PLUGIN[0], name=GZ_PLUGIN[1])
        sub(plugin, "joint_name", joint_n)
        sub(plugin, "fluid_density", fmt(rho))
        c = spec["actuators"]["thrusters"][t.name]["curve"]
        if command == "angvel":
            if c["kind"] != "gz":
                raise ExportError(f"thruster {t.name}: gz-sim's angular-velocity mode needs "
                                  "the gz-form curve (thrust_coefficient, propeller_diameter)",
                                  hint="export in force mode (thrust commands in N)")
            lo, hi = t.command_limits
        else:
            lo, hi = t.thrust_limits
        sub(plugin, "use_angvel_cmd", "true" if command == "angvel" else "false")
        sub(plugin, "max_thrust_cmd", fmt(hi))
        sub(plugin, "min_thrust_cmd", fmt(lo))
        if c["kind"] == "gz":
            if not math.isclose(c["fluid_density"], rho, rel_tol=1e-12):
                report.warn(f"thruster {t.name}: its gz coefficient was given for rho = "
                            f"{c['fluid_density']:g}, the export's fluid is {rho:g}")
            sub(plugin, "thrust_coefficient", fmt(c["thrust_coefficient"]))
            sub(plugin, "propeller_diameter", fmt(c["propeller_diameter"]))
        sub(plugin, "velocity_control", "true")
        if t.time_constant:
            report.notes.append(f"thruster {t.name}: gz-sim applies thrust without lag; the "
                                f"time constant {t.time_constant:g} s is not exported")
    if any(c["curve"]["kind"] != "gz" for c in spec["actuators"]["thrusters"].values()):
        report.notes.append("gz-sim thrusters in force mode: commands are thrusts [N], clamped "
                            "to the thrust limits; the propeller spin uses gz-sim's default "
                            "coefficient where the spec has none (it does not change the thrust)")
    report.notes.append(f"{len(th.thrusters)} propeller links of {PROPELLER_MASS:g} kg each "
                        "(no collision: no buoyancy of their own)")


def _conversion(plugin, t: Thruster, curve: dict, samples: int, report: ExportReport) -> None:
    conv = sub(plugin, "conversion")
    kind = curve["kind"]
    if kind == "table":
        x, y, gap = linear_samples(t, samples)
        sub(conv, "type", "LinearInterp")
        sub(conv, "inputValues", numbers(x))
        sub(conv, "outputValues", numbers(y))
        report.notes.append(f"thruster {t.name}: LinearInterp of {len(x)} samples, within "
                            f"{gap:.3g} N of the PCHIP curve")
        return
    kf, kr = t.curve.k_forward, t.curve.k_reverse
    if kf == kr:
        sub(conv, "type", "Basic")
        sub(conv, "rotorConstant", fmt(kf))
    else:
        sub(conv, "type", "Bessa")
        for tag, v in (("rotorConstantL", kr), ("rotorConstantR", kf), ("deltaL", 0.0),
                       ("deltaR", 0.0)):
            sub(conv, tag, fmt(v))


def linear_samples(t: Thruster, per_interval: int = 8) -> tuple[np.ndarray, np.ndarray, float]:
    """Commands and thrusts for ``LinearInterp`` over the command limits, and the largest gap
    [N] between its linear interpolation and the curve (checked 16× finer)."""
    c = t.curve
    lo, hi = t.command_limits
    nodes = {0.0, lo, hi}
    for sign, pts in ((1, c.forward), (-1, c.reverse)):
        if pts is not None:
            nodes |= {sign * x for x in pts[0] if lo <= sign * x <= hi}
    nodes = np.array(sorted(nodes))
    x = [nodes[0]]
    for a, b in zip(nodes[:-1], nodes[1:]):
        inside_band = max(abs(a), abs(b)) <= c.dead_band
        n = 1 if inside_band else per_interval
        x += list(np.linspace(a, b, n + 1)[1:])
    x = np.array(x)
    y = np.array([t.thrust_at(v) for v in x])
    fine = np.linspace(lo, hi, 16 * len(x))
    gap = float(np.max(np.abs(np.interp(fine, x, y) - [t.thrust_at(v) for v in fine])))
    return x, y, gap


def add_uuv_thrusters(robot, spec: dict, link_name: str, report: ExportReport,
                      samples: int = 8) -> None:
    """Append the thruster links, joints and plugins to the UUV export's ``<robot>``."""
    th, origin = _thrusters(spec, report)
    prefix = link_name.rsplit("/", 1)[0] + "/" if "/" in link_name else ""
    for k, t in enumerate(th.thrusters):
        link_n = f"{prefix}thruster_{t.name}"
        joint_n = f"{link_n}_joint"
        d = vec_flu(t.direction)
        rpy = (0.0, -math.asin(max(-1.0, min(1.0, d[2]))), math.atan2(d[1], d[0]))
        joint = sub(robot, "joint", name=joint_n, type="continuous")
        sub(joint, "origin", xyz=numbers(vec_flu(t.position - origin)), rpy=numbers(rpy))
        sub(joint, "axis", xyz="1 0 0")
        sub(joint, "parent", link=link_name)
        sub(joint, "child", link=link_n)
        link = sub(robot, "link", name=link_n)
        _inertial(link, sdf=False)
        # Gazebo classic ignores the pose of a joint whose child has no collision (the
        # UUV Simulator thruster snippet says so): a vanishing cylinder
        col = sub(link, "collision")
        sub(col, "origin", xyz="0 0 0", rpy="0 0 0")
        sub(sub(col, "geometry"), "cylinder", length="1e-06", radius="1e-06")
        gz = sub(robot, "gazebo")
        plugin = sub(gz, "plugin", name=f"{t.name}_thruster_model", filename=UUV_PLUGIN)
        sub(plugin, "linkName", link_n)
        sub(plugin, "jointName", joint_n)
        sub(plugin, "thrusterID", str(k))
        sub(plugin, "gain", "1")
        sub(plugin, "clampMin", fmt(t.command_limits[0]))
        sub(plugin, "clampMax", fmt(t.command_limits[1]))
        sub(plugin, "thrustMin", fmt(t.thrust_limits[0]))
        sub(plugin, "thrustMax", fmt(t.thrust_limits[1]))
        sub(plugin, "thrust_efficiency", "1")
        sub(plugin, "propeller_efficiency", "1")
        dyn = sub(plugin, "dynamics")
        if t.time_constant:
            sub(dyn, "type", "FirstOrder")
            sub(dyn, "timeConstant", fmt(t.time_constant))
        else:
            sub(dyn, "type", "ZeroOrder")
        _conversion(plugin, t, spec["actuators"]["thrusters"][t.name]["curve"], samples,
                    report)
    report.notes.append(f"{len(th.thrusters)} thrusters: joint origins in the FLU frame of "
                        f"{link_name}, thrust along each thruster link's x axis; commands in "
                        "the thrusters' own units (clampMin/Max), thrust in N (thrustMin/Max)")


__all__ = ["add_gz_thrusters", "add_uuv_thrusters", "linear_samples"]
