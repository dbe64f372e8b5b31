"""Readers of the thruster inputs: one propeller's bollard table, the thruster layout
(parsers/propeller_thrust.py, parsers/thruster_layout.py); every refusal names its line."""
from __future__ import annotations

import math

import pytest

from auvmodel.parsers import registry
from auvmodel.parsers.errors import ParseError, UnitError
from auvmodel.parsers.propeller_thrust import read_propeller_thrust
from auvmodel.parsers.thruster_layout import read_thruster_layout

from conftest import CISCREA

BOLLARD = CISCREA / "thrusters" / "propeller_bollard.csv"


def test_ciscrea_bollard_table():
    t = registry.read(BOLLARD)
    assert t.format == "propeller-thrust" and t.command_unit == "signal"
    assert t.dead_band == 25.0 and t.dead_band_line == 3
    assert t.forward.commands.tolist() == list(range(30, 121, 10))
    assert t.forward.thrust[-1] == 10.0 and t.reverse.thrust[-1] == 7.0711
    assert t.forward.lines[0] == 5
    assert t.isclose(read_propeller_thrust(BOLLARD))


def test_one_sided_table_and_empty_cells(tmp_path):
    p = tmp_path / "t.csv"
    p.write_text("command;thrust+ [kgf]\n0;0\n50;0,5\n100;1,2\n")       # decimal commas
    t = read_propeller_thrust(p)
    assert t.reverse is None and t.command_unit is None
    assert t.forward.thrust[-1] == pytest.approx(1.2 * 9.80665)
    p.write_text("command,forward (N),reverse (N)\n0,0,0\n40,1,\n80,4,3\n")
    t = read_propeller_thrust(p)
    assert t.forward.commands.tolist() == [0, 40, 80] and t.reverse.commands.tolist() == [0, 80]


@pytest.mark.parametrize("text, line, match", [
    ("", 1, "empty"),
    ("cmd,forward (N)\n0,0\n", 1, "first column must be 'command'"),
    ("command,fwd\n0,0\n", 1, "has no unit"),
    ("command,forward (m/s)\n0,0\n", 1, "expected a force"),
    ("command,side (N)\n0,0\n", 1, "not 'forward' or 'reverse'"),
    ("command,forward (N),+ (N)\n0,0,0\n", 1, "given twice"),
    ("command,forward (N)\n0,0\n-5,1\n", 3, "magnitude"),
    ("command,forward (N)\n0,0\n50,2\n40,3\n", 4, "does not increase"),
    ("command,forward (N)\n0,0\n50,3\n90,2\n", 4, "thrust falls"),
    ("command,forward (N)\n0,0\n50,-1\n", 3, "thrust magnitude"),
    ("command,forward (N)\n0,0\n", 1, "at least 2"),
    ("# dead_band: -3\ncommand,forward (N)\n0,0\n9,1\n", 1, "dead_band"),
    ("command,forward (N)\n0,0,7\n", 2, "fields"),
])
def test_bad_bollard_tables(tmp_path, text, line, match):
    p = tmp_path / "bad.csv"
    p.write_text(text)
    with pytest.raises((ParseError, UnitError), match=match) as err:
        read_propeller_thrust(p)
    assert err.value.line == line and err.value.path == str(p)


def test_ciscrea_layout():
    lay = registry.read(CISCREA / "thrusters" / "layout.yaml")
    assert lay.format == "thruster-layout" and lay.vehicle == "CISCREA"
    assert [t.name for t in lay.thrusters] == ["H1", "H2", "H3", "H4", "V1", "V2"]
    h1, v1 = lay.thrusters[0], lay.thrusters[4]
    s = 1 / math.sqrt(2)
    assert h1.direction == pytest.approx((s, -s, 0)) and "normalised" in h1.direction_note
    assert v1.direction == (0.0, 0.0, 1.0) and v1.position == (0.0, -0.16, 0.0)
    assert h1.curve == "table" and h1.dead_band == 25.0 and h1.bollard is not None
    assert h1.line == 8


def layout(tmp_path, body: str, name="l.yaml"):
    p = tmp_path / name
    p.write_text("auvmodel_thrusters: 1\n" + body)
    return p


