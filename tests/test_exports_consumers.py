"""The consumers' force laws, written here from their source code, fed the exported files,
against auvmodel's own model (``VehicleModel``): damping, added-mass inertia, restoring force
and righting moment at a tilt.

Sources (read for these laws; no code copied):

* gz-sim Hydrodynamics: ``src/systems/hydrodynamics/HydrodynamicsUtils.hh``
  ``buildDampingMatrix`` (gazebosim/gz-sim 168854293e108d08b7dd761513a541c22d94b045):
  D(i, j) = −lin[i][j] − Σ_k quadAbs[i][j][k]·|v_k| − Σ_k quad[i][j][k]·v_k over the names
  ``"xyzkmn"[i] + "UVWPQR"[j] (+ "abs" + "UVWPQR"[k])``; ``Hydrodynamics.cc``
  (6a4d78602e8ff2669d42af539276f93fd77036ea): the wrench D·v (and −Ma·v̇ for the legacy
  ``<xDotU>`` terms) is added to kTotalWrench and −kTotalWrench applied at the link origin
  (``Link::AddWorldWrench``: "ExternalWorldWrenchCmd applies the force at the link origin"),
  state = the link-origin velocity in the link frame.
* gz-physics DART ``dartsim/src/AddedMassFeatures.cc`` (0ab6a7168685f15065f85922837ef31d45aa244b):
  ``<fluid_added_mass>`` is a body welded at the link frame, so the spatial inertia about the
  link origin is M_RB(mass, CoM pose, inertia about the CoM) + M_A.
* gz-sim Buoyancy ``src/systems/buoyancy/Buoyancy.cc`` (e6eab88cd01b58ef3002da8d3a8ee01d1cb859c7):
  uniform density: V = Σ collision volumes, centre = volume-weighted collision positions;
  force −ρ·V·gravity, torque (R·centre) × force, at the link origin.
* UUV Simulator ``uuv_gazebo_plugins/src/HydrodynamicModel.cc`` (uuvsimulator/uuv_simulator
  bea0a1b7da797dd5b443b1778172a69af320890d) ``HMFossen``: velRel = ToNED(FLU velocities);
  D = −DLin − u·DLinForwardSpeed, D(i, i) += −DNonLin(i, i)·|v_i|; damping = −D·velRel,
  added = −Ma·acc, back with FromNED, ``AddRelativeForce``/``AddRelativeTorque`` (at the CG:
  Gazebo classic's ODE body frame, ``gazebo/physics/ode/ODELink.cc``).
* UUV ``BuoyantObject.cc`` (3963f4f37461b5fbdfbffcbdbf9c5d60120c2b1c): submerged force
  (0, 0, V·ρ·g) in the world, ``AddForceAtRelativePosition(force, cob)``: cob relative to the
  CG (dBodyAddForceAtRelPos), link axes.
"""
from __future__ import annotations

import re
import warnings
import xml.etree.ElementTree as ET

import numpy as np
import pytest
import yaml

from auvmodel.parsers.errors import AuvModelWarning
from auvmodel.pipeline.api import VehicleModel
from auvmodel.pipeline.core import spec as specs
from auvmodel.pipeline.exports.common import ExportError, ExportWarning, export
from auvmodel.pipeline.stages import damping_merge
from auvmodel.pipeline.stages.added_mass_spec import update_spec
from auvmodel.pipeline.stages.damping_matrix import put_coupling
from auvmodel.pipeline.stages.rigid_body import put_rigid_body
from auvmodel.pipeline.added_mass.sources import AddedMassSource, checks_block
from auvmodel.pipeline.vehicle.kinematics import rotation

DOFS = ("surge", "sway", "heave", "roll", "pitch", "yaw")
T6 = np.diag([1.0, -1.0, -1.0, 1.0, -1.0, -1.0])
F3 = np.diag([1.0, -1.0, -1.0])
G = 9.81


def skew(r):
    return np.array([[0, -r[2], r[1]], [r[2], 0, -r[0]], [-r[1], r[0], 0]], float)


def H(r):
    h = np.eye(6)
    h[:3, 3:] = skew(r).T
    return h


