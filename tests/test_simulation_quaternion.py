"""``simulate`` through pitch ±90°: the attitude is a unit quaternion (Fossen 2021 §2.2.2),
checked against an analytic constant-rate pitch and against an independent integration of
the rotation matrix (Ṙ = R S(ω)) of the same coupled 6-DOF model."""
from __future__ import annotations

import warnings

import numpy as np
import pytest
import yaml
from click.testing import CliRunner
from scipy.integrate import solve_ivp

from auvmodel.cli.main import cli
from auvmodel.pipeline.simulation.simulate import AttitudeWarning, simulate
from auvmodel.pipeline.vehicle.kinematics import (euler_from_quaternion, euler_from_rotation,
                                                  quaternion_from_euler, quaternion_rotation,
                                                  rotation, skew)
from auvmodel.pipeline.vehicle.plant import (Vehicle, coriolis_matrix, damping_force,
                                             restoring_force)
from auvmodel.pipeline.vehicle.rigid_body import RigidBody


def rotation_angle(r1, r2) -> float:
    """The angle [rad] of the rotation taking R1 to R2."""
    c = (np.trace(r1.T @ r2) - 1.0) / 2.0
    return float(np.arccos(np.clip(c, -1.0, 1.0)))


def bluerov_like(weight=112.8, buoyancy=112.8, damping=True) -> Vehicle:
    """A BlueROV2-sized vehicle (11.5 kg), CG 2 cm below the CB."""
    body = RigidBody(11.5, np.array([0.0, 0.0, 0.02]), np.diag([0.16, 0.16, 0.16]),
                     0.0115, np.zeros(3))
    lin = np.array([4.03, 6.22, 5.18, 0.07, 0.07, 0.07]) if damping else np.zeros(6)
    quad = np.array([18.18, 21.66, 36.99, 1.55, 1.55, 1.55]) if damping else np.zeros(6)
    return Vehicle(body, np.diag([5.5, 12.7, 14.57, 0.12, 0.12, 0.12]), lin, quad,
                   weight, buoyancy)


def test_quaternion_and_euler_agree_everywhere():
    rng = np.random.default_rng(3)
    for phi, theta, psi in rng.uniform([-np.pi, -np.pi / 2, -np.pi], [np.pi, np.pi / 2, np.pi],
                                       (200, 3)):
        q = quaternion_from_euler(phi, theta, psi)
        assert np.linalg.norm(q) == pytest.approx(1.0, abs=1e-12)
        assert np.allclose(quaternion_rotation(q), rotation(phi, theta, psi), atol=1e-12)
        assert np.allclose(euler_from_quaternion(q), (phi, theta, psi), atol=1e-9)
    # at θ = 90° only φ − ψ is defined: the reported angles still reproduce R
    r = rotation(0.3, np.pi / 2, -0.4)
    assert np.allclose(rotation(*euler_from_rotation(r)), r, atol=1e-12)


def test_constant_rate_pitch_through_90_degrees_matches_the_analytic_attitude():
    # no damping, no restoring, a principal axis: q stays 1 rad/s, θ(t) = t through 90°
    v = bluerov_like(0.0, 0.0, damping=False)
    v = Vehicle(RigidBody(11.5, np.zeros(3), np.diag([0.16, 0.16, 0.16]), None, np.zeros(3)),
                v.added_mass,
                v.linear, v.quadratic)
    with pytest.warns(AttitudeWarning, match="pitch reaches ±90°"):
        run = simulate(v, np.zeros(6), 3.0, 0.01, nu0=[0, 0, 0, 0, 1.0, 0])
    worst = max(rotation_angle(quaternion_rotation(q),
                               quaternion_rotation([np.cos(t / 2), 0, np.sin(t / 2), 0]))
                for t, q in zip(run.t, run.q))
    assert worst < 1e-6
    assert np.max(np.abs(np.linalg.norm(run.q, axis=1) - 1.0)) < 1e-12
    # the Euler angles derived from q: θ rises to 90°, then falls again with φ = ψ = 180°
    k = int(np.searchsorted(run.t, 2.5))
    assert run.eta[k, 4] == pytest.approx(np.pi - 2.5, abs=1e-6)
    assert abs(run.eta[k, 3]) == pytest.approx(np.pi, abs=1e-6)
    assert rotation_angle(rotation(*run.eta[k, 3:]), quaternion_rotation(run.q[k])) < 1e-9


