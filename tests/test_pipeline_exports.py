"""Exports: each file read back with a real parser and checked against the spec."""
from __future__ import annotations

import copy
import json
import warnings
import xml.etree.ElementTree as ET

import numpy as np
import pytest
import scipy.io
import yaml

from auvmodel.parsers.errors import AuvModelError, AuvModelWarning
from auvmodel.pipeline.exports.common import (DirectionWarning, ExportError, ExportReport,
                                       ExportWarning, T_FLU, export)
from auvmodel.pipeline.exports.gz_sim import FLUID_KEYS, export_gz
from auvmodel.pipeline.exports.mss import export_mss
from auvmodel.pipeline.exports.uuv import export_uuv

# CISCREA M_A from the WAMIT fixture (Fossen axes): asymmetric by a few %, positive definite
MA_PD = [[11.9616, -0.0908, -0.1048, 0.0389, 0.3074, 0.0120],
         [0.1487, 20.2215, -0.1467, 0.0848, -0.0130, -0.7565],
         [0.1108, -0.1287, 67.0100, -0.0329, 2.5251, 0.0639],
         [0.1218, 0.3184, -0.0559, 0.3842, 0.0030, -0.0110],
         [0.4062, -0.0010, 2.5380, -0.0020, 0.7895, 0.0020],
         [-0.0030, -0.7565, 0.0639, -0.0030, 0.0040, 0.1377]]
# the MCC block: not positive definite (smallest eigenvalue of the symmetric part -1.128)
MA_NOT_PD = [[11.8, 4.08, 9.41, 0.326, 0.349, -0.267],
             [4.53, 17.9, -10.3, 0.492, -0.913, 0.233],
             [8.6, -12.3, 52.7, -2.88, -7.94, 1.49],
             [0.256, 0.676, -2.74, 0.91, 0.573, 0.0087],
             [-0.067, -0.628, -9.17, 0.655, 1.54, 0.04],
             [-0.184, 0.162, 1.29, -0.0289, -0.0252, 0.0854]]
LIN = [3.6665, 3.4087, 0.0, 0.0, 0.0, 0.03554]
QUAD = [25.2513, 54.4331, 83.0941, 0.0, 0.0, 0.24512]
DOFS = ("surge", "sway", "heave", "roll", "pitch", "yaw")


def _spec(ma=MA_PD, dofs=("surge", "sway", "heave", "yaw")):
    damping = {}
    for d in dofs:
        i = DOFS.index(d)
        damping[d] = {"nominal": {"linear": LIN[i], "quadratic": QUAD[i]},
                      "margin": {"linear": {"interval": [0.0, 0.11]},
                                 "quadratic": {"interval": [0.14, 0.36]}},
                      "sources": {}}
    damping["yaw"]["sources"]["pool"] = {"directions": {
        "positive": {"linear": {"value": 0.1081}, "quadratic": {"value": 0.3338}},
        "negative": {"linear": {"value": 0.0321}, "quadratic": {"value": 0.3513}}}}
    inertia_cg = [[0.28, 0.0, -0.01], [0.0, 0.34, 0.0], [-0.01, 0.0, 0.3578]]
    spec = {"auvmodel_spec": 1, "vehicle": "CISCREA",
            "frame": {"reference_point": {"name": "CO", "position": [0.0, 0.0, 0.0]}},
            "fluid": {"rho": 1023.0, "g": 9.81}, "damping": damping,
            "rigid_body": {"mass": 15.5, "r_g": [0.01, 0.02, 0.03],
                           "inertia_about_cg": inertia_cg,
                           "mass_matrix": np.eye(6).tolist(), "volume": 0.0152,
                           "r_b": [0.01, -0.02, -0.05], "weight": 152.055,
                           "buoyancy": 152.5}}
    if ma is not None:
        spec["added_mass"] = {"matrix": [list(r) for r in ma]}
    return spec


def _quiet(fn, *a, **k):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", AuvModelWarning)
        return fn(*a, **k)