def vehicle_spec(r_g, r_b, *, lin, quad, ma, lin_x=None, quad_x=None, mass=30.0,
                 volume=0.0302, moments=(0.9, 2.1, 2.3), rho=1000.0, dims=None):
    spec = specs.new_spec("probe", rho, G)
    for k, dof in enumerate(DOFS):
        spec = specs.put_damping_source(spec, dof, "cfd", {
            "symmetric": {"linear": lin[k], "quadratic": quad[k], "half_difference": [0, 0],
                          "speed_range": [0.0, 1.0], "ci95": {"linear": None,
                                                              "quadratic": None}},
            "rho": None}, "fit-damping")
        damping_merge.remerge(spec, dof)
    if lin_x is not None or quad_x is not None:
        spec = put_coupling(spec, "cfd-steady", lin_x, quad_x, "cfd steady")
    spec = put_rigid_body(spec, "test", mass=mass, r_g=r_g, moments=moments,
                          products=(0.05, -0.02, 0.01), volume=volume, r_b=r_b,
                          dimensions=dims)
    block = {"kind": "test", "matrix": np.asarray(ma).tolist(), "checks": checks_block(ma, .01),
             "conventions": {"axes": "fossen", "transfer": {"r": [0, 0, 0], "assumed": False}}}
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", AuvModelWarning)
        return update_spec(spec, [AddedMassSource("bem", np.asarray(ma), block)], "test")


def full_ma():
    rng = np.random.default_rng(3)
    a = rng.normal(size=(6, 6)) * 0.6
    return np.diag([12.0, 25.0, 31.0, 0.8, 2.2, 1.9]) + 0.5 * (a + a.T) * np.array(
        [1, 1, 1, .2, .2, .2])[:, None] * np.array([1, 1, 1, .2, .2, .2])[None, :]


LIN = [5.0, 9.0, 12.0, 0.6, 1.1, 0.9]
QUAD = [40.0, 80.0, 95.0, 1.4, 3.0, 2.5]
LIN_X = np.zeros((6, 6))
LIN_X[1, 5], LIN_X[5, 1], LIN_X[2, 4], LIN_X[0, 2] = 1.3, 0.4, -0.7, 0.5
QUAD_X = np.zeros((6, 6))
QUAD_X[1, 5], QUAD_X[5, 1], QUAD_X[0, 1] = 2.0, 0.3, 4.0
R_G, R_B = (0.02, -0.01, 0.05), (0.01, 0.005, -0.03)
NU = np.array([0.8, -0.3, 0.25, 0.2, -0.15, 0.35])
NU_DOT = np.array([0.3, -0.2, 0.1, 0.5, -0.4, 0.2])
ETA = np.array([0.0, 0.0, 0.0, 0.2, -0.12, 0.4])


def quiet(fn, *a, **k):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", AuvModelWarning)
        return fn(*a, **k)


# ---- gz-sim: Hydrodynamics, DART fluid added mass, Buoyancy --------------------------------

TERM = re.compile(r"^([xyzkmn])(Dot)?([UVWPQR])(?:(abs)?([UVWPQR]))?$")


def gz_plugin_arrays(plugin):
    """The arrays Hydrodynamics::Configure loads from the plugin's elements."""
    lin, quad_abs, quad, ma = np.zeros((6, 6)), np.zeros((6, 6, 6)), np.zeros((6, 6, 6)), \
        np.zeros((6, 6))
    for e in plugin:
        m = TERM.match(e.tag)
        if not m:
            continue
        i, j = "xyzkmn".index(m.group(1)), "UVWPQR".index(m.group(3))
        v = float(e.text)
        if m.group(2):
            ma[i, j] = v
        elif m.group(5) is None:
            lin[i, j] = v
        elif m.group(4):
            quad_abs[i, j, "UVWPQR".index(m.group(5))] = v
        else:
            quad[i, j, "UVWPQR".index(m.group(5))] = v
    return lin, quad_abs, quad, ma


def gz_damping_wrench(plugin, state):
    """−(D·state), D from buildDampingMatrix: the damping part of the applied wrench."""
    lin, qa, q, _ = gz_plugin_arrays(plugin)
    d = -lin - np.einsum("ijk,k->ij", qa, np.abs(state)) - np.einsum("ijk,k->ij", q, state)
    return -(d @ state)


