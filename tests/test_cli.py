"""The command line: help, version, exit codes, the output rule, nothing lost on failure."""
from __future__ import annotations

import hashlib
import os
import subprocess
import sys

import pytest
import yaml
from click.testing import CliRunner

from auvmodel.cli.main import COMMANDS, cli

from conftest import BAD, CISCREA

PUBLISHED = [str(CISCREA / "published" / "experiment_table9.yaml"),
             str(CISCREA / "published" / "cfx_table8.yaml")]


def run(*args):
    return CliRunner().invoke(cli, [str(a) for a in args], catch_exceptions=False)


def sha(path):
    return hashlib.sha256(open(path, "rb").read()).hexdigest()


def test_version_and_help_on_every_command():
    assert "auvmodel, version" in run("--version").output
    top = run("--help")
    assert top.exit_code == 0 and all(name in top.output for name in COMMANDS)
    for name in COMMANDS:
        res = run(name, "--help")
        assert res.exit_code == 0 and "Usage: auvmodel " + name in res.output.replace("cli ", "auvmodel ")


def test_top_level_help_imports_no_heavy_module():
    code = ("import sys; sys.argv = ['auvmodel', '--help']\n"
            "from auvmodel.cli.main import main\n"
            "try:\n    main()\nexcept SystemExit:\n    pass\n"
            "heavy = [m for m in ('numpy', 'scipy', 'pandas', 'yaml') if m in sys.modules]\n"
            "print('HEAVY', heavy)")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert "HEAVY []" in out.stdout


@pytest.mark.parametrize("columns, width", [("60", 58), ("200", 78), ("20", 50)])
def test_help_follows_the_terminal_width_as_click_would(columns, width):
    # the width is found without shutil (cli.main.help_width): COLUMNS, at most 80, less 2,
    # at least 50 — click's own rule
    env = {**os.environ, "COLUMNS": columns}
    out = subprocess.run([sys.executable, "-m", "auvmodel.cli", "fit-damping", "--help"],
                         capture_output=True, text=True, env=env, check=True).stdout
    widest = max(len(line) for line in out.splitlines())
    assert width - 8 <= widest <= width


def test_python_dash_m():
    out = subprocess.run([sys.executable, "-m", "auvmodel.cli", "--version"],
                         capture_output=True, text=True)
    assert out.returncode == 0 and "auvmodel, version" in out.stdout


def test_fit_damping_to_stdout_is_a_spec():
    res = CliRunner().invoke(cli, ["fit-damping", *PUBLISHED, "--dof", "surge", "-q", "-o", "-"])
    assert res.exit_code == 0
    spec = yaml.safe_load(res.stdout)
    assert spec["damping"]["surge"]["nominal"]["linear"] == pytest.approx(5.37945)


def test_output_rule_create_then_update_keeps_other_sources(tmp_path):
    out = tmp_path / "spec.yaml"
    before = {p: sha(p) for p in PUBLISHED}
    assert run("fit-damping", *PUBLISHED, "-o", out, "-q").exit_code == 0
    assert {p: sha(p) for p in PUBLISHED} == before               # inputs untouched
    res = run("fit-damping", CISCREA / "starccm" / "surge.yaml", "-o", out, "-q")
    assert res.exit_code == 0
    spec = yaml.safe_load(out.read_text())
    assert set(spec["damping"]["surge"]["sources"]) == {"pool-experiment", "cfx-published",
                                                         "starccm"}
    assert set(spec["damping"]) == {"surge", "sway", "heave", "yaw"}
    # `merge SPEC -o SPEC` updates in place; without -o, SPEC is only read
    text = out.read_text()
    res = CliRunner().invoke(cli, ["merge", str(out), "--weights", "starccm=0", "--dof", "surge",
                                   "-o", "-"])
    assert res.exit_code == 0 and out.read_text() == text
    assert yaml.safe_load(res.stdout)["damping"]["surge"]["weights"] == {"starccm": 0.0}


@pytest.mark.parametrize("bad,line", [
    ("starccm-empty.csv", 1), ("starccm-non-numeric.csv", 57), ("plain-one-speed.csv", None),
    ("plain-unknown-unit.csv", None), ("starccm-truncated.csv", 152),
    ("plain-wrong-sign.csv", None), ("sweep-missing-run.yaml", 15),
    ("fluent-no-units.out", None), ("starccm-header-only.csv", 2)])
def test_bad_input_exits_1_and_writes_nothing(tmp_path, bad, line):
    out = tmp_path / "spec.yaml"
    args = ["fit-damping", str(BAD / bad), "-o", str(out)]
    if bad == "fluent-no-units.out":
        args += ["--dof", "surge"]
    res = CliRunner().invoke(cli, args)
    assert res.exit_code == 1, res.output
    assert res.stderr.startswith("error: ") and str(BAD / bad) in res.stderr
    if line is not None:
        assert f"{bad}:{line}:" in res.stderr
    assert not out.exists() and not list(tmp_path.iterdir())