def _plugin_values(root):
    plugin = root.find("model/plugin")
    return plugin, {e.tag: e.text for e in plugin}


# ---- gz-sim ---------------------------------------------------------------------------

def test_gz_sdf_damping_negative_flu_and_every_diagonal(tmp_path):
    spec = _spec()
    # the coupling terms only: a DOF's own damping is its damping.<dof> nominal
    spec["damping_matrix"] = {"linear": np.zeros((6, 6)).tolist(),
                              "quadratic": np.zeros((6, 6)).tolist()}
    spec["damping_matrix"]["linear"][1][5] = 0.2      # sway-yaw coupling (FRD)
    spec["damping_matrix"]["linear"][0][4] = 0.1      # surge-pitch
    spec["damping"]["pitch"] = {"nominal": {"linear": 0.5, "quadratic": 0.0}, "sources": {}}
    spec["damping_matrix"]["quadratic"][0][2] = 0.5   # surge force from |w|w
    p = tmp_path / "v.sdf"
    rep = export(spec, "gz-sim", p)
    assert isinstance(rep, ExportReport) and rep.files == [str(p)]
    root = ET.parse(p).getroot()
    assert root.tag == "sdf" and root.get("version") == "1.11"
    plugin, v = _plugin_values(root)
    assert plugin.get("filename") == "gz-sim-hydrodynamics-system"
    assert plugin.get("name") == "gz::sim::systems::Hydrodynamics"
    assert v["link_name"] == "base_link"
    for i, (a, u) in enumerate(zip("xyzkmn", "UVWPQR")):
        lin = 0.5 if a == "m" else LIN[i]
        if a == "m":
            assert float(v[f"{a}{u}abs{u}"]) == 0
            continue
        assert float(v[f"{a}{u}"]) == pytest.approx(-lin)             # every diagonal
        assert float(v[f"{a}{u}abs{u}"]) == pytest.approx(-QUAD[i])
    assert not any(k.endswith(("UU", "VV", "WW", "PP", "QQ", "RR")) and "abs" not in k
                   for k in v)                                          # never xUU
    # FRD → FLU: (sway, yaw) has exactly one flipped index each? both flip → kept; (surge,pitch)
    # one flipped → sign changes; quadratic (surge, heave) one flipped → sign changes
    assert float(v["yR"]) == pytest.approx(-0.2)
    assert float(v["xQ"]) == pytest.approx(+0.1)
    assert float(v["xWabsW"]) == pytest.approx(+0.5)
    assert v["disable_added_mass"] == "true"


def test_gz_fluid_added_mass_symmetrised_flu_positive(tmp_path):
    p = tmp_path / "v.sdf"
    rep = _quiet(export_gz, _spec(), p)
    fam = ET.parse(p).getroot().find("model/link/inertial/fluid_added_mass")
    assert [e.tag for e in fam] == list(FLUID_KEYS) and len(fam) == 21
    ma = np.array(MA_PD)
    expect = T_FLU @ (0.5 * (ma + ma.T)) @ T_FLU
    got = {e.tag: float(e.text) for e in fam}
    for k, (i, j) in zip(FLUID_KEYS, zip(*np.triu_indices(6))):
        assert got[k] == pytest.approx(expect[i, j], abs=1e-12)
    assert got["xx"] > 0 and got["zz"] == pytest.approx(67.01)
    assert got["zq"] == pytest.approx((2.5251 + 2.5380) / 2)      # heave-pitch: both flip
    assert got["xq"] == pytest.approx(-(0.3074 + 0.4062) / 2)     # surge-pitch: one flips
    sym = rep.symmetrization
    assert 0 < sym["dropped_relative"] < 0.05
    assert sym["dropped_max_abs"] == pytest.approx(np.max(np.abs(ma - ma.T)) / 2)
    assert sym["dropped_relative"] == pytest.approx(np.max(np.abs(ma - ma.T)) / 2 / 67.01)
    # inertial: mass, pose (FLU) and inertia tensor (FLU)
    inertial = ET.parse(p).getroot().find("model/link/inertial")
    assert float(inertial.find("mass").text) == 15.5
    assert [float(x) for x in inertial.find("pose").text.split()[:3]] == [0.01, -0.02, -0.03]
    assert float(inertial.find("inertia/ixz").text) == pytest.approx(0.01)


