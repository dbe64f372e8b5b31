"""Rigid body, Coriolis, restoring and kinematics, checked against Fossen's forms."""
from __future__ import annotations

import numpy as np
import pytest
import yaml
from click.testing import CliRunner
from hypothesis import given, settings, strategies as st

from auvmodel.cli.main import cli
from auvmodel.pipeline.vehicle.kinematics import euler_rates, jacobian, rotation, skew
from auvmodel.pipeline.vehicle.rigid_body import (RigidBody, about_reference, added_coriolis, coriolis,
                                          inertia_tensor, mass_matrix, ned_model, restoring,
                                          transform_h)

BODY = RigidBody(15.5, np.array([0.01, -0.02, 0.03]),
                 inertia_tensor((0.28, 0.34, 0.36), (0.01, 0.005, -0.002)))

vec6 = st.lists(st.floats(-2, 2, allow_nan=False), min_size=6, max_size=6)


@settings(max_examples=50, deadline=None)
@given(vec6)
def test_coriolis_matches_newton_euler(nu):
    nu = np.array(nu)
    n1, n2 = nu[:3], nu[3:]
    m, rg, i = BODY.mass, BODY.r_g, BODY.inertia_o
    force = m * (np.cross(n2, n1) + np.cross(n2, np.cross(n2, rg)))
    moment = m * np.cross(rg, np.cross(n2, n1)) + np.cross(n2, i @ n2)
    np.testing.assert_allclose(coriolis(BODY, nu) @ nu, np.r_[force, moment], atol=1e-12)
    c = coriolis(BODY, nu)
    np.testing.assert_allclose(c, -c.T, atol=1e-12)          # skew: C_RB does no work


def test_mass_matrix_and_parallel_axes():
    m = mass_matrix(BODY)
    np.testing.assert_allclose(m, m.T)
    assert np.all(np.linalg.eigvalsh(m) > 0)
    np.testing.assert_allclose(m[:3, 3:], -BODY.mass * skew(BODY.r_g))
    # the tensor about the CG back from the one about the reference point
    ig = inertia_tensor((0.28, 0.34, 0.36))
    io = about_reference(15.5, [0, 0, 0.1], ig, "cg")
    assert io[0, 0] == pytest.approx(0.28 + 15.5 * 0.01) and io[2, 2] == pytest.approx(0.36)
    # Fossen's sign convention for products: the tensor holds −Ixy
    assert inertia_tensor((1, 1, 1), (0.1, 0, 0))[0, 1] == -0.1
    assert inertia_tensor((1, 1, 1), (0.1, 0, 0), "tensor")[0, 1] == 0.1


def test_restoring_hand_cases():
    w = b = 100.0
    cg_below = [0, 0, 0.05]                                   # CB above CG (z down)
    g = restoring([0, 0, 0, 0, 0.1, 0], w, b, cg_below, [0, 0, 0])
    assert g[4] == pytest.approx(0.05 * 100 * np.sin(0.1))    # τ = −g: bow pushed back down
    g = restoring([0, 0, 0, 0.2, 0, 0], w, b, cg_below, [0, 0, 0])
    assert g[3] == pytest.approx(0.05 * 100 * np.sin(0.2)) and g[3] > 0
    heavy = restoring(np.zeros(6), 110.0, 100.0, [0, 0, 0], [0, 0, 0])
    np.testing.assert_allclose(heavy, [0, 0, -10.0, 0, 0, 0])  # τ_z = +10 N: it sinks
    tilted = restoring([0, 0, 0, 0, 0.3, 0], 110.0, 100.0, [0, 0, 0], [0, 0, 0])
    assert tilted[0] == pytest.approx(10 * np.sin(0.3))


def test_kinematics():
    r = rotation(0.1, -0.2, 0.3)
    np.testing.assert_allclose(r @ r.T, np.eye(3), atol=1e-12)
    assert np.linalg.det(r) == pytest.approx(1.0)
    # η̇ = J ν: a body moving forward with yaw 90° moves east
    eta_dot = jacobian([0, 0, 0, 0, 0, np.pi / 2]) @ np.array([1.0, 0, 0, 0, 0, 0])
    np.testing.assert_allclose(eta_dot[:3], [0, 1, 0], atol=1e-12)
    np.testing.assert_allclose(euler_rates(0, 0), np.eye(3))
    with pytest.raises(ValueError):
        euler_rates(0, np.pi / 2)


def test_munk_moment_sign():
    # a body moving in surge and heave: the Munk moment on it, −C_A(ν)ν in pitch, is
    # (Z_a − X_a)·u·w with the positive added masses X_a = A11, Z_a = A33 (= −(Z_ẇ − X_u̇)uw)
    ma = np.diag([2.0, 10.0, 10.0, 0.1, 1.0, 1.0])
    u, w = 1.0, 0.2
    moment = -(added_coriolis(ma, [u, 0, w, 0, 0, 0]) @ [u, 0, w, 0, 0, 0])[4]
    assert moment == pytest.approx((10.0 - 2.0) * u * w)     # destabilising for A33 > A11


def test_system_transformation_and_ned_model():
    h = transform_h([0.1, 0, 0])
    m = mass_matrix(RigidBody(10.0, np.zeros(3), np.eye(3)))
    moved = h.T @ m @ h
    assert moved[4, 4] == pytest.approx(1.0 + 10.0 * 0.01)   # parallel axes
    eta = [0, 0, 0, 0.1, 0.2, 0.3]
    mstar, dstar, gstar = ned_model(m, np.eye(6), np.ones(6), eta)
    np.testing.assert_allclose(mstar, mstar.T, atol=1e-12)
    j = jacobian(eta)
    np.testing.assert_allclose(j.T @ mstar @ j, m, atol=1e-12)


def test_rigid_body_command_writes_its_block(tmp_path):
    out = tmp_path / "s.yaml"
    res = CliRunner().invoke(cli, ["rigid-body", "--mass", "15.5", "--cg", "0", "0", "0.02",
                                   "--inertia", "0.28", "0.34", "0.3578", "--volume", "0.0151",
                                   "--cb", "0", "0", "0", "--rho", "1023", "--g", "9.81",
                                   "-o", str(out)])
    assert res.exit_code == 0, res.stderr
    rb = yaml.safe_load(out.read_text())["rigid_body"]
    assert rb["mass_matrix"][0][4] == pytest.approx(15.5 * 0.02)
    assert rb["inertia_about_reference"][0][0] == pytest.approx(0.28 + 15.5 * 0.02 ** 2)
    assert rb["weight"] == pytest.approx(15.5 * 9.81)
    assert rb["buoyancy"] == pytest.approx(1023 * 9.81 * 0.0151)
    assert "Ixy = integral of x y dm" in rb["products_of_inertia"]
    bad = CliRunner().invoke(cli, ["rigid-body", "--mass", "-1", "--cg", "0", "0", "0",
                                   "--inertia", "1", "1", "1"])
    assert bad.exit_code == 1 and "mass must be positive" in bad.stderr
    clash = CliRunner().invoke(cli, ["rigid-body", str(out), "--mass", "15", "--cg", "0", "0",
                                     "0", "--inertia", "1", "1", "1", "--rho", "998"])
    assert clash.exit_code == 1 and "disagrees" in clash.stderr
