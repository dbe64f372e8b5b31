"""The exported thruster blocks, read back through the consumers' force laws transcribed from
their source code, against the spec's τ = T·f(c) (pipeline/exports/thrusters.py).

gz-sim ``src/systems/thruster/Thruster.cc``: ``OnCmdThrust`` clamps the command to
[min_thrust_cmd, max_thrust_cmd]; ``AngularVelToThrust`` = thrust_coefficient·D⁴·|ω|ω·ρ;
``PreUpdate`` applies ``unitVector * thrust`` with ``Link::AddWorldWrench`` (at the link
origin) of the joint's child link, unitVector = the joint axis rotated by the link's pose
(joint pose identity), normalised.
UUV Simulator ``ThrusterPlugin.cc::Update``: clamp [clampMin, clampMax], × gain, dynamics
(``Dynamics.cc``: ZeroOrder returns the input; FirstOrder state·α + (1 − α)·cmd, α =
e^(−dt/τ)), × propeller_efficiency, conversion (``ThrusterConversionFcn.cc``: Basic k·|x|x,
Bessa, LinearInterp by ``std::map::lower_bound``), × thrust_efficiency, clamp [thrustMin,
thrustMax], ``AddRelativeForce((thrust, 0, 0))`` on the thruster link: along its x axis (the
joint origin's rpy, URDF R = Rz·Ry·Rx) at its CoG (inertial origin 0: the link origin).
"""
from __future__ import annotations

import math
import warnings
import xml.etree.ElementTree as ET

import numpy as np
import pytest

from auvmodel.pipeline.exports.common import ExportError, ExportReport, export
from auvmodel.pipeline.exports.thrusters import add_gz_thrusters, linear_samples
from auvmodel.pipeline.stages.thrusters import put_actuators, spec_thrusters
from auvmodel.pipeline.simulation.actuated import ActuatorChain

from conftest import decoupled_spec
from test_pipeline_thruster_sim import actuated_spec

FLU_FRD = np.diag([1.0, -1.0, -1.0, 1.0, -1.0, -1.0])
RTOL = 1e-10          # the exports write numbers to 12 significant digits (common.rounded)


def _floats(text: str) -> np.ndarray:
    return np.array([float(x) for x in text.split()])


# --- gz-sim -------------------------------------------------------------------------------

def gz_wrench(sdf_text: str, commands: dict[str, float]) -> np.ndarray:
    """The wrench [FRD, about the model origin] the gz-sim Thruster systems apply."""
    model = ET.fromstring(sdf_text).find("model")
    links = {e.get("name"): e for e in model.findall("link")}
    joints = {e.get("name"): e for e in model.findall("joint")}
    total = np.zeros(6)
    for p in model.findall("plugin"):
        if p.get("name") != "gz::sim::systems::Thruster":
            continue
        assert p.get("filename") == "gz-sim-thruster-system"
        joint = joints[p.findtext("joint_name")]
        assert joint.find("pose") is None                       # joint pose: identity
        pose = _floats(links[joint.findtext("child")].findtext("pose"))
        assert np.all(pose[3:] == 0)                            # link not rotated
        axis = _floats(joint.find("axis").findtext("xyz"))
        unit = axis / np.linalg.norm(axis)                      # .Normalize()
        name = joint.findtext("child").removeprefix("thruster_")
        lo, hi = float(p.findtext("min_thrust_cmd")), float(p.findtext("max_thrust_cmd"))
        c = min(max(commands[name], lo), hi)                    # gz::math::clamp
        if p.findtext("use_angvel_cmd") == "true":
            thrust = (float(p.findtext("thrust_coefficient"))
                      * float(p.findtext("propeller_diameter")) ** 4 * abs(c) * c
                      * float(p.findtext("fluid_density")))
        else:
            thrust = c
        force = unit * thrust
        total += np.r_[force, np.cross(pose[:3], force)]        # at the link origin
    return FLU_FRD @ total


def test_gz_thrusters_force_mode_against_the_consumer(tmp_path):
    spec = actuated_spec(tmp_path, tc=0.15)
    th = spec_thrusters(spec)
    path = tmp_path / "v.sdf"
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        report = export(spec, "gz-sim", path)
    text = path.read_text()
    rng = np.random.default_rng(1)
    for _ in range(10):                  # thrust commands [N], some beyond the limits
        f = rng.uniform(th.f_min - 3, th.f_max + 3)
        got = gz_wrench(text, dict(zip(th.names, f)))
        np.testing.assert_allclose(got, th.matrix @ np.clip(f, th.f_min, th.f_max),
                                   rtol=RTOL, atol=1e-12)
    # the thrust limits replace gz-sim's ±1000 N defaults; the lag is reported, not exported
    assert "<max_thrust_cmd>10</max_thrust_cmd>" in text
    assert "<min_thrust_cmd>-7.0711</min_thrust_cmd>" in text
    assert any("without lag" in n for n in report.notes)


