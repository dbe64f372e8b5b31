"""The CLI's one error boundary, its exit-code table, and messages printed once."""
from __future__ import annotations

import re
from pathlib import Path

import pytest
from click.testing import CliRunner

from auvmodel.cli.common import EXIT_CODES
from auvmodel.cli.main import cli

ROOT = Path(__file__).resolve().parents[1]


@pytest.fixture
def ciscrea_spec(ciscrea_build):
    return ciscrea_build[0] / "CISCREA.yaml"           # the session's build, read only


def test_simulate_with_zero_duration_is_bad_input_not_a_traceback(ciscrea_spec):
    res = CliRunner().invoke(cli, ["simulate", str(ciscrea_spec), "--thrust", "surge=5",
                                   "--duration", "0"])
    assert res.exit_code == 1
    assert res.exception is None or isinstance(res.exception, SystemExit)
    assert "duration and the time step must be positive [s], not 0" in res.stderr


def test_export_uuv_prints_each_warning_once(ciscrea_spec, tmp_path):
    # the CISCREA spec has no volume: refused unless declared neutrally buoyant
    res = CliRunner().invoke(cli, ["export", str(ciscrea_spec), "--kind", "uuv",
                                   "-o", str(tmp_path / "v.urdf.xacro")])
    assert res.exit_code == 1 and "no displaced volume" in res.stderr
    res = CliRunner().invoke(cli, ["export", str(ciscrea_spec), "--kind", "uuv",
                                   "--neutrally-buoyant", "-o", str(tmp_path / "v.urdf.xacro")])
    assert res.exit_code == 0, res.output
    warnings = [line for line in res.stderr.splitlines() if line.startswith("warning:")]
    assert warnings, "the CISCREA spec has no volume: the export warns about buoyancy"
    assert len(warnings) == len(set(warnings)), warnings


def test_every_command_is_behind_the_boundary(tmp_path):
    # a file that is not a spec: each command reading one must exit 1 with path:line
    bad = tmp_path / "bad.yaml"
    bad.write_text("just: text\n")
    for argv in (["merge", str(bad)], ["export", str(bad), "--kind", "json", "-o",
                                        str(tmp_path / "x.json")],
                 ["linearize", str(bad)], ["simulate", str(bad), "--thrust", "surge=1",
                                           "--duration", "1"]):
        res = CliRunner().invoke(cli, argv)
        assert res.exit_code == 1, (argv, res.output)
        assert f"error: {bad}:1: not an auvmodel spec" in res.stderr


def test_exit_codes_used_by_the_cli_are_in_the_table():
    used = set()
    for f in (ROOT / "cli").glob("*.py"):
        text = f.read_text()
        used |= {int(n) for n in re.findall(r"(?:sys\.exit|SystemExit)\((\d)\)", text)}
    assert used <= set(EXIT_CODES), used - set(EXIT_CODES)
    assert set(EXIT_CODES) == {0, 1, 2, 3, 4, 130}            # 130: interrupted (Ctrl-C)