def test_gz_asymmetry_threshold_refuses(tmp_path):
    ma = np.array(MA_PD)
    ma[1, 5] += 5.0                      # antisymmetric part only: still positive definite
    ma[5, 1] -= 5.0
    p = tmp_path / "v.sdf"
    with pytest.raises(ExportError, match="asymmetric"):
        _quiet(export_gz, _spec(ma.tolist()), p, max_asymmetry=0.05)
    assert not p.exists()


def test_gz_legacy_added_mass(tmp_path):
    p = tmp_path / "v.sdf"
    _quiet(export_gz, _spec(), p, added_mass="legacy")
    root = ET.parse(p).getroot()
    assert root.find("model/link/inertial/fluid_added_mass") is None
    _, v = _plugin_values(root)
    assert float(v["xDotU"]) == pytest.approx(-11.9616)
    assert float(v["zDotW"]) == pytest.approx(-67.01)
    assert float(v["zDotQ"]) == pytest.approx(-(2.5251 + 2.5380) / 2)  # both flip: kept
    assert float(v["xDotQ"]) == pytest.approx((0.3074 + 0.4062) / 2)   # one flips
    assert v["disable_added_mass"] == "false"
    assert all(f"{a}Dot{u}" in v for a, u in zip("xyzkmn", "UVWPQR"))


def test_gz_link_origin_moves_matrices_with_h(tmp_path):
    spec = _spec(ma=np.diag([10, 20, 30, 1, 2, 3]).tolist())
    p = tmp_path / "v.sdf"
    rep = _quiet(export_gz, spec, p, link_origin=[0.5, 0.0, 0.0])
    got = {e.tag: float(e.text) for e in ET.parse(p).getroot().find(
        "model/link/inertial/fluid_added_mass")}
    # moving the origin 0.5 m forward: the old origin lies at r = (−0.5, 0, 0); Fossen
    # M' = H(r)^T M H(r) gives M'(2,6) = m_y·r_x = −10 (FRD, like M_RB(2,6) = m·x_g),
    # M'(3,5) = −m_z·r_x = +15, M'(6,6) = 3 + 20·0.25
    assert got["rr"] == pytest.approx(3 + 20 * 0.25)
    assert got["yr"] == pytest.approx(-20 * 0.5)         # (sway, yaw) both flip in FLU
    assert got["zq"] == pytest.approx(30 * 0.5)          # (heave, pitch) both flip
    assert got["xx"] == 10 and got["xr"] == 0
    assert rep.link_origin == [0.5, 0.0, 0.0]


# ---- refusals and warnings ------------------------------------------------------------

@pytest.mark.parametrize("kind", ["gz-sim", "uuv", "mss-mat", "json"])
def test_non_positive_definite_added_mass_refused(tmp_path, kind):
    p = tmp_path / "out"
    with pytest.raises(ExportError, match="not positive definite") as e:
        _quiet(export, _spec(MA_NOT_PD), kind, p)
    assert isinstance(e.value, AuvModelError) and not p.exists()


@pytest.mark.parametrize("kind", ["gz-sim", "uuv", "mss-mat", "json"])
def test_non_dissipative_damping_refused(tmp_path, kind):
    spec = _spec()
    spec["damping"]["sway"]["nominal"]["linear"] = -2.0
    p = tmp_path / "out"
    with pytest.raises(ExportError, match="not dissipative"):
        _quiet(export, spec, kind, p)
    assert not p.exists()


