"""``experiment trajectory`` and ``validate`` on a synthetic log of a known model: the true
model predicts it (> 95 %), the model with D_Q halved does not and the gate exits 3; the
identified sources carry their intervals and the log's sha256; each source of the merged
spec is validated alone; overlay plots; a log of thruster commands (``cmd:`` columns, PWM
and thrust) reaches τ through the spec's thruster block."""
from __future__ import annotations

import hashlib

import numpy as np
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
    res = run("experiment", "trajectory", log, "--stop", 60, "-o", out)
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
    assert rep["best_source"] in ("trajectory", "known") and "predicts best" in res.output
    # the report states the sensor clocks' offsets and the restoring terms held
    ident = src["identification"]
    dvl = next(o for o in ident["time_offsets"] if o["channels"] == ["u", "v", "w"])
    assert dvl["offset"] == pytest.approx(0.005, abs=4 * dvl["stderr"])
    assert any(h.startswith("W GM_T") for h in ident["restoring_held"])
    assert "heave.net_weight" in ident["restoring"]
    assert "time offset of u v w" in res_id_report(folder, log)


def res_id_report(folder, log):
    """The text report of a short identification (stderr)."""
    res = run("experiment", "trajectory", log, "--stop", 30, "--segments", "auto", "-o",
              folder / "short.yaml")
    assert res.exit_code == 0, res.output
    assert "segments of" in res.output
    return res.output


def test_overlay_plots_and_segments_in_the_report(case, tmp_path):
    folder, log, true, _ = case
    res = run("validate", true, log, "--plot", tmp_path / "plots", "--segments", "auto",
              "-o", tmp_path / "rep.yaml")
    assert res.exit_code == 0, res.output
    png = tmp_path / "plots" / "run.png"
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    rep = yaml.safe_load((tmp_path / "rep.yaml").read_text())
    assert rep["plots"] == [str(png)] and rep["segments"][0]["segments"]
    assert rep["tau"] == ["as logged"]
    one = tmp_path / "one.png"
    assert run("validate", true, log, "--plot", one, "-o", tmp_path / "r2.yaml").exit_code == 0
    assert one.read_bytes()[:4] == b"\x89PNG"


# eight thrusters (Fossen axes): four horizontal at 45° and four vertical, rank 6
C45 = float(np.sqrt(0.5))
LAYOUT = {"H1": ((0.15, -0.10, 0.0), (C45, C45, 0.0)), "H2": ((0.15, 0.10, 0.0), (C45, -C45, 0.0)),
          "H3": ((-0.15, -0.10, 0.0), (C45, -C45, 0.0)),
          "H4": ((-0.15, 0.10, 0.0), (C45, C45, 0.0)),
          **{f"V{k + 1}": ((x, y, 0.0), (0.0, 0.0, 1.0)) for k, (x, y) in enumerate(
              ((0.12, -0.2), (0.12, 0.2), (-0.12, -0.2), (-0.12, 0.2)))}}
K_THRUST = 40.0          # [N] at full normalised command (f = K c|c|)


def _matrix():
    return np.column_stack([np.r_[d, np.cross(p, d)] for p, d in LAYOUT.values()])


@pytest.fixture(scope="module")
def commanded(case):
    """The known model's run logged as commands: H1..H4 as PWM on servo1..4 [us] through
    f = K c|c| and PWM = 1500 + 400 c; V1..V4 as thrust [N]; no tau columns."""
    folder, _, true, _ = case
    synth = sy.synthesize(duration=60.0, seed=8)
    ch = {k: v for k, v in synth.channels.items() if k not in "XYZKMN"}
    tc = synth.channels["X"][0]
    tau = np.column_stack([synth.channels[k][1] for k in "XYZKMN"])
    f = tau @ np.linalg.pinv(_matrix()).T
    units = {}
    for i, name in enumerate(LAYOUT):
        if name.startswith("H"):
            c = np.sign(f[:, i]) * np.sqrt(np.abs(f[:, i]) / K_THRUST)
            ch[f"cmd:servo{i + 1}"] = (tc, 1500.0 + 400.0 * c)
            units[f"cmd:servo{i + 1}"] = "us"
        else:
            ch[f"cmd:{name}"] = (tc, f[:, i])
            units[f"cmd:{name}"] = "N"
    log = folder / "commands.csv"
    sy.write_csv(sy.SyntheticLog(ch, synth.truth_t, synth.truth_nu), log, units=units)
    sy.write_csv(synth, folder / "same_run_tau.csv")
    spec = yaml.safe_load(true.read_text())
    spec["actuators"] = {"owner": "thrusters", "thrusters": {
        name: {"position": list(p), "direction": list(d), "command_unit": "1",
               "command_limits": [-1.0, 1.0], "thrust_limits": [-K_THRUST, K_THRUST],
               "curve": {"kind": "quadratic", "k_forward": K_THRUST, "k_reverse": K_THRUST}}
        for name, (p, d) in LAYOUT.items()}}
    with_thrusters = folder / "thrusters.yaml"
    with_thrusters.write_text(yaml.safe_dump(spec, sort_keys=False))
    return folder, log, with_thrusters