def gz_spatial_inertia(link):
    """DART's spatial inertia about the link origin, SDF order [linear; angular], FLU."""
    inertial = link.find("inertial")
    m = float(inertial.findtext("mass"))
    c = np.array([float(x) for x in inertial.findtext("pose").split()[:3]])
    it = {k: float(inertial.findtext(f"inertia/{k}")) for k in
          ("ixx", "ixy", "ixz", "iyy", "iyz", "izz")}
    i_c = np.array([[it["ixx"], it["ixy"], it["ixz"]], [it["ixy"], it["iyy"], it["iyz"]],
                    [it["ixz"], it["iyz"], it["izz"]]])
    m_rb = np.zeros((6, 6))
    m_rb[:3, :3] = m * np.eye(3)
    m_rb[:3, 3:] = -m * skew(c)
    m_rb[3:, :3] = m * skew(c)
    m_rb[3:, 3:] = i_c - m * skew(c) @ skew(c)
    fam = link.find("inertial/fluid_added_mass")
    keys = ("xx", "xy", "xz", "xp", "xq", "xr", "yy", "yz", "yp", "yq", "yr", "zz", "zp",
            "zq", "zr", "pp", "pq", "pr", "qq", "qr", "rr")
    ma = np.zeros((6, 6))
    for k, (a, b) in zip(keys, zip(*np.triu_indices(6))):
        ma[a, b] = ma[b, a] = float(fam.findtext(k))
    return m_rb, ma, m, c


def gz_restoring_wrench(link, rho, eta):
    """Weight at the CoM and the Buoyancy system's force, wrench about the link origin, FLU."""
    _, _, m, c = gz_spatial_inertia(link)
    r_gz = F3 @ rotation(*eta[3:]) @ F3           # body FLU → gz world (z up)
    gravity = np.array([0.0, 0.0, -G])
    vol, centre = 0.0, np.zeros(3)
    for coll in link.findall("collision"):
        r = float(coll.findtext("geometry/sphere/radius"))
        v = 4.0 / 3.0 * np.pi * r ** 3
        vol += v
        centre += v * np.array([float(x) for x in coll.findtext("pose").split()[:3]])
    centre /= vol
    buoy_w = -rho * vol * gravity
    weight_b, buoy_b = r_gz.T @ (m * gravity), r_gz.T @ buoy_w
    return np.r_[weight_b + buoy_b, np.cross(c, weight_b) + np.cross(centre, buoy_b)]


@pytest.fixture
def coupled():
    return vehicle_spec(R_G, R_B, lin=LIN, quad=QUAD, ma=full_ma(), lin_x=LIN_X, quad_x=QUAD_X)


def test_gz_sim_laws_give_auvmodels_wrench(tmp_path, coupled):
    """r_g ≠ r_b, r_g ≠ 0 at the link origin, full 6×6 M_A, off-diagonal D_L and D_Q."""
    v = quiet(VehicleModel, coupled)
    p = tmp_path / "v.sdf"
    quiet(export, coupled, "gz-sim", p)
    root = ET.parse(p).getroot()
    link, plugin = root.find("model/link"), root.find("model/plugin")
    # damping: the plugin's wrench (FLU) back in FRD equals −D(ν)ν
    tau = T6 @ gz_damping_wrench(plugin, T6 @ NU)
    np.testing.assert_allclose(tau, -v.D(NU) @ NU, rtol=1e-10, atol=1e-10)
    assert np.max(np.abs(v.D_L - np.diag(np.diag(v.D_L)))) == pytest.approx(1.3)
    # added-mass inertia: DART's M_RB + M_A about the link origin equals the spec's M
    m_rb, ma, _, _ = gz_spatial_inertia(link)
    np.testing.assert_allclose(T6 @ (m_rb + ma) @ T6, v.M, rtol=1e-10, atol=1e-9)
    np.testing.assert_allclose(T6 @ (m_rb + ma) @ T6 @ NU_DOT, v.M @ NU_DOT, atol=1e-9)
    # restoring force and righting moment at a tilt
    np.testing.assert_allclose(T6 @ gz_restoring_wrench(link, 1000.0, ETA), -v.g(ETA),
                               rtol=1e-9, atol=1e-9)
    assert abs(v.g(ETA)[3]) > 1.0                                  # a real righting moment


