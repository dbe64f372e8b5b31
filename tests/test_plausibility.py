"""Values that parse but cannot be meant: densities outside water, negative fitted added
mass, NaN cells in tables a result depends on, pool speeds no vehicle reaches, and a
tracker glitch in a free-decay record."""
from __future__ import annotations

import warnings
from pathlib import Path

import numpy as np
import pytest
import yaml
from click.testing import CliRunner

from auvmodel.cli.main import cli
from auvmodel.parsers import registry
from auvmodel.parsers.errors import AssumptionWarning, FitError, ParseError
from auvmodel.parsers.plausibility import (PlausibilityError, allowing, check_density,
                                           check_not_negative)

from conftest import CISCREA, FIXTURES

TABLE = CISCREA / "tables" / "table7_starccm.csv"
DECAY = FIXTURES / "decay"
MCC = FIXTURES / "mcc" / "ciscrea_ma2_block.txt"


def run(*args):
    return CliRunner().invoke(cli, [str(a) for a in args])


# --- density -----------------------------------------------------------------------------

def test_density_rule_names_the_value_and_the_likely_unit():
    with pytest.raises(PlausibilityError, match=r"did you mean 1025 kg/m\^3\?") as e:
        check_density(1.025, "--rho")
    assert "g/cm^3" in e.value.hint and "--allow-density" in e.value.hint
    with pytest.raises(PlausibilityError, match=r"did you mean 1025 kg/m\^3\? .*g/m\^3"):
        check_density(1.025e6, "rho")
    with pytest.raises(PlausibilityError, match="is not a density"):
        check_density(-1.0, "rho")
    with pytest.raises(PlausibilityError, match="fresh water"):
        check_density(870.0, "rho")          # oil: no unit slip, the general hint
    assert check_density(998.2, "rho") == pytest.approx(998.2)
    assert check_density(None, "rho") is None


def test_allowing_accepts_another_fluid_with_a_warning():
    with allowing(density=True), pytest.warns(AssumptionWarning, match="outside water"):
        assert check_density(870.0, "--rho") == pytest.approx(870.0)
    with pytest.raises(PlausibilityError):    # only inside the block
        check_density(870.0, "--rho")


def test_fit_damping_refuses_rho_in_g_per_cm3_and_writes_nothing(tmp_path):
    out = tmp_path / "s.yaml"
    res = run("fit-damping", TABLE, "--rho", "1.025", "-o", out, "-q")
    assert res.exit_code == 1
    assert "--rho = 1.025 kg/m^3 is outside the density of water" in res.stderr
    assert "did you mean 1025 kg/m^3?" in res.stderr
    assert not out.exists()


def test_fit_damping_accepts_it_with_allow_density(tmp_path):
    out = tmp_path / "s.yaml"
    res = run("fit-damping", TABLE, "--rho", "1.025", "--allow-density", "-o", out, "-q")
    assert res.exit_code == 0, res.stderr
    assert "used as given (--allow-density)" in res.stderr
    spec = yaml.safe_load(out.read_text())
    assert spec["fluid"]["rho"] == pytest.approx(1.025)


def test_every_density_option_follows_the_rule():
    for args in (["rigid-body", "--mass", "10", "--cg", "0", "0", "0", "--inertia", "1", "1", "1",
                  "--rho", "1.0"],
                 ["added-mass", "--primitives", FIXTURES / "primitives" / "SHAPES.yaml",
                  "--rho", "1.0"],
                 ["experiment", "decay", "--setup", DECAY / "setup_surge.yaml",
                  "--rho-full", "1.03"]):
        res = run(*args)
        assert res.exit_code == 1, (args, res.output)
        assert "outside the density of water" in res.stderr, args


def test_shapes_file_density_is_refused_at_its_line(tmp_path):
    shapes = tmp_path / "SHAPES.yaml"
    text = (FIXTURES / "primitives" / "SHAPES.yaml").read_text()
    shapes.write_text(text.replace("rho: 1025.0", "rho: 1.025"))
    line = next(i for i, t in enumerate(shapes.read_text().splitlines(), 1)
                if t.startswith("rho:"))
    res = run("added-mass", "--primitives", shapes)
    assert res.exit_code == 1
    assert f"{shapes}:{line}: rho = 1.025 kg/m^3 is outside" in res.stderr
    assert run("added-mass", "--primitives", shapes, "--allow-density").exit_code == 0


