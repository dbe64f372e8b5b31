"""The thrusters where the limit used to be typed by hand: simulate (steady speed at the
saturating curve = the envelope's; a yaw step beyond the attainable torque), compensate's
default limit, the mission, linearize's thruster inputs (pipeline/simulation/actuated.py,
pipeline/stages/thrusters.py and their hooks)."""
from __future__ import annotations

import numpy as np
import pytest

from auvmodel.pipeline.control.allocation import attainable_wrench
from auvmodel.pipeline.stages.compensate import compensate
from auvmodel.pipeline.stages.thrusters import (actuator_chain, attainable_limit,
                                                linear_document, put_actuators,
                                                yaw_limit_default)
from auvmodel.pipeline.stages.thrusters_report import analyse
from auvmodel.pipeline.simulation.actuated import simulate_actuated
from auvmodel.pipeline.vehicle.plant import vehicle_from_spec

from conftest import CISCREA, decoupled_spec

BOLLARD = CISCREA / "thrusters" / "propeller_bollard.csv"
LAYOUT = """auvmodel_thrusters: 1
defaults: {{bollard: {bollard}, time_constant: {tc}}}
thrusters:
  - {{name: H1, position: [0.15, 0.15, 0.0], direction: [1, -1, 0]}}
  - {{name: H2, position: [0.15, -0.15, 0.0], direction: [1, 1, 0]}}
  - {{name: H3, position: [-0.15, 0.15, 0.0], direction: [1, 1, 0]}}
  - {{name: H4, position: [-0.15, -0.15, 0.0], direction: [1, -1, 0]}}
  - {{name: V1, position: [0.0, -0.16, 0.0], azimuth_deg: 0, elevation_deg: 90}}
  - {{name: V2, position: [0.0, 0.16, 0.0], azimuth_deg: 0, elevation_deg: 90}}
"""


def actuated_spec(tmp_path, tc=0.15):
    path = tmp_path / "layout.yaml"
    path.write_text(LAYOUT.format(bollard=BOLLARD, tc=tc))
    return put_actuators(decoupled_spec(), str(path), "test")


@pytest.fixture
def spec(tmp_path):
    return actuated_spec(tmp_path)


def test_surge_beyond_the_table_reaches_the_envelope_speed(spec):
    # surge open loop is directionally unstable when X_udot ≠ Y_vdot (the Munk moment turns
    # the vehicle): equal surge and sway added mass keep the straight run an equilibrium
    spec["added_mass"]["matrix"][1][1] = spec["added_mass"]["matrix"][0][0]
    v = vehicle_from_spec(spec)
    chain = actuator_chain(spec)
    env = analyse(spec).envelope["surge"]
    run = simulate_actuated(v, chain, [100.0, 0, 0, 0, 0, 0], 40.0, dt=0.1)
    # every horizontal thruster at the end of its table (10 N forward): X = 4·10/√2
    np.testing.assert_allclose(run.thrust[-1], [10, 10, 10, 10, 0, 0], atol=1e-9)
    np.testing.assert_allclose(run.tau_applied[-1], [4 * 10 / np.sqrt(2), 0, 0, 0, 0, 0],
                               atol=1e-9)
    assert run.nu[-1, 0] == pytest.approx(env.speed_max, rel=1e-7)
    assert np.max(np.abs(run.nu[-1, 1:])) < 1e-9
    # the lag: c = c_d (1 − e^(−t/T)), T = 0.15 s, c_d = 120 (the table's end)
    assert run.t[1] == pytest.approx(0.1)
    assert run.commands[1, 0] == pytest.approx(120 * (1 - np.exp(-0.1 / 0.15)), rel=1e-6)


