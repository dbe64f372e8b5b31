"""Every interval in linearize's uncertain plants: MATLAB ureal and python-control samples."""
from __future__ import annotations

import re
import warnings

import numpy as np
import pytest

from conftest import decoupled_spec

from auvmodel.pipeline.vehicle.plant import linear_damping, linearise, vehicle_from_spec
from auvmodel.pipeline.vehicle.uncertain import parameters_from_spec
from auvmodel.pipeline.control.uncertain_models import (_pieces, sampled_models,
                                                        uncertain_matlab_script)


@pytest.fixture
def case():
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        spec = decoupled_spec()
        spec["rigid_body"]["tolerances"] = {"mass_percent": 2.0, "inertia_percent": 10.0,
                                            "cg": [0.0, 0.0, 0.01]}
        ma = np.array(spec["added_mass"]["matrix"])
        spec["added_mass"]["margin"] = {"interval_low": (0.9 * ma).tolist(),
                                        "interval_high": (1.1 * ma).tolist()}
        v = vehicle_from_spec(spec)
    return spec, v, parameters_from_spec(spec, v)


def test_every_interval_is_a_parameter(case):
    _, _, pset = case
    names = set(pset.names)
    assert {"damping.surge.linear", "added_mass[heave]", "rigid_body.mass",
            "rigid_body.inertia.Iz", "rigid_body.cg.z"} <= names
    assert ("rigid_body.cb", "no tolerance stated: exact") in pset.exact


def test_one_ureal_per_interval_and_the_nominal_plant(case):
    _, v, pset = case
    text = uncertain_matlab_script(v, pset)
    assert len(re.findall(r"= ureal\('", text)) == len(pset.parameters)
    assert "Minv = inv(M);" in text and "A = [Aee, Aen; -Minv * K, -Minv * DC];" in text
    # the script's pieces at the nominal rebuild linearize's A
    a, b, m, k, dc = _pieces(v, pset, pset.nominal[None], np.zeros(6), np.zeros(6))
    minv = np.linalg.inv(m[..., 0])
    rebuilt = np.block([[a[:6, :6, 0], a[:6, 6:, 0]], [-minv @ k[..., 0], -minv @ dc[..., 0]]])
    ss = linearise(v, np.zeros(6), None, linear_damping(v, np.zeros(6)))
    assert rebuilt == pytest.approx(ss.a, abs=1e-9) and b[..., 0] == pytest.approx(ss.b)


def test_sampled_python_control_plants(case):
    pytest.importorskip("control")
    _, v, pset = case
    rows = np.array([pset.nominal, pset.low, pset.high])
    plants = sampled_models(v, pset, rows)
    ss = linearise(v, np.zeros(6), None, linear_damping(v, np.zeros(6)))
    assert np.asarray(plants[0].A) == pytest.approx(ss.a, abs=1e-9)
    # every parameter at its low end, then at its high end: two different plants
    assert not np.allclose(plants[1].A, plants[2].A)


def test_rigid_body_tolerances_from_the_command_line(tmp_path):
    from click.testing import CliRunner
    import yaml
    from auvmodel.cli.main import cli
    out = tmp_path / "rb.yaml"
    res = CliRunner().invoke(cli, ["rigid-body", "--mass", "15.5", "--cg", "0", "0", "0",
                                   "--inertia", "0.28", "0.34", "0.36", "--mass-tolerance", "2",
                                   "--cg-tolerance", "0", "0", "0.01", "-o", str(out)])
    assert res.exit_code == 0, res.stderr
    tol = yaml.safe_load(out.read_text())["rigid_body"]["tolerances"]
    assert tol["mass_percent"] == 2.0 and tol["cg"] == [0.0, 0.0, 0.01]
    assert "inertia_percent" not in tol                      # not stated: exact


def test_added_mass_stated_percent_widens_the_span():
    from auvmodel.pipeline.added_mass.sources import merged_block
    m = np.diag([10.0, 20.0, 30.0, 1.0, 2.0, 3.0])
    block = merged_block({"a": {"matrix": m.tolist(), "uncertainty_percent": 10.0}}, 0.01)
    assert block["margin"]["interval_low"][0][0] == pytest.approx(9.0)
    assert block["margin"]["interval_high"][5][5] == pytest.approx(3.3)
