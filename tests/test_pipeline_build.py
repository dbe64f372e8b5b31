"""`auvmodel build` on the bundled CISCREA manifest: the seed goldens end to end."""
from __future__ import annotations

import pytest
from click.testing import CliRunner

from auvmodel.cli.main import cli
from auvmodel.parsers.errors import ParseError
from auvmodel.pipeline.build.manifest import read_manifest

from conftest import CISCREA, ciscrea_manifest_text

MANIFEST = CISCREA / "manifest.yaml"


@pytest.fixture
def built(ciscrea_build):
    return ciscrea_build            # one build of MANIFEST per session (conftest)


def test_damping_goldens(built):
    _, spec, _ = built
    d = spec["damping"]
    star = d["surge"]["sources"]["starccm"]["directions"]["positive"]
    assert star["quadratic"]["value"] == pytest.approx(25.7540, rel=1e-4)
    assert star["rmse"] == pytest.approx(0.0229391, rel=1e-4)
    heave = d["heave"]["sources"]["starccm"]["directions"]["positive"]
    assert heave["linear"]["state"] == "dropped"
    # Table 9: the mean of the pool experiment (refitted from the synthetic log) and the CFX fit
    assert d["surge"]["nominal"]["linear"] == pytest.approx(5.379, abs=5e-4)
    assert d["surge"]["nominal"]["quadratic"] == pytest.approx(25.0, rel=1e-5)
    pool = d["surge"]["sources"]["pool-experiment"]["directions"]["positive"]
    assert pool["quadratic"]["value"] == pytest.approx(21.4, rel=1e-5)
    assert pool["linear"]["value"] == pytest.approx(10.75, rel=1e-5)
    cfx = d["surge"]["sources"]["cfx"]["directions"]["positive"]
    assert cfx["quadratic"]["value"] == pytest.approx(28.7924, rel=1e-4)   # Table 7 CFX refit
    assert d["sway"]["nominal"] == {"linear": 4.88, "quadratic": 57.48}
    assert "Table 9" in d["sway"]["override"]["reason"]
    assert any("overridden by the manifest" in a for a in spec["provenance"]["assumptions"])


def test_compensator_rigid_body_and_added_mass(built):
    _, spec, _ = built
    c = spec["compensator"]["yaw"]
    assert c["delta"]["range"] == pytest.approx([0.0197, 0.4265])
    assert c["margins"]["compensated"]["percent"] == pytest.approx(23.7, abs=5e-2)
    assert c["limits"]["steady_thrust_at_range_end"] == pytest.approx(4.0776)
    assert spec["rigid_body"]["mass_matrix"][0][0] == pytest.approx(15.643)
    assert spec["rigid_body"]["inertia_about_reference"][0][2] == pytest.approx(0.0029)
    am = spec["added_mass"]
    import numpy as np
    assert np.diag(am["sources"]["ciscrea_ma1"]["matrix"]) == pytest.approx(
        [11.985, 20.261, 67.141, 0.385, 0.791, 0.138])                      # eq. 12
    mcc = am["sources"]["ciscrea_ma2_block"]
    assert np.diag(mcc["matrix"]) == pytest.approx([11.8, 17.9, 52.7, 0.91, 1.54, 0.0854])
    assert not mcc["checks"]["positive_definite"]                          # eq. 13 alone
    assert am["checks"]["positive_definite"]                               # the mean is PD
    assert am["comparison"]["diagonal_percent"]["heave"] == pytest.approx(
        100 * (52.7 - 67.141) / 67.141)                                    # Table 5
    assert am["effective_inertia"]["yaw"] == pytest.approx(0.3578 + (0.138 + 0.0854) / 2)


def test_report_and_plot(built):
    out, _, res = built
    report = (out / "CISCREA_report.md").read_text()
    assert "| surge | 5.3794 | 25 |" in report and "23.7 %" in report
    assert "## Quality gates" in report and "FAIL" not in report
    assert (out / "CISCREA_damping.png").read_bytes()[:4] == b"\x89PNG"


@pytest.mark.slow
def test_gate_failure_exits_3_and_manifest_errors_name_the_line(tmp_path):
    import yaml
    data = yaml.safe_load(ciscrea_manifest_text())
    data["gates"]["max_margin_percent"] = 10
    data["plots"] = False                       # the gate is all this build checks: no plots
    data.pop("uncertainty", None)               # and no uncertainty study
    strict = tmp_path / "manifest-strict.yaml"
    strict.write_text(yaml.safe_dump(data, sort_keys=False))
    res = CliRunner().invoke(cli, ["build", str(strict), "--outdir", str(tmp_path / "out")])
    assert res.exit_code == 3 and "gate FAIL: margin surge" in res.stderr
    bad = tmp_path / "bad.yaml"
    bad.write_text("auvmodel_manifest: 1\nname: X\ndamping:\n  - {file: nope.csv}\n")
    res = CliRunner().invoke(cli, ["build", str(bad), "--outdir", str(tmp_path / "o")])
    assert res.exit_code == 1 and "bad.yaml:4:" in res.stderr
    wrong = tmp_path / "w.yaml"
    wrong.write_text("auvmodel_manifest: 1\nname: X\nexports: [sdf]\n")
    with pytest.raises(ParseError) as err:
        read_manifest(str(wrong))
    assert err.value.line == 3


def test_operating_range_gate():
    from auvmodel.pipeline.build.build import evaluate_gates
    spec = {"damping": {"surge": {"margin": {"speed_range": [0.0, 0.5]}}}}
    ok, bad = evaluate_gates(spec, {"operating_range": {"surge": [-0.4, 0.5]}})[0], \
        evaluate_gates(spec, {"operating_range": {"surge": [0.0, 1.0]}})[0]
    assert ok["passed"] and not bad["passed"] and "0.5" in bad["detail"]