def test_direction_disagreement_warns(tmp_path):
    spec = _spec()
    with warnings.catch_warnings():
        warnings.simplefilter("error", DirectionWarning)
        export(spec, "json", tmp_path / "a.json")          # within the margin: silent
    spec["damping"]["yaw"]["sources"]["pool"]["directions"]["negative"]["linear"]["value"] = 0.5
    with pytest.warns(DirectionWarning, match="yaw linear") as rec:
        rep = export(spec, "json", tmp_path / "b.json")
    assert issubclass(DirectionWarning, ExportWarning)
    assert issubclass(DirectionWarning, AuvModelWarning)
    assert any("yaw linear" in w for w in rep.warnings) and rec


def test_unknown_kind_and_option(tmp_path):
    with pytest.raises(ExportError, match="unknown export kind"):
        export(_spec(), "stonefish", tmp_path / "x")
    with pytest.raises(ExportError, match="unexpected keyword"):
        export(_spec(), "json", tmp_path / "x", bogus=1)


# ---- UUV Simulator --------------------------------------------------------------------

def test_uuv_plugin_frd_matrices_flu_cob(tmp_path):
    p = tmp_path / "v_uuv.urdf.xacro"
    # matrices kept at the reference point here (the default link origin is the CG)
    rep = _quiet(export, _spec(), "uuv", p, link_origin="reference")
    assert rep.files == [str(p), str(tmp_path / "v_uuv_params.yaml")]
    root = ET.parse(p).getroot()
    assert root.tag == "robot"                  # a <gazebo> under <robot>: the converter's place
    plugin = root.find("gazebo/plugin")
    assert plugin.get("filename") == "libuuv_underwater_object_ros_plugin.so"
    assert float(plugin.find("fluid_density").text) == 1023.0
    link = plugin.find("link")
    assert float(link.find("volume").text) == 0.0152
    assert link.find("neutrally_buoyant").text == "0"
    cob = [float(x) for x in link.find("center_of_buoyancy").text.split()]
    # relative to the CG (Gazebo classic's body frame), FLU: r_b - r_g = (0, -0.04, -0.08) FRD
    assert cob == [0.0, 0.04, 0.08]
    hm = link.find("hydrodynamic_model")
    assert hm.find("type").text == "fossen"
    assert hm.find("volume") is None and hm.find("center_of_buoyancy") is None
    ma = np.array([float(x) for x in hm.find("added_mass").text.split()])
    assert ma.size == 36
    np.testing.assert_allclose(ma.reshape(6, 6), MA_PD)   # row-major, FRD, positive, as is
    lin = np.array([float(x) for x in hm.find("linear_damping").text.split()]).reshape(6, 6)
    np.testing.assert_allclose(lin, -np.diag(LIN))
    quad = [float(x) for x in hm.find("quadratic_damping").text.split()]
    assert len(quad) == 6 and quad == pytest.approx([-q for q in QUAD])


def test_uuv_params_yaml(tmp_path):
    p = tmp_path / "v.xml"
    _quiet(export_uuv, _spec(), p, params_path=tmp_path / "params.yaml",
           dimensions=(0.5, 0.4, 0.3), link_origin="reference")
    params = yaml.safe_load((tmp_path / "params.yaml").read_text())
    assert params["mass"] == 15.5 and params["density"] == 1023.0
    assert params["volume"] == 0.0152 and params["base_link"] == "base_link"
    assert params["cog"] == [0.01, -0.02, -0.03] and params["cob"] == [0.01, 0.02, 0.05]
    np.testing.assert_allclose(params["Ma"], MA_PD)
    np.testing.assert_allclose(params["linear_damping"], -np.diag(LIN))
    assert params["quad_damping"] == pytest.approx([-q for q in QUAD])
    assert params["inertial"]["ixz"] == pytest.approx(0.01)       # FLU: (x, z) flips
    assert params["length"] == 0.5


