"""Waypoint missions: LOS steady offset in a cross current, reproducibility, completion,
bad waypoint files."""
from __future__ import annotations

import math
import warnings
from dataclasses import replace

import numpy as np
import pytest
import yaml

from auvmodel.parsers.errors import AuvModelError
from auvmodel.pipeline.core import spec as specs
from auvmodel.pipeline.simulation.mission import (MissionError, MissionOptions, plot_mission,
                                       read_waypoints, run_mission)
from auvmodel.pipeline.vehicle.plant import vehicle_from_spec
from auvmodel.pipeline.simulation.simulate import steady_speed

from conftest import ROOT, decoupled_spec

MISSIONS = ROOT / "fixtures" / "missions"


def planar_spec() -> dict:
    return decoupled_spec(second_source=False)


@pytest.fixture(scope="module")
def models():
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        v = vehicle_from_spec(planar_spec())
    q = v.quadratic.copy()
    q[0] *= 2.0                                  # twice the quadratic surge damping
    return {"original": v, "draggy": replace(v, quadratic=q)}


@pytest.fixture(scope="module")
def straight(models):
    return run_mission(models, MISSIONS / "straight_leg.csv", current=(0.0, 0.1))


@pytest.mark.slow
def test_steady_offset_matches_the_los_formula(models, straight):
    opts = MissionOptions()
    offsets = {}
    for name, v in models.items():
        run = straight.runs[name]
        u_r = steady_speed(v.linear[0], v.quadratic[0], opts.surge_thrust)
        formula = opts.lookahead * math.tan(math.asin(0.1 / u_r))
        leg = run.legs[0]
        assert run.steady_surge == pytest.approx(u_r, rel=1e-12)
        assert leg["predicted_offset"] == pytest.approx(formula, rel=1e-12)
        assert leg["final_offset"] == pytest.approx(formula, rel=0.02)
        # the vehicle has settled well before the end of the leg
        assert leg["settling_distance"] < 20.0
        # and the surge speed through the water is the steady one
        assert run.state[-1, 3] == pytest.approx(u_r, rel=1e-3)
        offsets[name] = leg["final_offset"]
    assert offsets["original"] == pytest.approx(0.5043, rel=0.01)
    assert offsets["draggy"] == pytest.approx(0.7155, rel=0.01)
    # more surge damping: slower, so the larger offset and a slower transient
    assert offsets["draggy"] > 1.3 * offsets["original"]
    a, b = straight.runs["original"].legs[0], straight.runs["draggy"].legs[0]
    assert b["settling_distance"] > a["settling_distance"]
    assert b["overshoot"] > a["overshoot"] >= 0.0


def test_no_current_no_offset(models):
    r = run_mission({"original": models["original"]}, MISSIONS / "straight_leg.csv")
    leg = r.runs["original"].legs[0]
    assert leg["predicted_offset"] == 0.0
    assert r.runs["original"].max_cross_track < 1e-9


@pytest.mark.slow
def test_runs_are_bit_reproducible(models, straight):
    again = run_mission(models, MISSIONS / "straight_leg.csv", current=(0.0, 0.1))
    for name in models:
        a, b = straight.runs[name], again.runs[name]
        assert np.array_equal(a.state, b.state) and np.array_equal(a.tau, b.tau)
        assert a.energy == b.energy
    assert again.csv_text() == straight.csv_text()
    assert yaml.safe_dump(again.as_block()) == yaml.safe_dump(straight.as_block())


@pytest.mark.slow
def test_five_waypoint_mission_completes(models, tmp_path):
    r = run_mission(models, MISSIONS / "five_waypoints.csv", current=(0.0, 0.05))
    assert len(r.waypoints.points) == 5
    block = yaml.safe_load(yaml.safe_dump(r.as_block()))
    assert set(block) == {"waypoints", "current", "conventions", "controller", "vehicles"}
    assert block["controller"]["kp"] == 2.0 and block["controller"]["lookahead"] == 2.0
    for name, run in r.runs.items():
        assert run.completed
        end = r.waypoints.points[-1]
        assert math.hypot(run.state[-1, 0] - end[0],
                          run.state[-1, 1] - end[1]) <= MissionOptions().acceptance_radius + 1e-9
        assert [m["leg"] for m in run.legs] == [0, 1, 2, 3]
        assert all(m["reached"] for m in run.legs)
        assert 0.0 < run.rms_cross_track < run.max_cross_track < 2.0
        assert run.energy > 0.0
        # the time to complete is at least the path length at the steady speed over ground
        assert run.time_to_complete > 0.8 * 75.0 / (run.steady_surge + 0.05)
        v = block["vehicles"][name]
        assert v["completed"] is True
        assert v["cross_track"]["rms"] == pytest.approx(run.rms_cross_track)
        assert np.all(np.abs(run.tau[:, 1]) <= MissionOptions().yaw_limit)
    # the same law, so the slower model takes longer and spends more energy
    assert r.runs["draggy"].time_to_complete > r.runs["original"].time_to_complete
    assert r.runs["draggy"].energy > r.runs["original"].energy
    lines = r.csv_text().splitlines()
    assert lines[0].startswith("vehicle,t (s),x (m),y (m)")
    assert len(lines) == 1 + sum(len(run.t) for run in r.runs.values())
    pytest.importorskip("matplotlib")
    plot_mission(r, tmp_path / "mission.png")
    assert (tmp_path / "mission.png").stat().st_size > 1000