def test_decay_setup_density_is_refused_at_its_line(tmp_path):
    setup = tmp_path / "setup.yaml"
    setup.write_text((DECAY / "setup_surge.yaml").read_text().replace("rho: 998.2",
                                                                       "rho: 0.9982"))
    with pytest.raises(PlausibilityError, match=r"did you mean 998.2 kg/m\^3") as e:
        registry.read(setup, families=("decay-setup",))
    assert (e.value.path, e.value.line) == (str(setup), 4)


def test_manifest_density_refused_at_its_line_unless_allowed(tmp_path):
    from auvmodel.pipeline.build.manifest import read_manifest
    text = "auvmodel_manifest: 1\nname: light\nfluid: {rho: 1.02}\n"
    path = tmp_path / "m.yaml"
    path.write_text(text)
    with pytest.raises(PlausibilityError, match="fluid.rho = 1.02 kg/m") as e:
        read_manifest(str(path))
    assert e.value.line == 3 and "allow_density: true" in e.value.hint
    path.write_text(text.replace("{rho: 1.02}", "{rho: 1.02, allow_density: true}"))
    with pytest.warns(AssumptionWarning, match="outside water"):
        assert read_manifest(str(path)).data["fluid"]["allow_density"] is True


def _spec_with_rho(tmp_path, rho_text: str):
    spec = tmp_path / "s.yaml"
    assert run("rigid-body", "--mass", 20, "--cg", 0, 0, 0, "--inertia", 0.3, 0.4, 0.45,
               "--rho", 1025, "-o", spec).exit_code == 0
    assert run("added-mass", MCC, "--axes", "fossen", "-o", spec).exit_code == 0
    assert run("fit-damping", TABLE, "-o", spec, "-q").exit_code == 0
    text = spec.read_text()
    assert "rho: 1025.0" in text
    spec.write_text(text.replace("rho: 1025.0", f"rho: {rho_text}", 1))
    line = next(i for i, t in enumerate(spec.read_text().splitlines(), 1) if "rho:" in t)
    return spec, line


@pytest.mark.parametrize("command", [["linearize"], ["export", "--kind", "json"], ["merge"],
                                     ["simulate", "--duration", "1", "--thrust", "surge=1"],
                                     ["compensate", "--dof", "surge", "--range", "0", "1",
                                      "--model-coeffs", "5", "25", "--target-linear", "5"]])
def test_a_spec_density_in_g_per_cm3_is_refused_by_every_command_reading_it(tmp_path, command):
    spec, line = _spec_with_rho(tmp_path, "1.025")
    out = tmp_path / "out.yaml"
    res = run(command[0], spec, *command[1:], "-o", out)
    assert res.exit_code == 1, res.output
    assert f"{spec}:{line}: the spec's fluid.rho = 1.025 kg/m^3 is outside" in res.stderr
    assert "did you mean 1025 kg/m^3?" in res.stderr and not out.exists()
    res = run(command[0], spec, *command[1:], "-o", out, "--allow-density")
    assert res.exit_code == 0, res.output
    assert "used as given" in res.stderr and out.exists()


def test_a_spec_written_under_allow_density_says_so_and_reads_back_without_it(tmp_path):
    spec = tmp_path / "s.yaml"
    assert run("rigid-body", "--mass", 20, "--cg", 0, 0, 0, "--inertia", 0.3, 0.4, 0.45,
               "--rho", 1.2, "--allow-density", "-o", spec).exit_code == 0
    assert run("added-mass", MCC, "--axes", "fossen", "-o", spec).exit_code == 0
    assert yaml.safe_load(spec.read_text())["fluid"]["allow_density"] is True
    res = run("linearize", spec, "-o", tmp_path / "lin.yaml")
    assert res.exit_code == 0, res.output
    assert "used as given (the spec's fluid.allow_density)" in res.stderr
    # water needs no mark; a mark that is not a boolean is refused at its line
    water = tmp_path / "w.yaml"
    assert run("fit-damping", TABLE, "--rho", "1025", "-o", water, "-q").exit_code == 0
    assert "allow_density" not in water.read_text()
    spec.write_text(spec.read_text().replace("allow_density: true", "allow_density: 'yes'"))
    res = run("linearize", spec, "-o", tmp_path / "lin2.yaml")
    assert res.exit_code == 1 and "fluid.allow_density must be true or false" in res.stderr


# --- NaN cells ----------------------------------------------------------------------------