def test_uuv_off_diagonal_quadratic_and_no_volume_refused_or_dropped_when_asked(tmp_path):
    spec = _spec()
    spec["damping_matrix"] = {"linear": np.zeros((6, 6)).tolist(),
                              "quadratic": (0.3 * np.eye(6, k=1) * (np.arange(6) < 2)[:, None]).tolist()}
    del spec["rigid_body"]["volume"], spec["rigid_body"]["buoyancy"]
    with pytest.raises(ExportError, match="only the diagonal of quadratic_damping"):
        _quiet(export_uuv, spec, tmp_path / "v.xml", params_path=False)
    with pytest.raises(ExportError, match="no displaced volume"):
        _quiet(export_uuv, spec, tmp_path / "v.xml", params_path=False,
               drop_quadratic_cross=True)
    assert not (tmp_path / "v.xml").exists()
    with pytest.warns(ExportWarning) as rec:
        export_uuv(spec, tmp_path / "v.xml", params_path=False, drop_quadratic_cross=True,
                   neutrally_buoyant=True)
    msgs = " ".join(str(w.message) for w in rec)
    assert "off-diagonal quadratic damping dropped" in msgs and "surge-sway 0.3" in msgs
    assert "neutrally_buoyant" in msgs
    link = ET.parse(tmp_path / "v.xml").getroot().find("gazebo/plugin/link")
    assert link.find("neutrally_buoyant").text == "1"
    quad = [float(x) for x in link.find("hydrodynamic_model/quadratic_damping").text.split()]
    assert quad == pytest.approx([-q for q in QUAD])
    assert not (tmp_path / "v_params.yaml").exists()


# ---- MSS MAT and JSON -----------------------------------------------------------------

def test_mss_mat(tmp_path):
    p = tmp_path / "v.mat"
    rep = _quiet(export_mss, _spec(), p)
    assert rep.kind == "mss-mat"
    vessel = scipy.io.loadmat(p, squeeze_me=True, struct_as_record=False)["vessel"]
    np.testing.assert_allclose(vessel.MA, MA_PD)
    np.testing.assert_allclose(vessel.D, np.diag(LIN))
    np.testing.assert_allclose(vessel.Dq, np.diag(QUAD))
    assert np.all(np.diag(vessel.D) >= 0) and vessel.MA[0, 0] > 0
    assert vessel.main.m == 15.5 and vessel.main.rho == 1023.0 and vessel.main.name == "CISCREA"
    np.testing.assert_allclose(vessel.main.CB, [0.01, -0.02, -0.05])   # Fossen axes


def test_json_and_missing_dofs_noted(tmp_path):
    p = tmp_path / "v.json"
    rep = _quiet(export, _spec(), "json", p)
    doc = json.loads(p.read_text())
    np.testing.assert_allclose(doc["D_L"], np.diag(LIN))
    np.testing.assert_allclose(doc["D_Q"], np.diag(QUAD))
    np.testing.assert_allclose(doc["M_A"], MA_PD)
    assert doc["rho"] == 1023.0 and doc["r_b"] == [0.01, -0.02, -0.05]
    assert any("roll, pitch" in n for n in rep.notes)


def test_demo_spec_shapes_export(tmp_path):
    """A spec as the tool writes it (no added mass, no volume) exports to every kind."""
    spec = _spec(ma=None)
    for kind in ("gz-sim", "uuv", "mss-mat", "json"):
        rep = _quiet(export, copy.deepcopy(spec), kind, tmp_path / f"v.{kind}")
        assert rep.files
    root = ET.parse(tmp_path / "v.gz-sim").getroot()
    assert root.find("model/link/inertial/fluid_added_mass") is None


def test_refused_export_leaves_previous_file(tmp_path):
    p = tmp_path / "v.sdf"
    _quiet(export, _spec(), "gz-sim", p)
    before = p.read_bytes()
    with pytest.raises(ExportError):
        _quiet(export, _spec(MA_NOT_PD), "gz-sim", p)
    assert p.read_bytes() == before
    assert [f.name for f in tmp_path.iterdir()] == ["v.sdf"]       # no temporary left
