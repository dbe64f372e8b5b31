"""``auvmodel uncertainty`` and the uncertainty sections of CISCREA's build report."""
from __future__ import annotations

import warnings

import pytest
import yaml
from click.testing import CliRunner

from conftest import decoupled_spec

from auvmodel.cli.main import cli
from auvmodel.pipeline.core import spec as specs


@pytest.fixture
def spec_file(tmp_path):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        path = tmp_path / "v.yaml"
        path.write_text(specs.dump(decoupled_spec()))
    return path


@pytest.mark.slow
def test_the_command_writes_the_study_and_its_plots(tmp_path, spec_file):
    pytest.importorskip("matplotlib")
    out = tmp_path / "u.yaml"
    res = CliRunner().invoke(cli, ["uncertainty", str(spec_file), "--samples", "40", "--dt",
                                   "0.05", "--duration", "5", "--step", "surge=10",
                                   "--pid", "yaw=2,0.5,1", "--sensitivity", "16",
                                   "--measure-next", "2", "-o", str(out),
                                   "--plots", str(tmp_path / "u")])
    assert res.exit_code == 0, res.output + res.stderr
    doc = yaml.safe_load(out.read_text())
    assert doc["design"]["samples"] == 40 and doc["design"]["corners"] == 64
    s = doc["outputs"]["surge.steady"]
    assert s["p5"] <= s["p50"] <= s["p95"] and s["envelope"][0] <= s["p5"]
    assert doc["outputs"]["yaw.pid.stable"]["stable_fraction"] == 1.0
    assert doc["sensitivity"]["method"].startswith("Sobol' indices, Saltelli et al. 2010")
    assert doc["measure_next"] and {"parameter", "output", "reduction_percent"} <= set(
        doc["measure_next"][0])
    for name in ("responses", "bode", "tornado"):
        assert (tmp_path / f"u_{name}.png").stat().st_size > 10_000
    assert "stable in 100.0 % of the samples" in res.stderr


def test_bad_pid_gains_are_a_usage_error(spec_file):
    res = CliRunner().invoke(cli, ["uncertainty", str(spec_file), "--pid", "yaw"])
    assert res.exit_code == 2 and "DOF=KP,KI,KD" in res.output + res.stderr


def test_ciscrea_report_shows_disagreement_envelopes_and_ranking(ciscrea_build):
    out, spec, res = ciscrea_build
    report = (out / "CISCREA_report.md").read_text()
    assert "## Do the sources agree?" in report
    assert "| surge | 4 |" in report and "outlying source: pool-experiment" in report
    assert "| heave | 4 |" in report and "agree: the sources agree" in report
    assert "## Uncertainty" in report and "| yaw.steady |" in report
    assert "Sensitivity (Sobol' indices" in report and "Measure next" in report
    assert "CISCREA_uncertainty_responses.png" in report
    # the 204 % raw yaw linear margin is explained: the compensated plant's gate
    line = next(x for x in report.splitlines() if x.startswith("| margin yaw (compensated)"))
    assert "| pass |" in line and "204.2 %" in line and "51.13 % of D_LA" in line
    assert "warning: damping surge: the sources disagree" in res.stderr
    assert spec["damping"]["surge"]["margin"]["disagreement"]["outlier"] == "pool-experiment"


def test_single_source_gates_say_not_measured():
    from auvmodel.pipeline.build.quality import margin_gates
    spec = {"damping": {"surge": {"margin": {"n_sources": 1, "linear": {"percent": None},
                                             "quadratic": {"percent": None}}}}}
    gates = margin_gates(spec, {"max_margin_percent": 50, "min_sources": 2})
    assert [g.get("status") for g in gates[:2]] == ["not measured", "not measured"]
    assert "spread not measured" in gates[0]["detail"]
    assert gates[-1]["name"] == "sources surge" and not gates[-1]["passed"]


def test_linear_margin_and_disagreement_gates():
    from auvmodel.pipeline.build.quality import margin_gates
    spec = {"damping": {"yaw": {"margin": {
        "n_sources": 3, "linear": {"percent": 204.0}, "quadratic": {"percent": 43.0},
        "force_spread_percent": 147.0,
        "disagreement": {"birge_ratio": 10.6, "note": "the sources disagree"}}}}}
    gates = {g["name"]: g for g in margin_gates(spec, {
        "max_margin_percent": 200, "max_force_spread_percent": 100, "max_birge_ratio": 3})}
    assert not gates["margin yaw linear"]["passed"] and gates["margin yaw quadratic"]["passed"]
    assert not gates["force spread yaw"]["passed"] and not gates["disagreement yaw"]["passed"]


def test_samples_pitching_through_90_degrees_are_dropped_with_a_warning(tmp_path, spec_file):
    out = tmp_path / "u.yaml"
    res = CliRunner().invoke(cli, ["uncertainty", str(spec_file), "--samples", "8", "--dt",
                                   "0.02", "--duration", "5", "--step", "pitch=40",
                                   "--no-corners", "-o", str(out), "-q"])
    assert res.exit_code == 0, res.output + res.stderr
    assert "8 of 8 samples and the nominal vehicle pitched through ±90°" in res.stderr
    doc = yaml.safe_load(out.read_text())
    assert doc["design"]["pitched_over_samples"] == 8 and doc["design"]["failed_samples"] == 8
    assert any("pitched through" in a for a in doc["assumptions"])
