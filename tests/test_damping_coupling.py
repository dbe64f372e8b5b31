"""Off-diagonal damping end to end: written by `cfd steady --into` and the manifest, used by
the model (simulate, linearize, the API) and the exporters; dissipativity of each
consumer's law."""
from __future__ import annotations

import warnings

import numpy as np
import pytest
from click.testing import CliRunner

from auvmodel.cli.main import cli
from auvmodel.parsers.errors import AuvModelWarning
from auvmodel.pipeline.api import VehicleModel
from auvmodel.pipeline.core import spec as specs
from auvmodel.pipeline.exports.common import ExportError, export
from auvmodel.pipeline.vehicle import plant
from auvmodel.pipeline.vehicle.damping_law import DampingLaw, dissipation

from test_exports_consumers import LIN, QUAD, R_B, R_G, full_ma, vehicle_spec


def quiet(fn, *a, **k):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", AuvModelWarning)
        return fn(*a, **k)


def test_eig_of_dq_plus_dqt_passes_but_the_law_injects_energy():
    q = np.diag([1.0, 1.0, 1.0, 1.0, 1.0, 1.0])
    q[0, 1], q[1, 0] = 10.0, -10.0                  # skew: D_Q + D_Q^T = 2 I, positive
    assert np.linalg.eigvalsh(q + q.T)[0] > 0
    nu = np.array([1.0, -2.0, 0, 0, 0, 0])
    assert nu @ q @ (np.abs(nu) * nu) == pytest.approx(-11.0)   # power < 0: injects energy
    d = dissipation(DampingLaw(np.eye(6), q))
    assert not d.dissipative and d.quadratic_min_power < 0 and "surge" in d.message
    spec = vehicle_spec(R_G, R_B, lin=LIN, quad=[1.0] * 6, ma=full_ma(),
                        quad_x=q - np.diag(np.diag(q)))
    with pytest.raises(ExportError, match="not dissipative as gz-sim|not dissipative as auvmodel"):
        quiet(export, spec, "gz-sim", "/nonexistent/never.sdf")
    # a diagonally dominant coupling is proven dissipative without a search
    ok = np.diag([10.0] * 6)
    ok[1, 5] = 3.0
    assert dissipation(DampingLaw(np.eye(6), ok)).quadratic_proven


def test_uuv_checks_the_law_it_applies():
    q = np.diag([1.0] * 6)
    q[0, 1], q[1, 0] = 10.0, -10.0
    full = DampingLaw(np.eye(6), q)
    assert not dissipation(full).dissipative
    assert dissipation(full.for_consumer("uuv")).dissipative    # UUV drops the coupling


def test_model_simulate_and_linearize_use_the_coupling():
    lin_x = np.zeros((6, 6))
    lin_x[1, 5] = 2.0
    quad_x = np.zeros((6, 6))
    quad_x[1, 0] = 5.0                                  # sway force from |u|u
    spec = vehicle_spec((0, 0, 0.02), (0, 0, 0), lin=LIN, quad=QUAD, ma=full_ma(),
                        lin_x=lin_x, quad_x=quad_x)
    v = quiet(VehicleModel, spec)
    nu = np.array([1.5, 0.1, 0, 0, 0, 0.3])
    expect = LIN[1] * 0.1 + QUAD[1] * 0.1 * 0.1 + 2.0 * 0.3 + 5.0 * 1.5 * 1.5
    assert (v.D(nu) @ nu)[1] == pytest.approx(expect)
    assert plant.damping_force(v.plant, nu)[1] == pytest.approx(expect)
    # the linearised damping holds the coupling's tangent: ∂F_sway/∂u = 2·5·|u|, ∂/∂r = 2
    a = v.linearize(nu).A
    minv = np.linalg.inv(v.M)
    tangent = v.plant.law.tangent(nu)
    assert tangent[1, 0] == pytest.approx(2 * 5.0 * 1.5) and tangent[1, 5] == pytest.approx(2.0)
    bare = dict(spec)
    bare.pop("damping_matrix")
    a0 = quiet(VehicleModel, bare).linearize(nu).A
    np.testing.assert_allclose(a[6:, 6:] - a0[6:, 6:],
                               -minv @ (tangent - np.diag(np.diag(tangent))), atol=1e-6)


def test_cfd_steady_into_writes_the_cross_derivatives(tmp_path):
    rows = ["u (m/s),v (m/s),r (rad/s),Fy (N)"]
    for v_, r_ in ((0.1, 0.0), (0.2, 0.1), (-0.1, 0.2), (0.0, -0.3), (0.3, -0.1), (0.05, 0.25)):
        rows.append(f"1.0,{v_},{r_},{-(2 * v_ + 1.5 * r_ + 3 * r_ * abs(r_)):.12g}")
    table = tmp_path / "drift.csv"
    table.write_text("\n".join(rows) + "\n")
    spec = tmp_path / "s.yaml"
    res = CliRunner().invoke(cli, ["cfd", "steady", str(table), "--force", "Fy", "--term", "v",
                                   "--term", "r", "--term", "r|r|", "--into", str(spec)])
    assert res.exit_code == 0, res.stderr
    assert "Y_v (the DOF itself" in res.stderr
    s = specs.load(spec)
    assert s["damping_matrix"]["linear"][1][5] == pytest.approx(1.5)      # Y_r = -1.5
    assert s["damping_matrix"]["quadratic"][1][5] == pytest.approx(3.0)   # Y_r|r| = -3
    assert s["damping_matrix"]["sources"]["cfd-steady"]["owner"] == "cfd steady"


def test_manifest_damping_matrix_block(tmp_path):
    import yaml

    from conftest import ciscrea_manifest_text
    data = yaml.safe_load(ciscrea_manifest_text())
    data["damping_matrix"] = [{"force": "sway", "velocity": "yaw", "linear": 0.4},
                              {"force": "yaw", "velocity": "sway", "quadratic": 0.05,
                               "reason": "test"}]
    for e in data["exports"]:
        if isinstance(e, dict) and e.get("kind") == "uuv":
            e["drop_quadratic_cross"] = True
    # the damping matrix and the exports are all this build checks: no plots, no study
    data["plots"] = False
    data.pop("uncertainty", None)
    p = tmp_path / "manifest.yaml"
    p.write_text(yaml.safe_dump(data, sort_keys=False))
    res = CliRunner().invoke(cli, ["build", str(p), "--outdir", str(tmp_path / "out")])
    assert res.exit_code == 0, res.stderr
    s = specs.load(tmp_path / "out" / "CISCREA.yaml")
    assert s["damping_matrix"]["linear"][1][5] == 0.4
    assert s["damping_matrix"]["quadratic"][5][1] == 0.05
    sdf = (tmp_path / "out" / "CISCREA.sdf").read_text()
    assert "<yR>-0.4</yR>" in sdf and "<nVabsV>-0.05</nVabsV>" in sdf   # both indices flip