def test_failure_leaves_an_existing_spec_unchanged(tmp_path):
    out = tmp_path / "spec.yaml"
    run("fit-damping", *PUBLISHED, "-o", out, "-q")
    text = out.read_text()
    res = CliRunner().invoke(cli, ["fit-damping", str(BAD / "starccm-non-numeric.csv"),
                                   "-o", str(out)])
    assert res.exit_code == 1 and out.read_text() == text
    assert sorted(p.name for p in tmp_path.iterdir()) == ["spec.yaml"]


def test_usage_errors_exit_2():
    assert CliRunner().invoke(cli, ["fit-damping"]).exit_code == 2
    assert CliRunner().invoke(cli, ["fit-damping", "x.csv", "--dof", "forward"]).exit_code == 2
    assert CliRunner().invoke(cli, ["nonsense"]).exit_code == 2


def test_units_option_and_recorded_assumption(tmp_path):
    sweep = tmp_path / "fluent.yaml"
    runs = "".join(f"  - {{speed: {v}, file: {BAD / 'fluent-no-units.out'}}}\n" for v in (0.2, 0.3))
    sweep.write_text(f"auvmodel_sweep: 1\nsource: fluent\ndof: surge\nruns:\n{runs}")
    res = CliRunner().invoke(cli, ["fit-damping", str(sweep), "-q"])
    assert res.exit_code == 1 and "has no unit" in res.stderr and "--units" in res.stderr
    res = CliRunner().invoke(cli, ["fit-damping", str(sweep), "--units", "drag=N", "-q", "-o", "-"])
    assert res.exit_code == 0, res.stderr
    spec = yaml.safe_load(res.stdout)
    assert any("'drag' in N (given by the user)" in a
               for a in spec["provenance"]["assumptions"])


def test_fluent_sweep_and_table_units(tmp_path):
    res = CliRunner().invoke(cli, ["fit-damping", str(CISCREA / "tables" / "ftps_kts.csv"), "-q",
                                   "-o", "-"])
    spec = yaml.safe_load(res.stdout)
    assert spec["damping"]["surge"]["nominal"]["quadratic"] == pytest.approx(25.7540, rel=1e-4)


def test_history_command():
    ok = CliRunner().invoke(cli, ["history", str(CISCREA / "starccm" / "surge" / "run_0.1ms.csv"),
                                  "--column", "Drag Monitor"])
    assert ok.exit_code == 0
    mon = yaml.safe_load(ok.stdout)["monitors"]["Drag Monitor: Drag Monitor"]
    assert mon["value"] == pytest.approx(0.273, rel=1e-6) and mon["status"] == "converged"
    bad = CliRunner().invoke(cli, ["history", str(BAD / "starccm-unconverged.csv")])
    assert bad.exit_code == 1 and "starccm-unconverged.csv:302:" in bad.stderr


def test_plot_is_written(tmp_path):
    pytest.importorskip("matplotlib", reason="the plot extra is not installed")
    png = tmp_path / "fit.png"
    res = run("fit-damping", CISCREA / "tables" / "table7_starccm.csv", "--plot", png, "-q")
    assert res.exit_code == 0
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n" and png.stat().st_size > 10_000


def test_formats_lists_every_dialect():
    out = run("formats").output
    for name in ("starccm-csv", "starccm-report", "cfx-mondata", "cfx-post", "fluent-report",
                 "fluent-legacy", "plain-table", "fluent-transcript", "sweep-file"):
        assert name in out


def test_x_kind_option_names_an_unlabelled_first_column(tmp_path):
    table = tmp_path / "runs.csv"
    table.write_text("case (m/s),surge (N)\n0.1,0.273\n0.2,1.06\n0.3,2.39\n")
    ok = CliRunner().invoke(cli, ["fit-damping", str(table), "-q"])
    assert ok.exit_code == 0                       # the unit says it is a speed
    bare = tmp_path / "bare.csv"
    bare.write_text("case,surge (N)\n0.1,0.273\n0.2,1.06\n0.3,2.39\n")
    res = CliRunner().invoke(cli, ["fit-damping", str(bare), "-q"])
    assert res.exit_code == 1 and "--x-kind" in res.stderr
    res = CliRunner().invoke(cli, ["fit-damping", str(bare), "--x-kind", "speed",
                                   "--units", "case=m/s", "-q", "-o", "-"])
    assert res.exit_code == 0, res.stderr
    assert yaml.safe_load(res.stdout)["damping"]["surge"]["nominal"]["quadratic"] > 20


def test_the_cli_dof_names_are_the_parsers_ones():
    from auvmodel.cli.common import DOFS as cli_dofs
    from auvmodel.parsers.records import DOFS
    assert cli_dofs == DOFS