def test_nan_cell_in_a_bollard_table_is_refused_at_its_line(tmp_path):
    table = tmp_path / "thrust.csv"
    table.write_text("command,surge+ (N),surge- (N)\n30,0.20,0.14\n40,NaN,0.45\n"
                     "50,1.30,0.89\n")
    with pytest.raises(ParseError, match="'NaN' is not a measured thrust") as e:
        registry.read(table, families=("thrust-table",))
    assert (e.value.path, e.value.line) == (str(table), 3)


def test_empty_cell_in_a_bollard_table_still_means_not_measured(tmp_path):
    table = tmp_path / "thrust.csv"
    table.write_text("command,surge+ (N),surge- (N)\n30,0.20,0.14\n40,,0.45\n50,1.30,0.89\n")
    t = registry.read(table, families=("thrust-table",))
    assert list(t.curve("surge", +1).commands) == [30.0, 50.0]


def test_nan_in_a_thrust_schedule_is_refused_at_its_line(tmp_path):
    sched = tmp_path / "schedule.csv"
    sched.write_text("t,X,Y,Z,K,M,N\n0,10,0,0,0,0,0\n1,nan,0,0,0,0,0\n")
    with pytest.raises(ParseError, match="x is 'nan', not a finite number") as e:
        registry.read(sched, families=("thrust-schedule",))
    assert e.value.line == 3


def test_nan_cell_in_a_sweep_table_is_refused_at_its_line(tmp_path):
    sweep = tmp_path / "sweep.csv"
    sweep.write_text("speed (m/s),surge (N)\n0.1,0.27\n0.2,nan\n0.3,2.39\n")
    res = run("fit-damping", sweep, "-q")
    assert res.exit_code == 1
    assert f"{sweep}:3" in res.stderr and "non-finite" in res.stderr


# --- pool speeds --------------------------------------------------------------------------

def test_pool_distances_in_cm_declared_as_m_are_refused(tmp_path):
    log = tmp_path / "runs.csv"
    log.write_text((FIXTURES / "pool" / "timing_runs.csv").read_text().replace(",2.50,", ",250,"))
    res = run("experiment", "pool", log, "--thrust-table", FIXTURES / "pool" / "thrust_ciscrea.csv")
    assert res.exit_code == 1
    assert f"{log}:3: run 's1': distance 250 m in" in res.stderr
    assert "faster than any vehicle in a pool (10 m/s)" in res.stderr
    assert "distance (cm)" in res.stderr


def test_pool_distances_with_their_unit_pass_the_speed_check(tmp_path):
    from auvmodel.pipeline.experiments.pool import pool_runs
    log = tmp_path / "runs.csv"
    text = (FIXTURES / "pool" / "timing_runs.csv").read_text()
    log.write_text(text.replace(",2.50,", ",250,").replace(",distance,", ",distance (cm),"))
    runs = pool_runs(registry.read(log, families=("timing-log",)),
                     registry.read(FIXTURES / "pool" / "thrust_ciscrea.csv",
                                   families=("thrust-table",)))
    assert all(0.1 < r.speed < 2.0 for r in runs if r.dof == "surge")


# --- negative fits ------------------------------------------------------------------------

def test_check_not_negative_names_the_value_and_the_option():
    with pytest.raises(PlausibilityError, match=r"src surge added mass = -1.65 is negative") as e:
        check_not_negative(-1.65, "src surge added mass")
    assert "--allow-negative" in e.value.hint
    assert check_not_negative(0.37, "x") == pytest.approx(0.37)
    with allowing(negative=True), pytest.warns(AssumptionWarning):
        assert check_not_negative(-1.0, "x") == pytest.approx(-1.0)


def _heavy_setup(tmp_path: Path) -> Path:
    """The surge rig with a model inertia far above the real one: the observed period
    then needs a negative added mass."""
    setup = tmp_path / "setup.yaml"
    setup.write_text((DECAY / "setup_surge.yaml").read_text()
                     .replace("inertia: 0.0012 ", "inertia: 0.1 ")
                     .replace("file: surge_tracker.txt", f"file: {DECAY / 'surge_tracker.txt'}"))
    return setup


@pytest.mark.slow
def test_negative_decay_added_mass_is_refused(tmp_path):
    out = tmp_path / "s.yaml"
    res = run("experiment", "decay", "--setup", _heavy_setup(tmp_path), "-o", out)
    assert res.exit_code == 1
    assert "surge added mass of the free decay [kg] = -0.73" in res.stderr
    assert "less than the dry inertia" in res.stderr and "--allow-negative" in res.stderr
    assert not out.exists()


