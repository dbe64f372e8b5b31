"""The `auvmodel cfd` commands on the seed 001 fixtures."""
from __future__ import annotations

import pytest
import yaml
from click.testing import CliRunner

from auvmodel.cli.main import cli

from conftest import FIXTURES

SEED001 = FIXTURES / "seed001"


def test_mesh_study_command_reports_table4_and_warns():
    res = CliRunner().invoke(cli, ["cfd", "mesh-study", str(SEED001 / "mesh_study_table4.csv"),
                                   "--selected", "0.025", "--tolerance", "3"])
    assert res.exit_code == 0, res.stderr
    block = yaml.safe_load(res.stdout)
    assert block["failed"][0]["face_size"] == pytest.approx(0.1)
    assert block["richardson"]["observed_order"] == pytest.approx(6.8, abs=0.05)
    assert block["richardson_cells"]["observed_order"] == pytest.approx(6.6, abs=0.05)
    rng = block["converged_range"]
    assert rng["max_deviation_from_selected_percent"] == pytest.approx(2.8, abs=5e-2)
    assert rng["max_deviation_from_finest_percent"] == pytest.approx(2.9, abs=5e-2)
    assert "above 1.5 x the formal order" in res.stderr and "below 1.3" in res.stderr


def test_validate_command_shows_the_papers_errors_and_gates(tmp_path):
    t5 = CliRunner().invoke(cli, ["cfd", "validate", str(SEED001 / "validation_table5.csv")])
    assert t5.exit_code == 0
    b5 = yaml.safe_load(t5.stdout)
    assert b5["printed_mismatch_lines"] == [7] and b5["result"] == "pass"
    assert b5["rows"][5]["error_percent"] == pytest.approx(2.78, abs=0.005)
    t6 = CliRunner().invoke(cli, ["cfd", "validate", str(SEED001 / "validation_table6.csv"),
                                  "-o", str(tmp_path / "v.yaml")])
    assert t6.exit_code == 3                               # a gate failed: 6.79 % > 5 %
    b6 = yaml.safe_load((tmp_path / "v.yaml").read_text())
    assert b6["printed_mismatch_lines"] == [6]
    assert b6["rows"][4]["error_percent"] == pytest.approx(1.22, abs=0.005)
    ok = CliRunner().invoke(cli, ["cfd", "validate", str(SEED001 / "validation_table6.csv"),
                                  "--tolerance", "7"])
    assert ok.exit_code == 0


SWEEPS = FIXTURES / "seed001_sweeps"


def test_sweep_command_goldens():
    t11 = CliRunner().invoke(cli, ["cfd", "sweep", str(SWEEPS / "table11_parameter1.csv"),
                                   "--order", "3", "--quantity", "drag_x"])
    assert t11.exit_code == 0, t11.stderr
    q = yaml.safe_load(t11.stdout)["quantities"]["drag_x"]
    assert q["optimum"]["parameter"] == pytest.approx(27.5, abs=5e-2)
    assert not q["optimum"]["at_boundary"]
    t13 = CliRunner().invoke(cli, ["cfd", "sweep", str(SWEEPS / "table13_convex_parameter2.csv"),
                                   "--order", "3"])
    assert t13.exit_code == 0, t13.stderr
    raw = next(iter(yaml.safe_load(t13.stdout)["quantities"].values()))["raw_best"]
    assert raw["parameter"] == 290
    t15 = CliRunner().invoke(cli, ["cfd", "sweep", str(SWEEPS / "table15_pre_post.csv"),
                                   "--change", "--order", "none"])
    assert t15.exit_code == 0, t15.stderr
    qs = yaml.safe_load(t15.stdout)["quantities"]
    assert qs["drag_x"]["change"]["reduction_percent"] == pytest.approx(18.338, abs=5e-4)
    assert qs["drag_z"]["change"]["reduction_percent"] == pytest.approx(32.083, abs=5e-4)
    bad = CliRunner().invoke(cli, ["cfd", "sweep", str(SWEEPS / "table11_parameter1.csv"),
                                   "--order", "x"])
    assert bad.exit_code == 2


def test_pmm_command_on_a_synthetic_heave_run(tmp_path):
    import numpy as np
    a, f_hz, ma, d = 0.02, 0.5, 12.0, 30.0
    w = 2 * np.pi * f_hz
    t = np.arange(0, 12.0, 0.01)
    z = a * np.sin(w * t)
    # F on the body = −(M_A z̈ + D ż) = M_A a w² sin − D a w cos
    fz = ma * a * w * w * np.sin(w * t) - d * a * w * np.cos(w * t)
    rows = ["t (s),z (m),Fz (N)"] + [f"{x:.6f},{y:.9e},{g:.9e}" for x, y, g in zip(t, z, fz)]
    path = tmp_path / "heave.csv"
    path.write_text("\n".join(rows) + "\n")
    res = CliRunner().invoke(cli, ["cfd", "pmm", str(path), "--motion", "heave",
                                   "--amplitude", str(a), "--frequency", str(f_hz),
                                   "--frequency-unit", "Hz", "--nondim", "none"])
    assert res.exit_code == 0, res.stderr
    block = yaml.safe_load(res.stdout)
    src_ma = block["added_mass"]["sources"][0]
    src_d = block["damping"]["sources"][0]
    assert src_ma["value"] == pytest.approx(ma, rel=1e-3)
    assert src_d["linear"] == pytest.approx(d, rel=1e-3)
    spec = tmp_path / "s.yaml"
    CliRunner().invoke(cli, ["fit-damping", str(FIXTURES / "ciscrea" / "starccm" / "heave.yaml"),
                             "-o", str(spec), "-q"])
    into = CliRunner().invoke(cli, ["cfd", "pmm", str(path), "--motion", "heave",
                                    "--nondim", "none", "--into", str(spec)])
    assert into.exit_code == 0, into.stderr
    s = yaml.safe_load(spec.read_text())
    heave = s["damping"]["heave"]
    assert heave["sources"]["pmm-0.5Hz"]["owner"] == "cfd pmm"
    # the PMM run informs the linear term only: the quadratic nominal stays the CFD one
    assert heave["nominal"]["quadratic"] == pytest.approx(82.4423, rel=1e-4)
    assert heave["nominal"]["linear"] == pytest.approx(d / 2, rel=1e-3)   # mean with 0 (dropped)
    assert s["added_mass"]["diagonal"][2] == pytest.approx(ma, rel=1e-3)
    assert s["added_mass"]["diagonal"][0] == 0.0
    short = CliRunner().invoke(cli, ["cfd", "pmm", str(path), "--motion", "heave",
                                     "--frequency", "0.05", "--frequency-unit", "Hz"])
    assert short.exit_code == 1


def test_setup_command_ciscrea_reynolds_and_warning():
    res = CliRunner().invoke(cli, ["cfd", "setup", "--length", "0.525", "--speed", "1"])
    assert res.exit_code == 0, res.stderr
    block = yaml.safe_load(res.stdout)
    assert block["speeds"][0]["reynolds"] / 1e5 == pytest.approx(4.42, abs=5e-3)
    assert "transition" in res.stderr
    bad = CliRunner().invoke(cli, ["cfd", "setup", "--length", "0", "--speed", "1"])
    assert bad.exit_code == 1