def test_gz_thrusters_angular_velocity_mode(tmp_path):
    layout = tmp_path / "gz.yaml"
    layout.write_text("auvmodel_thrusters: 1\nthrusters:\n"
                      "  - {name: A, position: [0.2, 0.05, 0.1], direction: [1, 0.2, 0.3], "
                      "thrust_coefficient: 0.02, propeller_diameter: 0.08, "
                      "command_limits: [-250, 300]}\n"
                      "  - {name: B, position: [-0.3, 0.0, -0.1], azimuth_deg: 30, "
                      "elevation_deg: -20, thrust_coefficient: 0.015, propeller_diameter: "
                      "0.1, thrust_limits: [-12, 12]}\n")
    spec = put_actuators(decoupled_spec(), str(layout), "test")
    th = spec_thrusters(spec)
    model = ET.Element("model", name="m")
    add_gz_thrusters(model, spec, "base_link", 1000.0, ExportReport("gz-sim"), "angvel")
    text = ET.tostring(ET.Element("sdf"), encoding="unicode").replace(
        "<sdf />", "<sdf>" + ET.tostring(model, encoding="unicode") + "</sdf>")
    for cmd in ({"A": 150.0, "B": -90.0}, {"A": -400.0, "B": 500.0}):
        f = th.thrusts_at([cmd["A"], cmd["B"]])
        np.testing.assert_allclose(gz_wrench(text, cmd), th.matrix @ f, rtol=RTOL, atol=1e-12)
    # the direction was normalised, and said so
    assert any("normalised" in a for a in spec["provenance"]["assumptions"])
    tspec = actuated_spec(tmp_path)
    with pytest.raises(ExportError, match="angular-velocity mode needs"):
        add_gz_thrusters(ET.Element("model"), tspec, "base_link", 1023.0,
                         ExportReport("gz-sim"), "angvel")


# --- UUV Simulator ------------------------------------------------------------------------

def _rpy(r, p, y) -> np.ndarray:
    cr, sr, cp, sp, cy, sy = (math.cos(r), math.sin(r), math.cos(p), math.sin(p),
                              math.cos(y), math.sin(y))
    rz = np.array([[cy, -sy, 0], [sy, cy, 0], [0, 0, 1]])
    ry = np.array([[cp, 0, sp], [0, 1, 0], [-sp, 0, cp]])
    rx = np.array([[1, 0, 0], [0, cr, -sr], [0, sr, cr]])
    return rz @ ry @ rx


def _linear_interp(inputs, outputs, cmd: float) -> float:
    table = dict(zip(inputs, outputs))              # std::map: keys sorted, last one kept
    keys = sorted(table)
    later = [k for k in keys if not k < cmd]        # lower_bound
    if not later:
        return table[keys[-1]]
    i1 = later[0]
    if i1 == keys[0]:
        return table[i1]
    i0 = keys[keys.index(i1) - 1]
    w1, w0 = cmd - i0, i1 - cmd
    return (table[i0] * w0 + table[i1] * w1) / (w0 + w1)


def _convert(conv, x: float) -> float:
    kind = conv.findtext("type")
    if kind == "Basic":
        return float(conv.findtext("rotorConstant")) * abs(x) * x
    if kind == "Bessa":
        kl, kr = float(conv.findtext("rotorConstantL")), float(conv.findtext("rotorConstantR"))
        dl, dr = float(conv.findtext("deltaL")), float(conv.findtext("deltaR"))
        basic = x * abs(x)
        return kl * (basic - dl) if basic <= dl else kr * (basic - dr) if basic >= dr else 0.0
    assert kind == "LinearInterp"
    return _linear_interp(_floats(conv.findtext("inputValues")),
                          _floats(conv.findtext("outputValues")), x)


