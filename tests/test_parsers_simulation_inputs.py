"""Simulation inputs: waypoint files (parsers/waypoints.py) and thrust schedules
(parsers/thrust_schedule.py) as records, and their bad lines."""
from __future__ import annotations

import numpy as np
import pytest

from auvmodel.parsers import registry
from auvmodel.parsers.errors import ParseError
from auvmodel.parsers.thrust_schedule import ThrustSchedule, read_thrust_schedule
from auvmodel.parsers.waypoints import Waypoints, read_waypoints

from conftest import FIXTURES

MISSIONS = FIXTURES / "missions"


def test_waypoints_record():
    w = registry.read(MISSIONS / "five_waypoints.csv")
    assert isinstance(w, Waypoints) and w.format == "waypoints"
    assert w.array.shape == (len(w.points), 2) and len(w.lines) == len(w.points)
    assert w.path == str(MISSIONS / "five_waypoints.csv")


@pytest.mark.parametrize("name, line", [("bad-one-waypoint.csv", 2),
                                        ("bad-repeated-waypoint.csv", 4)])
def test_bad_waypoint_files_are_parse_errors_with_lines(name, line):
    with pytest.raises(ParseError) as err:
        read_waypoints(MISSIONS / name)
    assert err.value.line == line and str(err.value).startswith(f"{MISSIONS / name}:{line}: ")


def test_schedule_rows_keep_their_lines(tmp_path):
    p = tmp_path / "s.csv"
    p.write_text("# step in yaw\nt (s),X (N),Y (N),Z (N),K (N m),M (N m),N (N m)\n"
                 "0,5,0,0,0,0,0\n\n10,0,0,0,0,0,0.5\n")
    s = registry.read(p)
    assert isinstance(s, ThrustSchedule) and s.format == "thrust-schedule"
    assert s.times.tolist() == [0.0, 10.0] and s.lines.tolist() == [3, 5]
    assert s.thrust.shape == (2, 6) and s.thrust[1, 5] == 0.5 and s.thrust[0, 0] == 5.0
    assert not s.thrust.flags.writeable
    assert s.isclose(read_thrust_schedule(p))
    np.testing.assert_array_equal(s.thrust[:, 1:5], 0.0)


@pytest.mark.parametrize("text, line, words", [
    ("0,1,2\n", 1, "3 fields, expected t, X, Y, Z, K, M, N"),
    ("t,X,Y,Z,K,M,N\n0,1,0,0,0,0,0\n1,x1,0,0,0,0,0\n", 3, "not a number"),
    ("0,1,0,0,0,0,0\n2,1,0,0,0,0,0\n2,0,0,0,0,0,0\n", 3, "times must increase"),
    ("# nothing\n", 1, "no rows"),
])
def test_bad_schedules_name_the_line(tmp_path, text, line, words):
    p = tmp_path / "s.csv"
    p.write_text(text)
    with pytest.raises(ParseError, match=words) as err:
        read_thrust_schedule(p)
    assert err.value.line == line
