"""``experiment trajectory`` and ``validate`` on a synthetic log of a known model: the true
model predicts it (> 95 %), the model with D_Q halved does not and the gate exits 3; the
identified sources carry their intervals and the log's sha256."""
from __future__ import annotations

import hashlib

import pytest
import yaml
from click.testing import CliRunner

from auvmodel.cli.main import cli
from auvmodel.pipeline.experiments import synthetic as sy

pytestmark = pytest.mark.slow
MCC = "# kg / kg.m / kg.m^2\n" + "".join(
    " ".join(str(v if i == j else 0) for j in range(6)) + "\n"
    for i, v in enumerate((6, 13, 15, 0.2, 0.2, 0.15)))
# D_L, D_Q of the known model (synthetic.ROV); M_RB 20 kg, inertia 0.3 0.4 0.45 + M_A above
DAMPING = "dof,linear,quadratic\n" + "".join(
    f"{d},{lin},{q}\n" for d, lin, q in zip(("surge", "sway", "heave", "roll", "pitch", "yaw"),
                                             sy.ROV.linear, sy.ROV.quadratic))


def run(*args):
    return CliRunner().invoke(cli, [str(a) for a in args], catch_exceptions=False)


def _spec(folder, name, damping_text):
    spec = folder / f"{name}.yaml"
    (folder / "am.mcc").write_text(MCC)
    (folder / f"{name}.csv").write_text(damping_text)
    assert run("rigid-body", "--mass", 20, "--cg", 0, 0, 0, "--inertia", 0.3, 0.4, 0.45,
               "-o", spec).exit_code == 0
    assert run("added-mass", folder / "am.mcc", "--axes", "fossen", "-o", spec).exit_code == 0
    assert run("fit-damping", folder / f"{name}.csv", "--format", "published-fit-csv",
               "--source", "known", "-o", spec).exit_code == 0
    return spec


@pytest.fixture(scope="module")
def case(tmp_path_factory):
    folder = tmp_path_factory.mktemp("validate")
    log = folder / "run.csv"
    sy.write_csv(sy.synthesize(duration=180.0, seed=7), log)
    halved = "dof,linear,quadratic\n" + "".join(
        f"{d},{lin},{q / 2}\n" for d, lin, q in zip(
            ("surge", "sway", "heave", "roll", "pitch", "yaw"), sy.ROV.linear,
            sy.ROV.quadratic))
    return folder, log, _spec(folder, "true", DAMPING), _spec(folder, "halved", halved)


def test_true_model_fits_above_95_percent_and_passes_the_gate(case):
    folder, log, true, _ = case
    res = run("validate", true, log, "--min-fit", 95, "-o", folder / "rep.yaml")
    assert res.exit_code == 0, res.output
    rep = yaml.safe_load((folder / "rep.yaml").read_text())
    fits = {d: v["fit_percent"] for d, v in rep["runs"][0]["dofs"].items()}
    assert min(fits.values()) > 95.0, fits
    assert rep["gate"]["passed"] and rep["runs"][0]["windows"]


def test_halved_quadratic_damping_falls_clearly_and_the_gate_exits_3(case):
    folder, log, _, halved = case
    res = run("validate", halved, log, "--min-fit", 95, "-o", folder / "rep2.yaml")
    assert res.exit_code == 3
    rep = yaml.safe_load((folder / "rep2.yaml").read_text())
    assert rep["min_fit_percent"] < 80.0 and not rep["gate"]["passed"]
    assert "FAILED" in res.output


def test_identified_sources_go_into_the_spec_with_intervals_and_provenance(case):
    folder, log, true, _ = case
    out = folder / "id.yaml"
    out.write_text(true.read_text())               # the known model's spec, plus the log
    res = run("experiment", "trajectory", log, "--stop", 120, "-o", out)
    assert res.exit_code == 0, res.output
    spec = yaml.safe_load(out.read_text())
    src = spec["damping"]["surge"]["sources"]["trajectory"]
    assert src["owner"] == "experiment" and src["kind"] == "experiment"
    lo, hi = src["symmetric"]["ci95"]["quadratic"]
    assert lo < src["symmetric"]["quadratic"] < hi
    assert src["inputs"][0]["sha256"] == hashlib.sha256(log.read_bytes()).hexdigest()
    assert src["identification"]["inertia"]["value"] == pytest.approx(26.0, rel=0.01)
    assert set(spec["damping"]["surge"]["sources"]) == {"known", "trajectory"}
    assert spec["damping"]["surge"]["margin"]["n_sources"] == 2        # re-merged
    # each source alone predicts the run: the per-source report names both
    res = run("validate", out, log, "--per-source", "-o", folder / "rep3.yaml")
    rep = yaml.safe_load((folder / "rep3.yaml").read_text())
    assert rep["sources"]["trajectory"]["min_fit_percent"] > 95.0
    assert rep["sources"]["known"]["min_fit_percent"] > 95.0
