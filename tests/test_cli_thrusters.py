"""``auvmodel thrusters``, the CISCREA build with its six propellers, and the commands that
take the thrusters (simulate, linearize) through the CLI."""
from __future__ import annotations

import xml.etree.ElementTree as ET

import pytest
import yaml
from click.testing import CliRunner

from auvmodel.cli.main import cli
from auvmodel.parsers.errors import SpecError
from auvmodel.pipeline.core import spec as specs

from conftest import CISCREA, ciscrea_manifest_text, decoupled_spec

LAYOUT = CISCREA / "thrusters" / "layout.yaml"


def run(*args):
    return CliRunner().invoke(cli, [str(a) for a in args])


@pytest.fixture
def base(tmp_path):
    path = tmp_path / "base.yaml"
    path.write_text(specs.dump(decoupled_spec()))
    return path


def test_thrusters_command_writes_reports_and_plots(tmp_path, base):
    out, rep, png = tmp_path / "t.yaml", tmp_path / "r.yaml", tmp_path / "p.png"
    res = run("thrusters", base, "--layout", LAYOUT, "-o", out, "--report", rep, "--plot", png,
              "--pair", "sway", "yaw", "--require-dof", "surge", "--require-speed", "yaw=4")
    assert res.exit_code == 0, res.stderr
    assert "rank 5; controlled: surge, sway, heave, roll, yaw; uncontrolled: pitch" in res.stderr
    assert "gate pass: controllable surge" in res.stderr and "gate pass: speed yaw" in res.stderr
    spec = specs.load(out)
    assert list(spec["actuators"]["thrusters"]) == ["H1", "H2", "H3", "H4", "V1", "V2"]
    assert spec["damping"] == decoupled_spec()["damping"]            # nothing else touched
    doc = yaml.safe_load(rep.read_text())
    assert doc["attainable_wrench"]["yaw"]["max"] == pytest.approx(6.0, abs=1e-4)
    assert doc["speed_envelope"]["surge"]["speed_forward"] > 0
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    # the spec alone (no --layout) is analysed again, same numbers
    again = run("thrusters", out)
    assert again.exit_code == 0 and "yaw   " in again.stdout          # the report: stdout


def test_thruster_gates_exit_3(tmp_path, base):
    res = run("thrusters", base, "--layout", LAYOUT, "-o", tmp_path / "t.yaml",
              "--require-dof", "pitch", "--require-speed", "surge=5")
    assert res.exit_code == 3
    assert "gate FAIL: controllable pitch" in res.stderr and "gate FAIL: speed surge" in res.stderr
    assert (tmp_path / "t.yaml").exists()                # the spec is written all the same


def test_a_spec_without_thrusters_is_refused(base):
    res = run("thrusters", base)
    assert res.exit_code == 1 and "no actuators block" in res.stderr and "--layout" in res.stderr


def test_fins_are_refused_in_the_spec(tmp_path, base):
    out = tmp_path / "t.yaml"
    assert run("thrusters", base, "--layout", LAYOUT, "-o", out).exit_code == 0
    text = out.read_text().replace("actuators:\n", "actuators:\n  fins: {rudder: {}}\n", 1)
    (tmp_path / "f.yaml").write_text(text)
    with pytest.raises(SpecError, match="fins") as err:
        specs.load(tmp_path / "f.yaml")
    assert err.value.line is not None


def test_simulate_and_linearize_take_the_thrusters(tmp_path, base):
    spec = tmp_path / "t.yaml"
    run("thrusters", base, "--layout", LAYOUT, "-o", spec)
    res = run("simulate", spec, "--thrust", "yaw=20", "--duration", "3", "--dt", "0.5",
              "--csv", "-")
    assert res.exit_code == 0, res.stderr
    head = res.stdout.splitlines()[0].split(",")
    assert "f_H1" in head and "N_applied" in head
    last = dict(zip(head, map(float, res.stdout.splitlines()[-1].split(","))))
    assert last["N_applied"] == pytest.approx(6.0, abs=1e-4)           # saturated
    ideal = run("simulate", spec, "--thrust", "yaw=20", "--duration", "3", "--dt", "0.5",
                "--ideal-thrusters", "--csv", "-")
    assert "f_H1" not in ideal.stdout.splitlines()[0]
    lin = run("linearize", spec)
    assert lin.exit_code == 0 and yaml.safe_load(lin.stdout)["thruster_inputs"]["inputs"][0] == "H1"


def test_ciscrea_build_has_its_six_propellers(ciscrea_build):
    out, spec, res = ciscrea_build
    assert res.exit_code == 0
    act = spec["actuators"]
    assert list(act["thrusters"]) == ["H1", "H2", "H3", "H4", "V1", "V2"]
    assert act["rank"] == 5 and act["uncontrolled"] == ["pitch"]
    report = (out / "CISCREA_report.md").read_text()
    assert "## Thrusters" in report and "| yaw | -6 N m | 6 N m | 4.861 |" in report
    assert "| surge | -20 N | 28.28 N | 0.9615 |" in report
    for gate in ("controllable yaw", "speed surge", "speed yaw"):
        assert f"| {gate} | pass |" in report
    assert "CISCREA_thrusters.png" in report and (out / "CISCREA_thrusters.png").exists()
    sdf = ET.parse(out / "CISCREA.sdf").getroot()
    assert len([p for p in sdf.iter("plugin") if p.get("name") == "gz::sim::systems::Thruster"]) == 6
    uuv = (out / "CISCREA_uuv.urdf.xacro").read_text()
    assert uuv.count("libuuv_thruster_ros_plugin.so") == 6
    # the compensator keeps Table 10's typed limit of 6 N·m, the thrusters' attainable torque
    assert spec["compensator"]["yaw"]["limits"]["tau_max"] == 6.0


def test_manifest_fins_are_refused_with_their_line(tmp_path):
    text = ciscrea_manifest_text()
    layout = next(line for line in text.splitlines() if line.startswith("  layout: "))
    text = text.replace(layout + "\n", layout + "\n  fins: [rudder]\n")
    path = tmp_path / "manifest-fins.yaml"
    path.write_text(text)
    res = run("build", path, "--outdir", tmp_path / "out")
    line = text.splitlines().index("  fins: [rudder]") + 1
    assert res.exit_code == 1 and f"{path}:{line}:" in res.stderr
    assert "fins) are not modelled" in res.stderr
