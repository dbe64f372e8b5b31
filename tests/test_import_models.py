"""``auvmodel import``: the real simulator files of ../shared/corpus/simulators (see its
PROVENANCE.md) and round trips export → import."""
from __future__ import annotations

import warnings
import xml.etree.ElementTree as ET

import numpy as np
import pytest
from click.testing import CliRunner

from auvmodel.cli.main import cli
from auvmodel.parsers.errors import AuvModelWarning, ParseError
from auvmodel.pipeline.api import VehicleModel
from auvmodel.pipeline.core import spec as specs
from auvmodel.pipeline.exports.common import export
from auvmodel.pipeline.stages.import_model import import_model, read_mass_properties

from conftest import FIXTURES, corpus_folder
from test_exports_consumers import LIN, LIN_X, QUAD, QUAD_X, R_B, R_G, full_ma, vehicle_spec

MP = FIXTURES / "imports"


def quiet(fn, *a, **k):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", AuvModelWarning)
        return fn(*a, **k)


@pytest.fixture
def simulators():
    return corpus_folder("simulators")


def test_rexrov_xacro_properties_resolved_and_exported_back(tmp_path, simulators):
    path = simulators / "rexrov.gazebo.xacro"
    spec, rep = quiet(import_model, str(path), None, "test",
                      mass_properties=read_mass_properties(MP / "rexrov_mass_properties.yaml"))
    spec = specs.loads(specs.dump(spec))                        # a valid spec on disk
    v = quiet(VehicleModel, spec)
    assert v.M_A[2, 5] == 10.774 and v.M_A[5, 2] == 10.775    # as in the file, asymmetry kept
    np.testing.assert_allclose(np.diag(v.D_L), [74.82, 69.48, 728.4, 268.8, 309.77, 105])
    np.testing.assert_allclose(np.diag(v.D_Q), [748.22, 992.53, 1821.01, 672, 774.44, 523.27])
    rb = spec["rigid_body"]
    assert rb["volume"] == 1.83826                              # ${volume}
    assert rb["r_b"] == [0.0, 0.0, -0.3]                        # ${cob}: 0.3 above the CG (FLU)
    assert rb["mass"] == 1862.87 and spec["fluid"]["rho"] == 1028.0
    assert spec["provenance"]["imports"][0]["sha256"]
    # back to UUV Simulator: the same numbers
    out = tmp_path / "rexrov_uuv.urdf.xacro"
    quiet(export, spec, "uuv", out)
    hm = ET.parse(out).getroot().find("gazebo/plugin/link/hydrodynamic_model")
    ma = np.array(hm.findtext("added_mass").split(), float).reshape(6, 6)
    orig = ET.parse(path).getroot().find(".//hydrodynamic_model")
    np.testing.assert_array_equal(ma, np.array(orig.findtext("added_mass").split(), float
                                               ).reshape(6, 6))
    assert np.diag(np.array(hm.findtext("linear_damping").split(), float).reshape(6, 6)
                   ).tolist() == [-74.82, -69.48, -728.4, -268.8, -309.77, -105.0]
    assert hm.findtext("quadratic_damping") == "-748.22 -992.53 -1821.01 -672 -774.44 -523.27"
    link = ET.parse(out).getroot().find("gazebo/plugin/link")
    assert link.findtext("center_of_buoyancy") == "0 0 0.3"
    assert link.findtext("volume") == "1.83826"


def test_rexrov_import_says_what_it_did_not_find(simulators):
    res = CliRunner().invoke(cli, ["import", str(simulators / "rexrov.gazebo.xacro"), "-o", "-"])
    assert res.exit_code == 0, res.stderr
    assert "not found: mass, CG and inertia" in res.stderr
    assert "not found: fluid density" in res.stderr
    assert "auvmodel_spec: 1" in res.stdout