def uuv_wrench(xacro_text: str, commands: dict[str, float]) -> np.ndarray:
    """The steady wrench [FRD, about the hull link origin] of the UUV thruster plugins."""
    robot = ET.fromstring(xacro_text)
    joints = {j.find("child").get("link"): j for j in robot.findall("joint")}
    total = np.zeros(6)
    for p in robot.iter("plugin"):
        if p.get("filename") != "libuuv_thruster_ros_plugin.so":
            continue
        link = p.findtext("linkName")
        origin = joints[link].find("origin")
        xyz, rpy = _floats(origin.get("xyz")), _floats(origin.get("rpy"))
        inertial = [e for e in robot.findall("link") if e.get("name") == link][0].find(
            "inertial/origin")
        assert _floats(inertial.get("xyz")).tolist() == [0, 0, 0]     # CoG at the origin
        c = commands[link.removeprefix("thruster_")]
        c = max(min(c, float(p.findtext("clampMax"))), float(p.findtext("clampMin")))
        state = float(p.findtext("gain")) * c                         # steady: any dynamics
        state *= float(p.findtext("propeller_efficiency"))
        thrust = float(p.findtext("thrust_efficiency")) * _convert(p.find("conversion"), state)
        thrust = min(max(thrust, float(p.findtext("thrustMin"))), float(p.findtext("thrustMax")))
        force = _rpy(*rpy)[:, 0] * thrust                             # AddRelativeForce x
        total += np.r_[force, np.cross(xyz, force)]
    return FLU_FRD @ total


def test_uuv_thrusters_against_the_consumer(tmp_path):
    spec = actuated_spec(tmp_path, tc=0.15)
    th = spec_thrusters(spec)
    path = tmp_path / "v_uuv.urdf.xacro"
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        export(spec, "uuv", path)
    text = path.read_text()
    # at the measured commands (and in the dead band) the consumer's table is exact
    for c in (120.0, -120.0, 60.0, -30.0, 10.0, 0.0, 200.0, -500.0):
        cmd = dict.fromkeys(th.names, c)
        np.testing.assert_allclose(uuv_wrench(text, cmd), th.matrix @ th.thrusts_at([c] * 6),
                                   rtol=RTOL, atol=1e-12)
    # between them LinearInterp is within the sampling gap the export reports
    gap = max(linear_samples(t)[2] for t in th.thrusters)
    assert gap < 5e-3
    rng = np.random.default_rng(7)
    for _ in range(20):
        c = rng.uniform(-130, 130, 6)
        got = uuv_wrench(text, dict(zip(th.names, c)))
        want = th.matrix @ th.thrusts_at(c)
        assert np.max(np.abs(got - want)) <= 2 * gap * np.max(np.abs(th.matrix)) + 1e-9
    # first-order dynamics: the plugin's update is the chain's step
    plug = [p for p in ET.fromstring(text).iter("plugin") if p.findtext("linkName") ==
            "thruster_H1"][0]
    assert plug.find("dynamics").findtext("type") == "FirstOrder"
    tau = float(plug.find("dynamics").findtext("timeConstant"))
    chain = ActuatorChain(th, lambda t: np.full(6, 1.0))
    c_d = th.commands_for(np.full(6, 1.0))
    _, c1 = chain.step(np.zeros(6), np.zeros(6), 0.05)
    alpha = math.exp(-0.05 / tau)
    np.testing.assert_allclose(c1, 0 * alpha + (1 - alpha) * c_d, rtol=1e-14)


def test_uuv_fitted_curves_become_basic_and_bessa(tmp_path):
    layout = tmp_path / "q.yaml"
    layout.write_text("auvmodel_thrusters: 1\nthrusters:\n"
                      "  - {name: S, position: [0.1, 0.1, 0.05], direction: [0, 1, 1], "
                      "quadratic: [0.002, 0.002], command_limits: [-80, 80]}\n"
                      "  - {name: Q, position: [-0.2, 0, 0], direction: [1, 0, 0], "
                      "quadratic: [0.003, 0.0015], command_limits: [-60, 90]}\n")
    spec = put_actuators(decoupled_spec(), str(layout), "test")
    th = spec_thrusters(spec)
    path = tmp_path / "q_uuv.urdf.xacro"
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        export(spec, "uuv", path)
    text = path.read_text()
    assert "<type>Basic</type>" in text and "<type>Bessa</type>" in text
    for c in ([50.0, -40.0], [-100.0, 120.0], [0.0, -60.0]):
        np.testing.assert_allclose(uuv_wrench(text, dict(zip(th.names, c))),
                                   th.matrix @ th.thrusts_at(c), rtol=RTOL, atol=1e-12)