def test_gz_sim_legacy_added_mass_law(tmp_path, coupled):
    v = quiet(VehicleModel, coupled)
    p = tmp_path / "v.sdf"
    quiet(export, coupled, "gz-sim", p, gz_version="fortress")
    plugin = ET.parse(p).getroot().find("model/plugin")
    ma_plugin = gz_plugin_arrays(plugin)[3]
    # kAmassVec = −Ma·v̇ joins kTotalWrench, −kTotalWrench is applied: +Ma·v̇ (Ma negative)
    force_flu = +ma_plugin @ (T6 @ NU_DOT)
    np.testing.assert_allclose(T6 @ force_flu, -v.M_A @ NU_DOT, rtol=1e-10, atol=1e-10)
    np.testing.assert_allclose(T6 @ gz_damping_wrench(plugin, T6 @ NU), -v.D(NU) @ NU,
                               rtol=1e-10, atol=1e-10)


# ---- UUV Simulator: HMFossen, BuoyantObject ---------------------------------------------

def uuv_arrays(path):
    link = ET.parse(path).getroot().find("gazebo/plugin/link")
    hm = link.find("hydrodynamic_model")
    nums = lambda tag: np.array([float(x) for x in hm.findtext(tag).split()])  # noqa: E731
    ma = nums("added_mass").reshape(6, 6)
    lin = nums("linear_damping")
    lin = np.diag(lin) if lin.size == 6 else lin.reshape(6, 6)
    quad = nums("quadratic_damping")
    quad = np.diag(quad) if quad.size == 6 else quad.reshape(6, 6)
    cob = np.array([float(x) for x in link.findtext("center_of_buoyancy").split()])
    return ma, lin, quad, cob, float(link.findtext("volume")), link


def uuv_wrench_at_cg(path, nu_cg_frd, nu_dot_cg_frd, mass, rho, eta):
    """HMFossen's damping and added-mass wrench and BuoyantObject's restoring, about the CG,
    in FRD (velRel = ToNED(FLU) is FRD; FromNED brings the wrench back)."""
    ma, lin, quad, cob, vol, _ = uuv_arrays(path)
    d = -lin + 0.0
    d[np.diag_indices(6)] += -np.diag(quad) * np.abs(nu_cg_frd)
    damping = -d @ nu_cg_frd
    added = -ma @ nu_dot_cg_frd
    r_w = F3 @ rotation(*eta[3:]) @ F3                    # body FLU → world z up
    weight_b = r_w.T @ np.array([0, 0, -mass * G])        # at the CG: no moment
    buoy_b = r_w.T @ np.array([0, 0, vol * rho * G])      # at cob, relative to the CG
    restoring_flu = np.r_[weight_b + buoy_b, np.cross(cob, buoy_b)]
    return damping, added, T6 @ restoring_flu


def test_uuv_laws_give_auvmodels_wrench_with_the_link_at_the_cg(tmp_path):
    """The spec about its CG (UUV's link origin), r_b ≠ r_g, full M_A and D_L coupling."""
    spec = vehicle_spec((0, 0, 0), R_B, lin=LIN, quad=QUAD, ma=full_ma(), lin_x=LIN_X)
    v = quiet(VehicleModel, spec)
    p = tmp_path / "v_uuv.urdf.xacro"
    quiet(export, spec, "uuv", p)
    damping, added, restoring = uuv_wrench_at_cg(p, NU, NU_DOT, 30.0, 1000.0, ETA)
    np.testing.assert_allclose(damping, -v.D(NU) @ NU, rtol=1e-10, atol=1e-10)
    np.testing.assert_allclose(added, -v.M_A @ NU_DOT, rtol=1e-10, atol=1e-10)
    np.testing.assert_allclose(restoring, -v.g(ETA), rtol=1e-9, atol=1e-9)


