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
    assert round(rng["max_deviation_from_selected_percent"], 1) == 2.8
    assert round(rng["max_deviation_from_finest_percent"], 1) == 2.9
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