def test_a_yaw_step_beyond_the_attainable_torque_saturates(spec):
    v = vehicle_from_spec(spec)
    n_max = attainable_limit(spec, "yaw")
    assert n_max == pytest.approx(6.0, abs=1e-4)
    run = simulate_actuated(v, actuator_chain(spec), [0, 0, 0, 0, 0, 20.0], 20.0, dt=0.1)
    np.testing.assert_allclose(run.tau_applied[-1], [0, 0, 0, 0, 0, n_max], atol=1e-9)
    assert np.all(run.tau_applied[:, 5] <= n_max + 1e-9)
    assert run.nu[-1, 5] == pytest.approx(analyse(spec).envelope["yaw"].speed_max, rel=1e-7)
    # the lagged commands meet the forward and the reverse curve at different thrusts on
    # the way up (the table is asymmetric), so the start leaves a small drift that the
    # damping takes away; the steady moment is a pure yaw moment
    assert np.max(np.abs(run.nu[-1, :5])) < 1e-3


def test_compensate_limit_defaults_to_the_attainable_torque(spec):
    args = ("yaw", (-4, 4), 1.2, None, (0.021, 0.2496), None, (0.0013, 0.1479))
    out, res = compensate(spec, *args, None, 0.0, False, "test")
    n_max = attainable_limit(spec, "yaw")
    assert res.limits.tau_max == n_max
    assert out["compensator"]["yaw"]["limits"]["source"].startswith("actuators")
    # the numbers are those of an explicit limit of the same size
    _, explicit = compensate(spec, *args, n_max, 0.0, False, "test")
    assert explicit.limits == res.limits
    # without thrusters and without --limit: no limit check, as before
    _, bare = compensate(decoupled_spec(), *args, None, 0.0, False, "test")
    assert bare.limits is None


def test_mission_commands_the_thrusters(spec, tmp_path):
    from auvmodel.pipeline.simulation.mission import MissionOptions, run_mission
    wp = tmp_path / "wp.csv"
    wp.write_text("x (m),y (m)\n0,0\n15,0\n15,8\n")
    v = vehicle_from_spec(spec)
    limit = yaw_limit_default(spec, None)
    assert limit == pytest.approx(attainable_limit(spec, "yaw"))
    opts = MissionOptions(yaw_limit=limit, surge_thrust=5.0, max_time=200.0)
    res = run_mission({"thr": v, "ideal": v}, wp, options=opts,
                      actuators={"thr": actuator_chain(spec)})
    thr, ideal = res.runs["thr"], res.runs["ideal"]
    assert thr.completed and ideal.completed
    assert np.all(np.abs(thr.tau[:, 1]) <= limit + 1e-9)
    # surge 5 N is inside the attainable set: once the lags settle, X is the command
    assert thr.tau[-1, 0] == pytest.approx(5.0, abs=1e-6)
    assert thr.tau[0, 0] < 5.0                                    # lagged at the start
    assert thr.time_to_complete >= ideal.time_to_complete
    assert yaw_limit_default(decoupled_spec(), None) == 1.0      # no thrusters: as before
    assert yaw_limit_default(spec, 0.3) == 0.3


def test_linearize_gives_the_thruster_inputs(spec):
    v = vehicle_from_spec(spec)
    doc = linear_document(spec, v, [0.3, 0, 0, 0, 0, 0])
    b = np.array(doc["nominal"]["B"])
    ti = doc["thruster_inputs"]
    T = np.array(ti["T"])
    np.testing.assert_allclose(np.array(ti["B"]), b @ T, rtol=0, atol=1e-15)
    assert ti["inputs"] == ["H1", "H2", "H3", "H4", "V1", "V2"] and np.shape(ti["B"]) == (12, 6)
    # one newton on V1 and V2 together is 2 N of heave through M⁻¹
    minv = np.linalg.inv(v.mass)
    np.testing.assert_allclose(np.array(ti["B"])[6:] @ [0, 0, 0, 0, 1, 1],
                               minv @ [0, 0, 2, 0, 0, 0], atol=1e-15)
    assert "thruster_inputs" not in linear_document(decoupled_spec(), v)


def test_attainable_wrench_is_stored_with_the_block(spec):
    block = spec["actuators"]
    th = analyse(spec).thrusters
    aw = attainable_wrench(th.matrix, th.f_min, th.f_max)
    assert block["rank"] == 5 and block["uncontrolled"] == ["pitch"]
    assert block["attainable_wrench"]["yaw"]["max"] == aw["yaw"].maximum
    assert block["owner"] == "thrusters" and block["inputs"][0]["read_as"] == "thruster-layout"