def test_uuv_with_the_cg_off_the_reference_point(tmp_path):
    """r_g ≠ 0 at the spec's reference point: the export moves the link origin to the CG;
    linear damping, added-mass inertia and restoring agree about the reference point."""
    spec = vehicle_spec(R_G, R_B, lin=LIN, quad=[0.0] * 6, ma=full_ma(), lin_x=LIN_X)
    v = quiet(VehicleModel, spec)
    p = tmp_path / "v_uuv.urdf.xacro"
    rep = quiet(export, spec, "uuv", p)
    assert rep.link_origin == pytest.approx(list(R_G))
    h = H(np.array(R_G))                                   # ν_cg = H(r_g) ν
    damping, added, restoring = uuv_wrench_at_cg(p, h @ NU, h @ NU_DOT, 30.0, 1000.0, ETA)
    np.testing.assert_allclose(h.T @ damping, -v.D(NU) @ NU, rtol=1e-10, atol=1e-10)
    ma = uuv_arrays(p)[0]
    m_rb_cg = np.zeros((6, 6))
    m_rb_cg[:3, :3] = 30.0 * np.eye(3)
    m_rb_cg[3:, 3:] = np.array(spec["rigid_body"]["inertia_about_cg"])
    np.testing.assert_allclose(h.T @ (m_rb_cg + ma) @ h, v.M, rtol=1e-10, atol=1e-9)
    np.testing.assert_allclose(h.T @ restoring, -v.g(ETA), rtol=1e-9, atol=1e-9)
    # kept at the reference point instead, the consumer is warned about
    with pytest.warns(ExportWarning, match="not at the CG"):
        export(spec, "uuv", tmp_path / "w.urdf.xacro", link_origin="reference")


def test_uuv_refuses_what_it_cannot_carry(tmp_path, coupled):
    with pytest.raises(ExportError, match="sway-yaw 2"):
        quiet(export, coupled, "uuv", tmp_path / "v.xacro")


# ---- BlueROV2 Heavy (von Benzon et al. 2022, as bluerov2_ignition's configs.yaml) ---------

def bluerov2_heavy():
    """m 13.5 kg, ∇ 0.0134 m³, CB 1 cm above CG, reference point at the CB, ρ 1000; the
    inertia is configs.yaml's (clydemcqueen/bluerov2_ignition 5acfa7e, 0.26 0.23 0.37)."""
    spec = specs.new_spec("bluerov2_heavy", 1000.0, G,
                          {"name": "CB", "position": [0.0, 0.0, 0.0], "assumed": False})
    for dof, lin, quad in zip(DOFS, (13.7, 0, 33, 0, 0.8, 0),
                              (141, 217, 190, 1.19, 0.47, 1.5)):
        spec = specs.put_damping_source(spec, dof, "von-benzon", {
            "symmetric": {"linear": float(lin), "quadratic": float(quad),
                          "half_difference": [0, 0], "speed_range": [0.0, 1.0],
                          "ci95": {"linear": None, "quadratic": None}}, "rho": 1000.0},
            "fit-damping")
        damping_merge.remerge(spec, dof)
    spec = put_rigid_body(spec, "test", mass=13.5, r_g=(0.0, 0.0, 0.01),
                          moments=(0.26, 0.23, 0.37), volume=0.0134, r_b=(0.0, 0.0, 0.0),
                          dimensions=(0.457, 0.575, 0.254))
    ma = np.diag([6.36, 7.12, 18.68, 0.189, 0.135, 0.222])
    block = {"kind": "published", "matrix": ma.tolist(), "checks": checks_block(ma, .01),
             "conventions": {"axes": "fossen", "transfer": {"r": [0, 0, 0], "assumed": False}}}
    return quiet(update_spec, spec, [AddedMassSource("von-benzon", ma, block)], "test")


def test_bluerov2_heavy_gz_sim_values(tmp_path):
    spec = bluerov2_heavy()
    p = tmp_path / "b.sdf"
    quiet(export, spec, "gz-sim", p)
    text = p.read_text()
    root = ET.fromstring(text.split("-->\n")[-1])
    v = {e.tag: e.text for e in root.find("model/plugin")}
    expect = {"xU": "-13.7", "yV": "0", "zW": "-33", "kP": "0", "mQ": "-0.8", "nR": "0",
              "xUabsU": "-141", "yVabsV": "-217", "zWabsW": "-190", "kPabsP": "-1.19",
              "mQabsQ": "-0.47", "nRabsR": "-1.5"}
    assert {k: v[k] for k in expect} == expect
    fam = {e.tag: float(e.text) for e in root.find("model/link/inertial/fluid_added_mass")}
    assert [fam[k] for k in ("xx", "yy", "zz", "pp", "qq", "rr")] == [
        6.36, 7.12, 18.68, 0.189, 0.135, 0.222]
    # the CG 1 cm below the link origin (the CB), the buoyancy sphere centred on it
    assert root.findtext("model/link/inertial/pose") == "0 0 -0.01 0 0 0"
    coll = root.find("model/link/collision")
    assert coll.findtext("pose") == "0 0 0 0 0 0"
    r = float(coll.findtext("geometry/sphere/radius"))
    assert 4 / 3 * np.pi * r ** 3 == pytest.approx(0.0134, rel=1e-11)
    # the Fortress target: the legacy terms, Fossen sign
    quiet(export, spec, "gz-sim", tmp_path / "f.sdf", gz_version="fortress")
    f = ET.fromstring((tmp_path / "f.sdf").read_text().split("-->\n")[-1])
    lv = {e.tag: float(e.text) for e in f.find("model/plugin") if "Dot" in e.tag}
    assert [lv[k] for k in ("xDotU", "yDotV", "zDotW", "kDotP", "mDotQ", "nDotR")] == [
        -6.36, -7.12, -18.68, -0.189, -0.135, -0.222]