@pytest.mark.parametrize("body, line, match", [
    ("thrusters: []\n", 2, "non-empty list"),
    ("thrusters:\n  - {position: [0, 0, 0], direction: [1, 0, 0], quadratic: [1, 1]}\n", 3,
     "needs a `name:`"),
    ("thrusters:\n  - {name: a, direction: [1, 0, 0], quadratic: [1, 1]}\n", 3,
     "needs a position"),
    ("thrusters:\n  - {name: a, position: [0, 0, 0], quadratic: [1, 1]}\n", 3,
     "needs a direction"),
    ("thrusters:\n  - {name: a, position: [0, 0, 0], direction: [0, 0, 0], quadratic: [1, 1]}\n",
     3, "zero vector"),
    ("thrusters:\n  - {name: a, position: [0, 0, 0], direction: [1, 0, 0]}\n", 3,
     "no thrust curve"),
    ("thrusters:\n  - {name: a, position: [0, 0, 0], direction: [1, 0, 0], quadratic: [1, 1],"
     " bollard: x.csv}\n", 3, "gives bollard and quadratic"),
    ("thrusters:\n  - {name: a, position: [0, 0, 0], direction: [1, 0, 0], bollard: no.csv}\n",
     3, "does not exist"),
    ("thrusters:\n  - {name: a, position: [0, 0, 0], direction: [1, 0, 0], "
     "thrust_coefficient: 0.1}\n", 3, "needs propeller_diameter"),
    ("thrusters:\n  - {name: a, position: [0, 0, 0], direction: [1, 0, 0], quadratic: [1, 1], "
     "dead_band: 3}\n", 3, "dead_band is for a bollard table"),
    ("thrusters:\n  - {name: a, position: [0, 0, 0], direction: [1, 0, 0], quadratic: [1, 1], "
     "command_limits: [5, -5]}\n", 3, "empty or reversed"),
    ("thrusters:\n  - {name: a, position: [0, 0, 0], direction: [1, 0, 0], quadratic: [1, 1], "
     "thrust_limits: [1, 5]}\n", 3, "must include 0"),
    ("thrusters:\n  - {name: a, position: [0, 0, 0], direction: [1, 0, 0], quadratic: [1, 1], "
     "spin: cw}\n", 3, "unknown key 'spin'"),
    ("thrusters:\n  - {name: a, position: [0, 0, 0], direction: [1, 0, 0], quadratic: [1, 1]}\n"
     "  - {name: a, position: [0, 0, 0], direction: [1, 0, 0], quadratic: [1, 1]}\n", 4,
     "given twice"),
    ("fins:\n  - {name: rudder}\nthrusters: []\n", 2, r"fins\) are not modelled"),
])
def test_bad_layouts(tmp_path, body, line, match):
    p = layout(tmp_path, body)
    with pytest.raises(ParseError, match=match) as err:
        read_thruster_layout(p)
    assert err.value.line == line and err.value.path == str(p)


def test_defaults_groups_and_angles(tmp_path):
    p = layout(tmp_path, "defaults: {quadratic: [0.002, 0.001], command_limits: [-50, 50], "
               "direction: [1, 0, 0]}\nthrusters:\n"
               "  - {name: a, position: [0, 0, 0]}\n"
               "  - {name: b, position: [0, 0, 0], azimuth_deg: 90, elevation_deg: 0}\n"
               "  - {name: c, position: [0, 0, 0], bollard: " + str(BOLLARD) + "}\n")
    a, b, c = read_thruster_layout(p).thrusters
    assert a.direction == (1.0, 0.0, 0.0) and a.quadratic == (0.002, 0.001)
    assert b.direction == (0.0, 1.0, 0.0)                 # its own direction replaces d
    assert c.curve == "table" and c.quadratic is None     # its own curve replaces the fit


def test_the_readme_layout_example_reads(tmp_path):
    from conftest import ROOT
    text = (ROOT / "README.md").read_text(encoding="utf-8")
    block = text.split("**Layout file**", 1)[1].split("```yaml\n", 1)[1].split("```", 1)[0]
    p = tmp_path / "readme.yaml"
    p.write_text(block.replace("propeller_bollard.csv", str(BOLLARD)))
    lay = read_thruster_layout(p)
    assert [t.curve for t in lay.thrusters] == ["table", "table", "quadratic", "gz"]
    assert all(t.time_constant == 0.15 for t in lay.thrusters)
