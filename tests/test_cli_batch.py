"""`auvmodel batch` over generated variants and `auvmodel diff` between specs."""
from __future__ import annotations

import json
import xml.etree.ElementTree as ET

import yaml
from click.testing import CliRunner

from auvmodel.cli.main import cli

from conftest import CISCREA

TABLE = CISCREA / "tables" / "table7_starccm.csv"


def variants(folder, n=50, broken=17):
    folder.mkdir()
    for k in range(n):
        table = "does-not-exist.csv" if k == broken else str(TABLE)
        (folder / f"v{k:02d}.yaml").write_text(
            f"auvmodel_manifest: 1\nname: variant{k}\nfluid: {{rho: {1000 + k}.0}}\n"
            f"damping:\n  - {{file: {table}}}\n"
            f"gates: {{max_margin_percent: 50}}\n")
    return folder


def test_batch_of_50_with_one_broken(tmp_path):
    folder = variants(tmp_path / "manifests")
    js, junit = tmp_path / "b.json", tmp_path / "b.xml"
    res = CliRunner().invoke(cli, ["batch", str(folder), "--jobs", "2", "--outdir",
                                   str(tmp_path / "out"), "--json", str(js), "--junit",
                                   str(junit)])
    assert res.exit_code == 1
    assert "v17.yaml:5:" in res.stderr and "does not exist" in res.stderr
    summary = json.loads(js.read_text())
    assert summary["jobs"] == 50 and summary["failed"] == 1 and summary["ok"] == 49
    suite = ET.parse(junit).getroot()
    cases = suite.findall(".//testcase")
    assert len(cases) == 50 and len(suite.findall(".//failure")) == 1
    assert (tmp_path / "out" / "000-v00" / "variant0.yaml").exists()


def test_diff_passes_within_and_fails_beyond_the_tolerance(tmp_path):
    res = CliRunner().invoke(cli, ["build", str(variants(tmp_path / "m", n=1, broken=-1) /
                                                "v00.yaml"), "--outdir", str(tmp_path / "o")])
    assert res.exit_code == 0, res.stderr
    a = tmp_path / "o" / "variant0.yaml"
    spec = yaml.safe_load(a.read_text())
    spec["damping"]["surge"]["nominal"]["quadratic"] *= 1 + 1e-6
    spec["provenance"]["commands"].append("edited")            # ignored by diff
    b = tmp_path / "b.yaml"
    from auvmodel.pipeline import spec as specs
    b.write_text(specs.dump(spec))
    assert CliRunner().invoke(cli, ["diff", str(a), str(b), "--rtol", "1e-5"]).exit_code == 0
    drift = CliRunner().invoke(cli, ["diff", str(a), str(b)])
    assert drift.exit_code == 4 and "damping.surge.nominal.quadratic" in drift.stdout