def reference_rotation_matrix_run(v: Vehicle, tau, duration, t_eval):
    """The same model integrated with the attitude as a rotation matrix: x = [p, R (9), ν],
    Ṙ = R S(ω), g(η) from R's third row (the Euler angles of R are exact for g)."""
    def rhs(t, x):
        r, nu = x[3:12].reshape(3, 3), x[12:]
        eta = np.r_[x[:3], euler_from_rotation(r)]
        acc = np.linalg.solve(v.mass, tau - coriolis_matrix(v, nu) @ nu
                              - damping_force(v, nu) - restoring_force(v, eta))
        return np.r_[r @ nu[:3], (r @ skew(nu[3:])).ravel(), acc]
    x0 = np.r_[np.zeros(3), np.eye(3).ravel(), np.zeros(6)]
    sol = solve_ivp(rhs, (0, duration), x0, t_eval=t_eval, method="DOP853", rtol=1e-11,
                    atol=1e-12)
    return sol.y[:3].T, sol.y[3:12].T.reshape(-1, 3, 3), sol.y[12:].T


@pytest.mark.slow
@pytest.mark.parametrize("yaw", [0.0, 0.5])
def test_surge_with_a_pitch_moment_pitches_over_like_the_reference(yaw):
    # a 40 N surge and a pitch moment 3.5 times the restoring arm's: the vehicle pitches
    # over through 90° (where Euler-angle kinematics are singular) and on; with a yaw moment
    # it tumbles in three axes
    v = bluerov_like()
    tau = np.array([40.0, 0, 0, 0, 8.0, yaw])
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        run = simulate(v, tau, 8.0, 0.02)
    pos, rot, nu = reference_rotation_matrix_run(v, tau, 8.0, run.t)
    if yaw == 0.0:
        assert np.degrees(run.eta[:, 4]).max() > 89
        assert any(issubclass(w.category, AttitudeWarning) for w in caught)
    attitude = max(rotation_angle(quaternion_rotation(q), r) for q, r in zip(run.q, rot))
    assert attitude < 3e-5                                   # rad (7e-6 measured)
    assert np.max(np.abs(run.eta[:, :3] - pos)) < 1e-5       # m
    assert np.max(np.abs(run.nu - nu)) < 1e-5


def test_simulate_command_reports_the_near_vertical_pitch(tmp_path):
    path = tmp_path / "p.yaml"
    made = CliRunner().invoke(cli, ["rigid-body", "--mass", "11.5", "--cg", "0", "0", "0.02",
                                    "--inertia", "0.16", "0.16", "0.16", "--volume", "0.0115",
                                    "--cb", "0", "0", "0", "--rho", "1000", "--g", "9.81",
                                    "-o", str(path)])
    assert made.exit_code == 0, made.stderr
    added = [f"--added-mass={d}={m}" for d, m in zip(
        ("surge", "sway", "heave", "roll", "pitch", "yaw"), (5.5, 12.7, 14.57, 0.12, 0.12, 0.12))]
    res = CliRunner().invoke(cli, ["simulate", str(path), "--thrust", "surge=40",
                                   "--thrust", "pitch=8", "--duration", "4", "--dt", "0.05",
                                   *added])
    assert res.exit_code == 0, res.stderr
    report = yaml.safe_load(res.stdout)
    run = report["runs"]["nonlinear"]
    assert run["max_abs"]["theta"] > 89 and "near_vertical" in run
    assert "phi and psi are not unique" in res.stderr
    csv = CliRunner().invoke(cli, ["simulate", str(path), "--thrust", "surge=40",
                                   "--duration", "1", "--csv", "-", *added])
    assert csv.exit_code == 0
    header = csv.stdout.splitlines()[0].split(",")
    assert header[:4] == ["t", "x", "y", "z"] and {"q0", "q1", "q2", "q3"} <= set(header)
    assert "runs:" in csv.stderr                   # the report moved to stderr


def test_simulate_plot_has_position_attitude_and_velocity(monkeypatch, tmp_path):
    pytest.importorskip("matplotlib", reason="the plot extra is not installed")
    import auvmodel.pipeline.damping.plot as plot_module
    from auvmodel.pipeline.stages.simulate import run_simulation
    seen = {}

    def keep(fig, path, **kwargs):
        seen["titles"] = [ax.get_title() for ax in fig.axes]
    monkeypatch.setattr(plot_module, "save", keep)
    run_simulation(bluerov_like(), {"surge": 5.0}, None, 1.0, 0.1, False, tmp_path / "p.png")
    assert seen["titles"] == ["x [m]", "y [m]", "z [m]", "phi [deg]", "theta [deg]",
                              "psi [deg]", "u [m/s]", "v [m/s]", "w [m/s]", "p [rad/s]",
                              "q [rad/s]", "r [rad/s]"]
