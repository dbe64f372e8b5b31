"""`auvmodel batch` over generated variants and `auvmodel diff` between specs."""
from __future__ import annotations

import json
import xml.etree.ElementTree as ET

import pytest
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
            f"gates: {{max_margin_percent: 50}}\nplots: false\n")
    return folder


@pytest.mark.slow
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
    from auvmodel.pipeline.core import spec as specs
    b.write_text(specs.dump(spec))
    assert CliRunner().invoke(cli, ["diff", str(a), str(b), "--rtol", "1e-5"]).exit_code == 0
    drift = CliRunner().invoke(cli, ["diff", str(a), str(b)])
    assert drift.exit_code == 4 and "damping.surge.nominal.quadratic" in drift.stdout


def test_export_command_and_refusal(tmp_path, ciscrea_build):
    import scipy.io
    out, _, res = ciscrea_build            # fixtures/ciscrea/manifest.yaml, built once (conftest)
    assert res.exit_code == 0, res.stderr
    for name in ("CISCREA.sdf", "CISCREA_uuv.urdf.xacro", "CISCREA.mat", "CISCREA.json"):
        assert (out / name).exists(), name
    sdf = ET.parse(out / "CISCREA.sdf").getroot()
    assert float(next(sdf.iter("xUabsU")).text) < 0 and not list(sdf.iter("xUU"))
    mat = scipy.io.loadmat(out / "CISCREA.mat", squeeze_me=True)
    assert mat["vessel"]["MA"].item()[0, 0] > 0
    spec = tmp_path / "mcc.yaml"
    CliRunner().invoke(cli, ["added-mass", str(CISCREA.parent / "mcc" / "ciscrea_ma2_block.txt"),
                             "--axes", "fossen", "-o", str(spec)])
    refused = CliRunner().invoke(cli, ["export", str(spec), "--kind", "gz-sim",
                                       "-o", str(tmp_path / "x.sdf")])
    assert refused.exit_code == 1 and "positive definite" in refused.stderr
    assert not (tmp_path / "x.sdf").exists()
    ok = CliRunner().invoke(cli, ["export", str(out / "CISCREA.yaml"), "--kind", "json",
                                  "-o", str(tmp_path / "c.json")])
    assert ok.exit_code == 0 and json.loads((tmp_path / "c.json").read_text())
