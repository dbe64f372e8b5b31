"""``auvmodel diff`` prints plain lines (not a quoted YAML string); --json/--yaml as data."""
from __future__ import annotations

import json

import yaml
from click.testing import CliRunner

from auvmodel.cli.main import cli


def _spec(path, mass):
    res = CliRunner().invoke(cli, ["rigid-body", "--mass", str(mass), "--cg", "0", "0", "0.01",
                                   "--inertia", "0.2", "0.3", "0.3", "-o", str(path)])
    assert res.exit_code == 0, res.stderr
    return path


def test_diff_prints_readable_lines_and_data_on_request(tmp_path):
    a, b = _spec(tmp_path / "a.yaml", 11.5), _spec(tmp_path / "b.yaml", 12.0)
    res = CliRunner().invoke(cli, ["diff", str(a), str(b)])
    assert res.exit_code == 4
    lines = res.stdout.splitlines()
    assert lines[0].startswith("specs drift: ") and "beyond tolerance" in lines[0]
    assert "  DRIFT rigid_body.mass: 11.5 -> 12.0 (relative 0.0417)" in lines
    assert "\\n" not in res.stdout and not res.stdout.startswith(("'", '"', "|"))
    doc = json.loads(CliRunner().invoke(cli, ["diff", str(a), str(b), "--json"]).stdout)
    assert doc["drift"] is True
    assert {"path": "rigid_body.mass", "a": 11.5, "b": 12.0, "kind": "number",
            "beyond_tolerance": True} in doc["differences"]
    as_yaml = yaml.safe_load(CliRunner().invoke(cli, ["diff", str(a), str(b), "--yaml"]).stdout)
    assert as_yaml["differences"] == doc["differences"]
    same = CliRunner().invoke(cli, ["diff", str(a), str(a)])
    assert same.exit_code == 0 and same.stdout.startswith("specs agree (rtol 1e-09, atol 0;")
