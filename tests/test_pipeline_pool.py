"""Pool runs: frame-timed speeds, NNLS, timing uncertainty, the transient correction."""
from __future__ import annotations

import importlib.util

import warnings

import numpy as np
import pytest
import yaml
from click.testing import CliRunner

from auvmodel.cli.main import cli
from auvmodel.parsers import registry
from auvmodel.parsers.errors import FitError
from auvmodel.pipeline.damping.fit import fit_direction
from auvmodel.pipeline.experiments.pool import fit_runs, pool_runs
from auvmodel.pipeline.experiments.pool_transient import correct

from conftest import FIXTURES

HAVE_MPL = importlib.util.find_spec("matplotlib") is not None
M, DL, DQ = 27.5, 5.379, 25.0          # CISCREA-like surge: M + M_A, Table 9 nominal
THRUSTS = (1.0, 2.0, 3.0, 4.0, 6.0, 8.0)


def steady_speed(t):
    return (-DL + np.sqrt(DL * DL + 4 * DQ * t)) / (2 * DQ)


def write_log(tmp_path, fps=15, distance=3.0, runup=None, transient=False, both=False,
              name="log.csv"):
    """Runs whose frame times come from the steady speed (or from rest, with a run-up)."""
    from auvmodel.parsers.timing import TimingRun
    from auvmodel.pipeline.experiments.pool import PoolRun
    from auvmodel.pipeline.experiments.pool_transient import predicted_elapsed
    rows = ["run,dof,direction,thrust,fps,frame_start,frame_end,distance,runup"]
    k = 0
    for direction in ((1, -1) if both else (1,)):
        for t in THRUSTS:
            if transient:
                tr = TimingRun("r", "surge", 1, "x", 1, distance, thrust=t, t_start=0.0,
                               t_end=1.0, runup=runup)
                dt = predicted_elapsed(PoolRun("r", "surge", 1, t, 1.0, 0.0, distance, 1.0,
                                               None, "x:1", tr), M, DL, DQ)
            else:
                dt = distance / steady_speed(t)
            start = 100 + 7 * k
            end = start + int(round(dt * fps))               # whole frames
            rows.append(f"r{k},surge,{direction:+d},{t},{fps},{start},{end},{distance},"
                        f"{'' if runup is None else runup}")
            k += 1
    path = tmp_path / name
    path.write_text("\n".join(rows) + "\n")
    return path


def test_frame_timed_runs_give_the_nnls_fit_of_thrust_on_frame_speeds(tmp_path):
    log = registry.read(write_log(tmp_path))
    runs = pool_runs(log)
    sweep, fit, widened = fit_runs(runs, "surge", "pool", log.path, draws=300)
    u = np.array([3.0 / ((r.source.frame_end - r.source.frame_start) / 15) for r in runs])
    ref = fit_direction(u, np.array(THRUSTS), +1)
    assert fit.directions[0].quadratic.value == pytest.approx(ref.quadratic.value, rel=1e-12)
    assert fit.directions[0].linear.value == pytest.approx(ref.linear.value, rel=1e-12)
    q = widened["positive"]["quadratic"]
    lo, hi = q["ci95"]
    assert lo <= DQ <= hi                                    # truth inside, with timing
    assert q["stderr"] >= q["stderr_fit"] and q["stderr_timing"] > 0


def test_timing_uncertainty_shrinks_with_the_frame_rate(tmp_path):
    widths = []
    for fps in (15, 60):
        log = registry.read(write_log(tmp_path, fps=fps, name=f"log{fps}.csv"))
        _, _, w = fit_runs(pool_runs(log), "surge", "pool", log.path, draws=400)
        widths.append(w["positive"]["quadratic"]["stderr_timing"])
    assert widths[1] < widths[0] / 2.5                       # about 1/4 for 4× the rate


def test_steady_assumption_bias_and_its_correction(tmp_path):
    biases = {}
    for runup in (0.5, 0.25):
        log = registry.read(write_log(tmp_path, fps=1000, runup=runup, transient=True,
                                      name=f"t{runup}.csv"))
        runs = pool_runs(log)
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            _, fit, _ = fit_runs(runs, "surge", "pool", log.path, draws=50)
        d = fit.directions[0]
        biases[runup] = d.quadratic.value / DQ - 1
        speeds = np.array([r.speed for r in runs])
        speed_bias = steady_speed(np.array(THRUSTS)) / speeds - 1
        assert 0.005 < speed_bias.max() < 0.06                # a few percent in speed
        c = correct(runs, M, (d.linear.value, d.quadratic.value))
        assert c["quadratic"] == pytest.approx(DQ, rel=5e-3)
        assert c["linear"] == pytest.approx(DL, rel=3e-2)
    assert 0.05 < biases[0.5] < 0.12 and 0.12 < biases[0.25] < 0.22
    assert biases[0.25] > 1.5 * biases[0.5]


def test_transient_correction_needs_the_start(tmp_path):
    log = registry.read(write_log(tmp_path))
    with pytest.raises(FitError, match="needs where the run started") as err:
        correct(pool_runs(log), M, (DL, DQ))
    assert err.value.line == 2


@pytest.mark.slow
def test_experiment_pool_command(tmp_path):
    log = write_log(tmp_path, both=True, runup=0.5, transient=True, fps=100)
    out = tmp_path / "spec.yaml"
    png = tmp_path / "pool.png"
    plot = ["--plot", str(png)] if HAVE_MPL else []
    res = CliRunner().invoke(cli, ["experiment", "pool", str(log), "--transient",
                                   "--inertia", f"surge={M}", "-o", str(out), "-q", *plot])
    assert res.exit_code == 0, res.stderr
    assert not HAVE_MPL or png.read_bytes()[:4] == b"\x89PNG"
    src = yaml.safe_load(out.read_text())["damping"]["surge"]["sources"]["pool"]
    assert src["owner"] == "experiment" and src["kind"] == "experiment"
    assert set(src["directions"]) == {"positive", "negative"}
    assert src["symmetric"]["quadratic"] == pytest.approx(DQ, rel=1e-2)
    assert "steady_assumption" in src["directions"]["positive"]
    no_start = write_log(tmp_path, name="plain.csv")
    bad = CliRunner().invoke(cli, ["experiment", "pool", str(no_start), "--transient",
                                   "--inertia", f"surge={M}"])
    assert bad.exit_code == 1 and "plain.csv:2:" in bad.stderr
    table = CliRunner().invoke(cli, ["experiment", "pool",
                                     str(FIXTURES / "bad" / "pool-command-outside.csv"),
                                     "--thrust-table", str(FIXTURES / "pool" /
                                                           "thrust_ciscrea.csv")])
    assert table.exit_code == 1 and "pool-command-outside.csv:3:" in table.stderr
