"""Linear models and simulation: steady speed, time constant, poles, exports."""
from __future__ import annotations

import re
import warnings

import numpy as np
import pytest
import yaml
from click.testing import CliRunner

from auvmodel.cli.main import cli
from auvmodel.pipeline.core import spec as specs
from auvmodel.pipeline.control.linear_models import (linear_model_document, matlab_script, to_control)
from auvmodel.pipeline.vehicle.plant import corner_models, linearise, vehicle_from_spec
from auvmodel.pipeline.simulation.simulate import simulate, steady_speed

from conftest import ROOT, decoupled_spec
from golden_text import assert_matches_golden


@pytest.fixture
def vehicle():
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        return vehicle_from_spec(decoupled_spec())


@pytest.mark.parametrize("dof,tau", [(0, 5.0), (2, -3.0), (5, 1.0)])
def test_decoupled_dof_reaches_the_closed_form_steady_speed(vehicle, dof, tau):
    thrust = np.zeros(6)
    thrust[dof] = tau
    t, eta, nu = simulate(vehicle, thrust, 120.0, 0.1)
    v_ss = steady_speed(vehicle.linear[dof], vehicle.quadratic[dof], tau)
    assert nu[-1, dof] == pytest.approx(v_ss, rel=1e-4)
    others = np.delete(nu[-1], dof)
    assert np.all(np.abs(others) < 1e-9)


def test_linearisation_time_constant(vehicle):
    v0 = 0.4
    nu0 = np.array([v0, 0, 0, 0, 0, 0])
    ss = linearise(vehicle, nu0)
    tc = -1.0 / ss.a[6, 6]
    m = vehicle.mass[0, 0]
    assert m == pytest.approx(15.5 + 12.0)
    assert tc == pytest.approx(m / (vehicle.linear[0] + 2 * vehicle.quadratic[0] * v0), rel=1e-6)
    # and the linear model's step response follows that time constant about v0
    tau = np.zeros(6)
    tau[0] = (vehicle.linear[0] + vehicle.quadratic[0] * v0) * v0 + 0.01
    t, _, nu = simulate(vehicle, tau, 5 * tc, tc / 50, "linear", nu0=nu0)
    gain = 0.01 * tc / m
    k = int(round(tc / (tc / 50)))
    assert nu[k, 0] - v0 == pytest.approx(gain * (1 - np.exp(-1)), rel=1e-3)


def test_compensated_vehicle_behaves_like_its_linear_plant(vehicle):
    spec = decoupled_spec()
    from auvmodel.pipeline.stages.compensate import compensate
    spec, comp = compensate(spec, "yaw", (-4, 4), 1.2, None, None, "cfd", None, None, 0.0,
                            False, "t")
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        v = vehicle_from_spec(spec)
    tau = np.zeros(6)
    tau[5] = 1.2 * 2.0                                   # D_LA · 2 rad/s
    _, _, nu = simulate(v, tau, 40.0, 0.05, "compensated")
    # steady: (D_LA + δ(r)) r = τ, δ = (D_N − D_ND)|r| + (D_L − D_LD), here D_ND = model "cfd"
    d_n, d_l = v.quadratic[5], v.linear[5]
    m_q, m_l = comp.model.quadratic, comp.model.linear
    r = nu[-1, 5]
    assert (1.2 + (d_n - m_q) * abs(r) + (d_l - m_l)) * r == pytest.approx(tau[5], rel=1e-5)


def test_poles_match_python_control_and_corners(vehicle):
    pytest.importorskip("control", reason="the control extra is not installed")
    nominal, chosen, corners = corner_models(vehicle)
    assert chosen == ["surge", "sway", "heave", "roll", "pitch", "yaw"] and len(corners) == 64
    sys = to_control(nominal)
    ours = np.sort_complex(np.linalg.eigvals(nominal.a))
    theirs = np.sort_complex(np.asarray(sys.poles()))
    np.testing.assert_allclose(ours, theirs, atol=1e-9)
    doc = linear_model_document(vehicle)
    assert len(doc["corners"]) == 64 and doc["plants"]["surge"]["inertia"] == pytest.approx(27.5)
    from auvmodel.pipeline.control.linear_models import control_models
    nom, corner_sys = control_models(vehicle, dofs=["yaw"])
    assert len(corner_sys) == 2 and all(s.nstates == 12 for _, s in corner_sys)


def test_inertia_interval_from_the_added_mass_margin():
    spec = decoupled_spec()
    spec["added_mass"]["margin"] = {
        "interval_low": np.diag([11.8, 17.9, 52.7, 0.385, 0.791, 0.0854]).tolist(),
        "interval_high": np.diag([12.0, 20.3, 67.1, 0.91, 1.54, 0.138]).tolist()}
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        doc = linear_model_document(vehicle_from_spec(spec))
    assert doc["plants"]["yaw"]["inertia_interval"] == pytest.approx([0.3578 + 0.0854,
                                                                      0.3578 + 0.138])


def _matlab_structure_ok(text: str) -> None:
    for open_, close in ("[]", "()", "{}"):
        assert text.count(open_) == text.count(close)
    defined = re.findall(r"^(\w+) = ureal\('(\w+)'", text, re.M)
    assert defined and all(a == b for a, b in defined)
    names = [a for a, _ in defined]
    assert len(names) == len(set(names))
    for name in names:
        assert len(re.findall(rf"\b{name}\b", text)) >= 3    # defined, named, used in A


def test_matlab_script_golden_and_structure(vehicle):
    text = matlab_script(vehicle, dofs=["surge", "yaw"])
    _matlab_structure_ok(text)
    assert_matches_golden(text, ROOT / "tests" / "goldens" / "plant_decoupled.m")


def test_linearize_and_simulate_commands(tmp_path):
    spec = tmp_path / "s.yaml"
    spec.write_text(specs.dump(decoupled_spec()))
    m = tmp_path / "plant.m"
    res = CliRunner().invoke(cli, ["linearize", str(spec), "--uncertain", "surge",
                                   "--matlab", str(m)])
    assert res.exit_code == 0, res.stderr
    doc = yaml.safe_load(res.stdout)
    assert len(doc["corners"]) == 2 and len(doc["nominal"]["A"]) == 12
    _matlab_structure_ok(m.read_text())
    csv = tmp_path / "sim.csv"
    res = CliRunner().invoke(cli, ["simulate", str(spec), "--thrust", "surge=5", "--duration",
                                   "60", "--compare", "-o", str(csv)])
    assert res.exit_code == 0, res.stderr
    rows = csv.read_text().splitlines()
    header = rows[0].split(",")
    assert "u" in header and "linear_u" in header and "compensated_u" in header
    last = dict(zip(header, map(float, rows[-1].split(","))))
    assert last["u"] == pytest.approx(steady_speed(2.2, 23.75, 5.0), rel=1e-3)
    bad = CliRunner().invoke(cli, ["simulate", str(spec), "--thrust", "forward=5",
                                   "--duration", "1"])
    assert bad.exit_code == 2 and "DOF=TAU" in bad.stderr
    none = CliRunner().invoke(cli, ["linearize", str(tmp_path / "s.yaml").replace("s.yaml", "x")])
    assert none.exit_code == 2