@pytest.mark.slow
def test_saturated_yaw_moment_still_turns(models):
    opts = MissionOptions(yaw_limit=0.2)
    r = run_mission({"original": models["original"]}, MISSIONS / "five_waypoints.csv",
                    options=opts)
    run = r.runs["original"]
    assert np.max(np.abs(run.tau[:, 1])) == pytest.approx(0.2)
    assert run.completed


@pytest.mark.parametrize("name,line,words", [
    ("bad-one-waypoint.csv", 2, "at least two waypoints"),
    ("bad-repeated-waypoint.csv", 4, "repeats the previous one"),
])
def test_bad_mission_fixtures(name, line, words):
    with pytest.raises(MissionError) as exc:
        read_waypoints(MISSIONS / name)
    assert isinstance(exc.value, AuvModelError) and isinstance(exc.value, ValueError)
    assert exc.value.line == line
    assert str(exc.value).startswith(f"{MISSIONS / name}:{line}: ")
    assert words in str(exc.value)


@pytest.mark.parametrize("text,line,words", [
    ("x (m),y (m)\n", 1, "at least two waypoints"),
    ("", 1, "no header"),
    ("north,east\n0,0\n1,0\n", 1, "header"),
    ("x (m),y (m)\n0,0\n\n# a comment\n1,zero\n", 5, "not a pair of numbers"),
    ("x (m),y (m)\n0,0\n1,nan\n", 3, "not finite"),
    ("x (m),y (m)\n0,0\n1,2,3\n", 3, "expected 2 values"),
])
def test_bad_waypoint_text(tmp_path, text, line, words):
    p = tmp_path / "w.csv"
    p.write_text(text)
    with pytest.raises(MissionError) as exc:
        read_waypoints(p)
    assert exc.value.line == line and words in str(exc.value)


def test_waypoint_lines_are_file_lines(tmp_path):
    p = tmp_path / "w.csv"
    p.write_text("# mission\nx (m),y (m)\n\n0,0\n# turn\n5,5\n")
    w = read_waypoints(p)
    assert w.points == ((0.0, 0.0), (5.0, 5.0)) and w.lines == (4, 6)


def test_bad_options_and_no_vehicle(models):
    with pytest.raises(MissionError, match="lookahead"):
        MissionOptions(lookahead=0.0)
    with pytest.raises(MissionError, match="no vehicle"):
        run_mission({}, MISSIONS / "straight_leg.csv")


@pytest.mark.slow
def test_simulate_mission_command(tmp_path):
    import yaml
    from click.testing import CliRunner
    from auvmodel.cli.main import cli
    a, b = tmp_path / "a.yaml", tmp_path / "b.yaml"
    a.write_text(specs.dump(planar_spec()))
    heavy = planar_spec()
    heavy["damping"]["surge"]["nominal"]["quadratic"] *= 2
    b.write_text(specs.dump(heavy))
    report = tmp_path / "m.yaml"
    leg = tmp_path / "leg.csv"          # the straight leg, half as long: settled by 30 m
    leg.write_text("x (m),y (m)\n0,0\n30,0\n")
    res = CliRunner().invoke(cli, ["simulate", str(a), str(b), "--mission", str(leg),
                                   "--current", "0.0", "0.1", "-o", str(tmp_path / "m.csv"),
                                   "--report", str(report)])
    assert res.exit_code == 0, res.stderr
    veh = yaml.safe_load(report.read_text())["vehicles"]
    offsets = [abs(v["legs"][0]["final_offset"]) for v in veh.values()]
    assert offsets[1] > offsets[0] > 0
    bad = CliRunner().invoke(cli, ["simulate", str(a), str(b), "--duration", "1",
                                   "--thrust", "surge=1"])
    assert bad.exit_code == 2