MAP = [a for k in range(4) for a in ("--command-map", f"servo{k + 1}=H{k + 1}")]


def test_commands_reach_tau_through_the_thruster_block(commanded):
    folder, log, spec = commanded
    assert log.read_text().splitlines()[0].count("(us)") == 4
    res = run("validate", spec, log, *MAP, "--min-fit", 90, "-o", folder / "cmd.yaml")
    assert res.exit_code == 0, res.output
    rep = yaml.safe_load((folder / "cmd.yaml").read_text())
    assert rep["tau"] == ["from the thruster commands through the spec's actuators block"]
    # the same run with its tau logged: the same fits (tau = T f(c) is recovered)
    assert run("validate", spec, folder / "same_run_tau.csv", "-o",
               folder / "tau.yaml").exit_code == 0
    ref = yaml.safe_load((folder / "tau.yaml").read_text())
    for dof, d in rep["runs"][0]["dofs"].items():
        assert d["fit_percent"] == pytest.approx(ref["runs"][0]["dofs"][dof]["fit_percent"],
                                                 abs=0.05), dof
    assert rep["min_fit_percent"] > 90.0
    # a servo channel without a thruster: named, with the option to use
    res = run("validate", spec, log, *MAP[:6])
    assert res.exit_code == 1 and "no command for thruster(s) H4" in res.output
    assert "--command-map" in res.output
    # a spec without thrusters cannot use a log of commands
    res = run("validate", folder / "true.yaml", log)
    assert res.exit_code == 1 and "no actuators block" in res.output


def test_trajectory_identifies_from_commands(commanded):
    folder, log, spec = commanded
    out = folder / "from_cmd.yaml"
    res = run("experiment", "trajectory", log, "--thrusters", spec, *MAP, "-q", "-o", out)
    assert res.exit_code == 0, res.output
    src = yaml.safe_load(out.read_text())["damping"]["surge"]["sources"]["trajectory"]
    lo, hi = src["identification"]["inertia"]["ci95"]
    assert lo <= sy.ROV.mass[0] <= hi
    lo, hi = src["symmetric"]["ci95"]["quadratic"]
    assert lo <= sy.ROV.quadratic[0] <= hi


def test_command_units_and_time_offset_option_are_checked(case, tmp_path):
    from auvmodel.parsers import registry
    from auvmodel.parsers.errors import UnitError
    from auvmodel.pipeline.stages.trajectory import read_series

    bad = tmp_path / "bad.csv"
    bad.write_text("t (s),u (m/s),cmd:thr1 (kg)\n0,0.1,1\n0.1,0.1,1\n")
    with pytest.raises(UnitError, match="not a command unit") as err:
        registry.read(str(bad), "trajectory-log")
    assert err.value.line == 1
    folder, log, true, _ = case
    res = run("validate", true, log, "--time-offset", "soon")
    assert res.exit_code == 2 and "a time in seconds" in res.output
    res = run("validate", true, log, "--time-offset", "auto")       # estimated only when
    assert res.exit_code == 2                                        # identifying
    # a fixed offset moves the motion channels back (tau's clock is the reference): the
    # grid, which starts with the latest channel (the DVL, 5 ms late), starts 5 ms earlier
    plain, moved = (read_series([str(log)], stop=20.0, time_offset=x)[0] for x in (0, 0.005))
    t0, t1 = plain.samples[0][0], moved.samples[0][0]
    assert moved.t0 == pytest.approx(plain.t0 - 0.005, abs=1e-9)
    assert t1[:50] == pytest.approx(t0[:50], abs=1e-9)