def test_bluerov2_heavy_uuv_values_and_righting_moment(tmp_path):
    spec = bluerov2_heavy()
    p = tmp_path / "b_uuv.urdf.xacro"
    with pytest.warns(ExportWarning, match="not at the CG"):
        export(spec, "uuv", p, link_origin="reference")       # matrices about the CB
    ma, lin, quad, cob, vol, link = uuv_arrays(p)
    np.testing.assert_array_equal(np.diag(ma), [6.36, 7.12, 18.68, 0.189, 0.135, 0.222])
    np.testing.assert_array_equal(np.diag(lin), [-13.7, 0, -33, 0, -0.8, 0])
    np.testing.assert_array_equal(np.diag(quad), [-141, -217, -190, -1.19, -0.47, -1.5])
    assert link.findtext("center_of_buoyancy") == "0 0 0.01"      # CB 1 cm above the CG
    assert link.findtext("box/height") == "0.254"
    # BuoyantObject's righting moment at 0.2 rad roll, about the reference point (the CB):
    # W·BG·sin(0.2), as auvmodel's g(η)
    eta = np.array([0, 0, 0, 0.2, 0, 0])
    h = H(np.array([0.0, 0.0, 0.01]))
    _, _, restoring = uuv_wrench_at_cg(p, np.zeros(6), np.zeros(6), 13.5, 1000.0, eta)
    moment = -(h.T @ restoring)[3]
    assert moment == pytest.approx(13.5 * G * 0.01 * np.sin(0.2), rel=1e-12)
    assert moment == pytest.approx(quiet(VehicleModel, spec).g(eta)[3], rel=1e-12)
    assert moment == pytest.approx(0.263, abs=5e-4)
    # the former export wrote the cob about the link origin: "0 0 0" here, and the plugin
    # then puts the buoyancy at the CG: 0.0019 N m
    bad = p.read_text().replace("<center_of_buoyancy>0 0 0.01<", "<center_of_buoyancy>0 0 0<")
    (tmp_path / "old.xacro").write_text(bad)
    _, _, old = uuv_wrench_at_cg(tmp_path / "old.xacro", np.zeros(6), np.zeros(6), 13.5,
                                 1000.0, eta)
    assert -(h.T @ old)[3] == pytest.approx(0.0019, abs=1e-4)
    params = yaml.safe_load(p.with_name("b_uuv_params.yaml").read_text())
    assert params["cog"] == [0.0, 0.0, -0.01] and params["cob"] == [0.0, 0.0, 0.0]
    assert params["volume"] == 0.0134


def test_numbers_are_shortest_round_trip_of_12_digits(tmp_path):
    spec = vehicle_spec((0, 0, 0.1), (0, 0, 0), lin=[0.171, 0.1 + 0.2, 1, 1, 1, 1],
                        quad=[1.0] * 6, ma=np.diag([1.0, 2, 3, 0.1, 0.2, 0.3]))
    p = tmp_path / "v.sdf"
    quiet(export, spec, "gz-sim", p, link_origin=(0.1, 0.0, 0.0))
    text = p.read_text()
    assert "<xU>-0.171</xU>" in text and "<yV>-0.3</yV>" in text
    assert "0.17099999999999999" not in text and "0.30000000000000004" not in text
    assert not re.search(r"e-1[3-9]<", text)                     # no 1e-16 noise