def test_tethys_legacy_names_read_as_u_abs_u_and_exported_back(tmp_path, simulators):
    path = simulators / "gz-sim_auv_controls.sdf"
    with pytest.warns(AuvModelWarning) as rec:
        spec, rep = import_model(str(path), None, "test",
                                 mass_properties=read_mass_properties(
                                     MP / "tethys_mass_properties.yaml"))
    said = " ".join(str(w.message) for w in rec)
    assert "read as u|u|" in said and "gz-sim >= 7 reads them as u*u" in said
    v = quiet(VehicleModel, specs.loads(specs.dump(spec)))
    np.testing.assert_allclose(np.diag(v.D_Q), [6.2282, 601.27, 601.27, 0.1916, 632.698957,
                                                632.698957])
    np.testing.assert_allclose(np.diag(v.M_A), [4.876161, 126.324739, 126.324739, 0, 33.46,
                                                33.46])
    assert spec["added_mass"]["checks"]["definiteness"] == "positive semi-definite"
    assert spec["fluid"]["rho"] == 1000.0                       # the world's Buoyancy system
    # back to the Fortress-era plugin: the same numbers, under the unambiguous names
    out = tmp_path / "tethys.sdf"
    with pytest.warns(AuvModelWarning, match="semi-definite"):
        export(spec, "gz-sim", out, gz_version="fortress")
    text = out.read_text()
    root = ET.fromstring(text.split("-->\n")[-1])
    terms = {e.tag: e.text for e in root.find("model/plugin")}
    src = next(p for p in ET.parse(path).getroot().iter("plugin")
               if p.get("name", "").endswith("Hydrodynamics"))
    for e in src:
        if e.tag.endswith(("UU", "VV", "WW", "PP", "QQ", "RR")):
            assert float(terms[e.tag[:2] + "abs" + e.tag[2:]]) == float(e.text), e.tag
        elif "Dot" in e.tag or e.tag in ("xU", "yV", "zW", "kP", "mQ", "nR"):
            assert float(terms[e.tag]) == float(e.text), e.tag
    assert not any(t in terms for t in ("xUU", "yVV"))
    assert terms["kDotP"] == "0"                                # roll added mass 0 exported
    assert root.get("version") == "1.9"
    # what the file lacks, said by the import
    _, bare = quiet(import_model, str(path), None, "test")
    assert any("mass" in x for x in bare.not_found)
    assert any("volume" in x for x in bare.not_found)


def test_gz_product_reading_is_refused(simulators):
    with pytest.raises(ParseError, match="product"):
        quiet(import_model, str(simulators / "gz-sim_auv_controls.sdf"), None, "t",
              legacy_quadratic="product")


@pytest.mark.parametrize("kind, kw", [("gz-sim", {}), ("gz-sim", {"gz_version": "fortress"}),
                                      ("json", {}), ("mss-mat", {}),
                                      ("uuv", {"link_origin": "reference"})])
def test_round_trip_export_import_is_the_identity(tmp_path, kind, kw):
    quad_x = None if kind == "uuv" else QUAD_X
    spec = vehicle_spec(R_G, R_B, lin=LIN, quad=QUAD, ma=full_ma(), lin_x=LIN_X,
                        quad_x=quad_x)
    a = quiet(VehicleModel, spec)
    suffix = {"gz-sim": ".sdf", "json": ".json", "mss-mat": ".mat", "uuv": "_uuv.urdf.xacro"}
    out = tmp_path / f"v{suffix[kind]}"
    quiet(export, spec, kind, out, **kw)
    mp = read_mass_properties_from(spec, kind, tmp_path)
    back, _ = quiet(import_model, str(out), None, "test", mass_properties=mp)
    b = quiet(VehicleModel, specs.loads(specs.dump(back)))
    np.testing.assert_allclose(b.D_L, a.D_L, rtol=1e-11, atol=1e-12)
    np.testing.assert_allclose(b.D_Q, a.D_Q, rtol=1e-11, atol=1e-12)
    ma_a = a.M_A if kind not in ("gz-sim",) else 0.5 * (a.M_A + a.M_A.T)   # SDF: symmetric
    np.testing.assert_allclose(b.M_A, ma_a, rtol=1e-11, atol=1e-11)
    np.testing.assert_allclose(b.M, a.M if kind != "gz-sim" else a.M_RB + ma_a,
                               rtol=1e-10, atol=1e-10)
    np.testing.assert_allclose(b.plant.body.r_g, R_G, atol=1e-12)
    np.testing.assert_allclose(b.plant.body.r_b, R_B, atol=1e-12)
    assert back["rigid_body"]["volume"] == pytest.approx(0.0302, rel=1e-11)


def read_mass_properties_from(spec, kind, tmp_path):
    """UUV files carry no mass properties: give them as a user would."""
    from auvmodel.pipeline.stages.import_model import MassProperties
    if kind != "uuv":
        return MassProperties(g=9.81, rho=None if kind != "gz-sim" else 1000.0)
    rb = spec["rigid_body"]
    return MassProperties(mass=rb["mass"], cg=tuple(rb["r_g"]),
                          inertia_tensor=tuple(map(tuple, rb["inertia_about_cg"])), g=9.81)