def test_negative_decay_added_mass_kept_with_allow_negative(tmp_path):
    out = tmp_path / "s.yaml"
    res = run("experiment", "decay", "--setup", _heavy_setup(tmp_path), "--allow-negative",
              "-o", out)
    assert res.exit_code == 0, res.stderr
    block = yaml.safe_load(out.read_text())["added_mass"]["experiments"]["decay"]
    assert block["added_mass"]["value"] == pytest.approx(-0.731, abs=0.01)
    assert any("kept (--allow-negative)" in a for a in block["assumptions"])


def test_negative_added_mass_diagonal_of_a_file_source_is_refused(tmp_path):
    src = (FIXTURES / "wamit" / "ciscrea_ma1.1").read_text().splitlines()
    flipped = [line.replace("  9.35414634146341E-02", " -9.35414634146341E-02") for line in src]
    bad = tmp_path / "neg.1"
    bad.write_text("\n".join(flipped) + "\n")
    args = ["added-mass", bad, "--rho", "1025", "--length", "0.5"]
    res = run(*args)
    assert res.exit_code == 1
    assert "neg A11 (surge) = -" in res.stderr and "--allow-negative" in res.stderr
    assert run(*args, "--allow-negative").exit_code == 0


# --- free decay with one bad tracker sample ----------------------------------------------

def _track_with_glitch(tmp_path: Path, frame: int = 60) -> Path:
    """The surge track with one sample replaced by the mirror point above the pivot (the
    tracker jumped to a reflection): file line frame + 3."""
    lines = (DECAY / "surge_tracker.txt").read_text().splitlines()
    t = lines[frame + 2].split("\t")[0]
    lines[frame + 2] = f"{t}\t0.09933\t0.49003"
    path = tmp_path / "glitch.txt"
    path.write_text("\n".join(lines) + "\n")
    return path


def _analyse(track_path: Path):
    from auvmodel.pipeline.experiments.decay import analyse_decay
    setup = registry.read(DECAY / "setup_surge.yaml", families=("decay-setup",))
    track = registry.read(track_path, families=("track",)).track(setup.track_name)
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        result = analyse_decay(setup, track)
    return result, [str(w.message) for w in caught]


def test_one_bad_tracker_sample_is_dropped_and_reported(tmp_path):
    clean, _ = _analyse(DECAY / "surge_tracker.txt")
    path = _track_with_glitch(tmp_path)
    run_, messages = _analyse(path)
    # without the rejection this record gave m_a = -1.65 kg and T = 0.10 s
    assert run_.added_mass.value == pytest.approx(clean.added_mass.value, rel=0.01)
    assert run_.added_mass.value == pytest.approx(0.373, rel=0.03)
    assert run_.period == pytest.approx(1.5, rel=0.01)
    assert [r["frame"] for r in run_.angle.rejected] == [60.0]
    assert run_.angle.rejected[0]["at"].endswith("glitch.txt:63")
    assert any("line 63 (frame 60) dropped as an outlier" in m for m in messages)
    assert run_.summary()["rejected_samples"][0]["frame"] == pytest.approx(60.0)
    assert clean.angle.rejected == ()


def test_a_track_with_many_glitches_is_refused(tmp_path):
    lines = (DECAY / "surge_tracker.txt").read_text().splitlines()
    for frame in (10, 25, 40, 55, 70):
        t = lines[frame + 2].split("\t")[0]
        lines[frame + 2] = f"{t}\t0.3\t0.3"
    path = tmp_path / "many.txt"
    path.write_text("\n".join(lines) + "\n")
    with pytest.raises(FitError, match="samples that jump away from their neighbours"):
        _analyse(path)


def test_outlier_rule_leaves_a_clean_coarse_swing_alone():
    from auvmodel.pipeline.experiments.decay import reject_outliers
    t = np.arange(0, 6.0, 1 / 10)                     # 15 samples per 1.5 s period
    theta = 0.2 * np.exp(-0.2 * t) * np.cos(2 * np.pi * t / 1.5)
    theta += np.random.default_rng(3).normal(0, 2e-4, len(t))
    keep, removed, _ = reject_outliers(t, theta)
    assert removed == [] and keep.all()
