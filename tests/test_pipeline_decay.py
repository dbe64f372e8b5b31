"""Free-decay analysis (pipeline/experiments/decay.py, decay_fit.py): synthetic ground truth, the
fixtures of fixtures/decay/, seed 002 Tables 8 and 9, bad inputs."""
from __future__ import annotations

import importlib.util

import hashlib
import math
import pickle
import warnings
from pathlib import Path

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from auvmodel.parsers import registry
from auvmodel.parsers.decay_setup import DecayModel, DecayScale, DecaySetup, Rod, Tank
from auvmodel.parsers.errors import AuvModelError, FitError
from auvmodel.parsers.tracks import Track
from auvmodel.pipeline.experiments import decay
from auvmodel.pipeline.experiments import decay_runs
from auvmodel.pipeline.experiments.decay_runs import RunValues, summarize_runs

DECAY = Path(__file__).resolve().parent.parent / "fixtures" / "decay"
G = decay.G_STANDARD
PX_PER_M = 2000.0
PIVOT_PX = (640.0, 100.0)                  # image pixels, y down
TRUE = {"added_mass": 0.30, "damping_linear": 0.05, "damping_quadratic": 0.40}


def pendulum_setup(fps=30.0, tank=None) -> DecaySetup:
    return DecaySetup("rig.yaml", "surge", "pendulum", 998.2, fps,
                      DecayModel(mass=0.9, inertia=0.0012, displaced_volume=5.5e-4,
                                 cg_from_pivot=0.52, cb_from_pivot=0.515),
                      pivot=PIVOT_PX, rod=Rod(0.5, 0.08, 0.00667, 0.25, 0.0),
                      scale=DecayScale(factor=1 / PX_PER_M), y_up=False,
                      tank=tank or Tank(2.0, 1.0, 1.5, {"wall": 0.4, "bottom": 0.5,
                                                        "surface": 0.5}))


def rig_numbers(s: DecaySetup):
    m, r = s.model, s.rod
    inertia = r.inertia + m.inertia + m.mass * m.cg_from_pivot ** 2
    k = (m.mass * G * m.cg_from_pivot - s.rho * G * m.displaced_volume * m.cb_from_pivot
         + r.mass * G * r.cg_from_pivot)
    return inertia, k, m.cb_from_pivot


def synthetic_track(setup, seconds, theta0=0.3, noise_px=0.5, seed=0, truth=TRUE,
                    name="synthetic.csv") -> Track:
    """Integrate the decay equation (solve_ivp, independent of the fit's integrator), sample
    at whole frames t = k/fps, put the marker 0.5 m down the rod in image pixels (y down),
    add tracker noise and round to whole pixels."""
    inertia, k, l = rig_numbers(setup)
    j = inertia + truth["added_mass"] * l ** 2
    b1, b2 = truth["damping_linear"], truth["damping_quadratic"]

    def f(_t, y):
        return [y[1], -(b1 * l * l * y[1] + b2 * l ** 3 * abs(y[1]) * y[1]
                        + k * math.sin(y[0])) / j]
    frames = np.arange(int(round(seconds * setup.frame_rate)) + 1)
    t = frames / setup.frame_rate
    th = solve_ivp(f, (0, t[-1]), [theta0, 0.0], t_eval=t, method="DOP853", rtol=1e-11,
                   atol=1e-13).y[0]
    rng = np.random.default_rng(seed)
    r = 0.5 * PX_PER_M
    x = PIVOT_PX[0] + r * np.sin(th) + noise_px * rng.standard_normal(len(t))
    y = PIVOT_PX[1] + r * np.cos(th) + noise_px * rng.standard_normal(len(t))
    return Track(name, name, "plain-track", frames, np.round(x), np.round(y),
                 frames + 2, "px", False, 1)


def fit(setup, track, **kw):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        return decay.analyse_decay(setup, track, **kw)


def width(e):
    return e.ci95[1] - e.ci95[0]


# --- synthetic ground truth --------------------------------------------------------------------

@pytest.mark.slow
@pytest.mark.parametrize("seed", [0, 1, 2])
def test_synthetic_pendulum_recovered_within_interval(seed):
    setup = pendulum_setup()
    run = fit(setup, synthetic_track(setup, 20.0, seed=seed))
    for name, value in TRUE.items():
        est = getattr(run, name)
        assert est.state == "fitted"
        assert est.ci95[0] <= value <= est.ci95[1], (name, est)
    assert run.added_mass.value == pytest.approx(0.30, rel=2e-4)
    assert run.added_mass.stderr < 4e-5                  # kg, at 0.5 px noise
    assert run.rms == pytest.approx(np.hypot(0.5, 1 / math.sqrt(12)) / 1000, rel=0.15)
    assert run.amplitude == pytest.approx(0.3, abs=2e-3)
    inertia, k, l = rig_numbers(setup)
    wn = math.sqrt(k / (inertia + 0.3 * l * l))
    assert run.zeta_fit == pytest.approx(0.05 * l * l / (2 * wn * (inertia + 0.3 * l * l)),
                                         rel=0.03)                 # b₁ is known to ~1.5 %
    # zero crossings: the period of the finite-amplitude swing, longer than 2π/ω_d
    assert 2 * math.pi / wn < run.period < 2 * math.pi / wn * 1.01


@pytest.mark.slow
def test_pixel_rounding_alone_recovered():
    setup = pendulum_setup()
    run = fit(setup, synthetic_track(setup, 20.0, noise_px=0.0))
    for name, value in TRUE.items():
        est = getattr(run, name)
        assert est.ci95[0] <= value <= est.ci95[1], (name, est)
    assert run.rms == pytest.approx(1 / math.sqrt(12) / 1000 * math.sqrt(1.0), rel=0.25)


@pytest.mark.slow
def test_interval_shrinks_with_more_frames():
    setup = pendulum_setup()
    short = fit(setup, synthetic_track(setup, 20.0))
    longer = fit(setup, synthetic_track(setup, 40.0))          # twice the frames, longer
    fast_setup = pendulum_setup(fps=60.0)
    faster = fit(fast_setup, synthetic_track(fast_setup, 20.0))  # twice the frames, 60 fps
    assert longer.fit.n_points == faster.fit.n_points == 2 * short.fit.n_points - 1
    for name in TRUE:
        assert width(getattr(longer, name)) < 0.8 * width(getattr(short, name)), name
        assert width(getattr(faster, name)) < 0.85 * width(getattr(short, name)), name
    # independent errors: twice the frames at the same span → 1/√2
    assert width(faster.added_mass) / width(short.added_mass) == pytest.approx(
        1 / math.sqrt(2), abs=0.08)


def test_synthetic_torsion_recovered_without_pivot():
    truth = {"added_inertia": 0.002, "b1": 1e-3}
    k, inertia = 0.12, 0.0035
    j = inertia + truth["added_inertia"]
    t = np.arange(301) / 30.0
    th = solve_ivp(lambda _t, y: [y[1], -(truth["b1"] * y[1] + k * y[0]) / j], (0, 10),
                   [0.5, 0], t_eval=t, method="DOP853", rtol=1e-11, atol=1e-13).y[0]
    rest = 0.3                                  # the spring's rest angle in the image
    x = np.round(320 + 200 * np.cos(th + rest))
    y = np.round(240 + 200 * np.sin(th + rest))     # image y down: clockwise positive
    x[12] = y[12] = np.nan
    track = Track("yaw", "yaw.csv", "plain-track", np.arange(301), x, y, np.arange(301) + 2,
                  "px", False, 1)
    setup = DecaySetup("yaw.yaml", "yaw", "torsion", 1025.0, 30.0,
                       DecayModel(mass=0.6, inertia=inertia), spring_constant=k,
                       scale=DecayScale(factor=0.001), y_up=False)
    run = fit(setup, track, damping="linear")
    assert run.fit.n_points == 300                       # the NaN frame dropped
    assert run.angle.pivot == pytest.approx((320, 240), abs=1.5)   # from a 1 rad arc
    assert run.offset == pytest.approx(rest, abs=2e-3)
    assert run.added_mass.unit == "kg m^2"
    assert run.added_mass.ci95[0] <= 0.002 <= run.added_mass.ci95[1]
    assert run.damping_linear.ci95[0] <= 1e-3 <= run.damping_linear.ci95[1]
    assert run.damping_quadratic.state == "excluded"
    assert run.coupling["assumption"] == "pure rotation about the spring axis"


# --- fixtures/decay (closed-form damped pendulum, README values) --------------------------------

@pytest.mark.filterwarnings("ignore::auvmodel.parsers.errors.AssumptionWarning")
def test_surge_fixture_end_to_end():
    setup = registry.read(DECAY / "setup_surge.yaml")
    with pytest.warns(decay.DecayWarning) as record:
        run = decay.analyse_decay(setup)
    messages = " | ".join(str(w.message) for w in record)
    assert "wall clearance 0.08 m" in messages                 # tank: 0.08 m < 2·D
    assert "negative added mass" not in messages
    # README: T_d = 1.5 s, ζ = 0.04, θ0 = 0.2 rad, 91 frames
    assert run.fit.n_points == 91
    assert run.period == pytest.approx(1.5, abs=2e-3)
    assert run.zeta == pytest.approx(0.04, abs=1e-3)
    assert run.zeta_fit == pytest.approx(0.04, abs=1e-3)
    assert run.amplitude == pytest.approx(0.2, abs=2e-4)
    assert abs(run.offset) < 1e-4
    # by hand (fixture README): K = g(1.6·0.30 − 998.2·5.5e-4·0.30 + 0.05·0.25), I = 0.00417
    # + 0.0012 + 1.6·0.30²; J = K/ω_n², ω_n = 4.19215 rad/s → m_a = (J − I)/0.30² ≈ 0.373 kg
    k = G * (1.6 * 0.30 - 998.2 * 5.5e-4 * 0.30 + 0.05 * 0.25)
    inertia = 0.00417 + 0.0012 + 1.6 * 0.30 ** 2
    assert (run.rig_terms.restoring, run.rig_terms.inertia) == pytest.approx((k, inertia))
    j = k / 4.19215 ** 2
    assert inertia + run.added_mass.value * 0.30 ** 2 == pytest.approx(j, rel=0.01)
    assert run.added_mass.value == pytest.approx(0.373, rel=0.03)
    assert run.damping_linear.value == pytest.approx(0.682, rel=0.03)
    assert run.damping_quadratic.ci95[0] < 0 < run.damping_quadratic.ci95[1]   # linear decay
    block = decay_runs.analyse_runs([run], ratio=2.0).as_block()
    for key in ("kind", "dof", "added_mass", "damping_linear", "damping_quadratic", "rms",
                "period", "zeta", "coupling", "runs", "per_amplitude", "scaled", "inputs"):
        assert key in block, key
    assert (block["kind"], block["dof"], block["added_mass"]["unit"]) == ("free-decay",
                                                                          "surge", "kg")
    assert block["damping_linear"]["scale"] == "model"
    assert "A15" in block["coupling"]["identified"]
    assert block["scaled"]["value"] == pytest.approx(8 * run.added_mass.value)
    digest = hashlib.sha256((DECAY / "surge_tracker.txt").read_bytes()).hexdigest()
    assert [i["read_as"] for i in block["inputs"]] == ["decay-setup", "tracker-text"]
    assert block["inputs"][1]["sha256"] == digest
    yaml = pytest.importorskip("yaml")
    assert yaml.safe_load(yaml.safe_dump(block)) == block         # plain builtin types


def test_yaw_fixture_end_to_end():
    setup = registry.read(DECAY / "setup_yaw.yaml")
    with pytest.warns(Warning):
        run = decay.analyse_decay(setup)
    assert run.fit.n_points == 29                             # frame 12 is NaN
    assert run.angle.pivot == pytest.approx((320, 240), abs=0.05)   # no pivot: circle fit
    wd, sigma = 2 * math.pi / 0.8, 0.3                        # README: ψ = 0.5e^(−0.3t)cos(ωt)
    wn = math.hypot(wd, sigma)
    j = 0.31 / wn ** 2
    assert run.added_mass.value == pytest.approx(j - 0.0035, rel=1e-3)
    assert run.added_mass.value == pytest.approx(0.00152, rel=0.01)
    assert run.zeta_fit == pytest.approx(sigma / wn, rel=1e-3)
    assert run.amplitude == pytest.approx(0.5, abs=1e-3)


# --- seed 002 -------------------------------------------------------------------------------

def test_seed002_table9():
    rows = {r.dof: r for r in decay_runs.seed002_table9()}
    assert rows["surge"].full_scale == pytest.approx(21.48, abs=0.005)      # printed 21.480
    assert {d: r.percent for d, r in rows.items()} == pytest.approx({
        "surge": 2, "sway": 6, "heave": 19, "yaw": 30}, abs=0.5)
    assert rows["yaw"].exponent == 5 and rows["yaw"].full_scale == pytest.approx(3.292, 1e-3)
    assert "677" in rows["yaw"].note and "R³" in rows["yaw"].note
    paper = {r.dof: r for r in decay_runs.seed002_table9(yaw_exponent=3)}
    assert paper["yaw"].percent == pytest.approx(677, abs=0.5)
    assert paper["yaw"].full_scale == pytest.approx(0.2963, abs=1e-4)      # printed 0.2960
    assert all(r.percent == pytest.approx(r.paper_percent, abs=0.5) for r in paper.values())
    # the printed R = 3.33 does not give the printed 677 %: the numbers use 10/3
    printed = {r.dof: r for r in decay_runs.seed002_table9(yaw_exponent=3, ratio=3.33)}
    assert printed["yaw"].percent == pytest.approx(680, abs=0.5)


TABLE_8 = {  # seed 002 Tables 8a, 8c: (max speed, added mass, RMS error) per run
    "surge": [(0.55, 0.5581, 0.0568), (0.55, 0.6054, 0.0500), (0.55, 0.5765, 0.0552),
              (0.50, 0.5134, 0.0572), (0.50, 0.5011, 0.0685), (0.50, 0.5125, 0.0717),
              (0.35, 0.3541, 0.0632), (0.35, 0.4078, 0.0541), (0.35, 0.4109, 0.0797)],
    "heave": [(0.55, 5.4789, 0.0240), (0.55, 4.9989, 0.0331), (0.55, 5.0811, 0.0423),
              (0.50, 4.9976, 0.0341), (0.50, 4.8126, 0.0556), (0.50, 4.7894, 0.0421),
              (0.35, 3.0760, 0.0239), (0.35, 3.1407, 0.0219), (0.35, 2.9909, 0.0277)]}


@pytest.mark.parametrize("dof, selected, all_mean", [("surge", 0.5800, 0.4933),
                                                     ("heave", 3.0692, 4.3740)])
def test_seed002_table8_selection_rule(dof, selected, all_mean):
    runs = [RunValues(a, rms, u) for u, a, rms in TABLE_8[dof]]
    plain = summarize_runs(runs)
    assert plain["nominal"]["mean"] == pytest.approx(all_mean, abs=1e-4)
    assert [g["n"] for g in plain["per_amplitude"]] == [3, 3, 3]
    assert plain["trend"]["slope"] > 0                       # added mass grows with speed
    with pytest.warns(decay.DecayWarning, match="hides the amplitude dependence"):
        paper = summarize_runs(runs, select="lowest-error")
    assert paper["nominal"]["mean"] == pytest.approx(selected, abs=1e-4)   # the paper's Avg
    if dof == "heave":                                        # 3.07 at 0.35 m/s, 5.19 at 0.55
        groups = sorted((g["group_value"], g["mean"]) for g in plain["per_amplitude"])
        assert [v for v, _ in groups] == pytest.approx([0.35, 0.50, 0.55], abs=5e-3)
        assert (groups[0][1], groups[-1][1]) == pytest.approx((3.0692, 5.1863), abs=1e-4)
        assert paper["nominal"]["differs_from_all_runs_percent"] == pytest.approx(-29.8,
                                                                                  abs=0.1)


@pytest.mark.slow
def test_several_runs_groups_trend_and_scale_up():
    setup = pendulum_setup()
    runs = [fit(setup, synthetic_track(setup, 12.0, theta0=a, seed=s))
            for a in (0.1, 0.2, 0.3) for s in (0, 1)]
    a = decay_runs.analyse_runs(runs, ratio=10 / 3, rho_full=1025.0, panel_value=12.0)
    block = a.as_block()
    assert len(block["per_amplitude"]) == 3 and all(g["n"] == 2 for g in
                                                    block["per_amplitude"])
    kcs = [g["kc"] for g in block["per_amplitude"]]
    assert kcs == sorted(kcs) and kcs[2] / kcs[0] == pytest.approx(3, rel=0.05)
    assert block["trend"]["against"] == "KC"
    assert abs(block["trend"]["slope"]) < 3 * block["trend"]["slope_stderr"] + 1e-4
    assert block["added_mass"]["value"] == pytest.approx(0.30, rel=1e-3)
    assert block["all_runs"]["spread_percent"] < 0.5
    full = 0.30 * (10 / 3) ** 3 * 1025.0 / 998.2
    assert block["scaled"]["value"] == pytest.approx(full, rel=1e-3)
    assert block["scaled"]["density_ratio"] == pytest.approx(1025.0 / 998.2)
    got = block["scaled"]["value"]
    assert block["scaled"]["panel"]["percent_difference"] == pytest.approx(
        100 * abs(12.0 - got) / got)
    assert len(block["runs"]) == 6 and len(block["inputs"]) == 12


@pytest.mark.slow
def test_coupling_subtracted_and_tank_warning():
    setup = pendulum_setup(tank=Tank(0.3, 0.2, 0.3, {"wall": 0.05, "surface": 0.08}))
    track = synthetic_track(setup, 12.0)
    with pytest.warns(decay.DecayWarning, match="wall clearance 0.05 m"):
        neglected = decay.analyse_decay(setup, track)
    values = {"A15": 0.01, "A55": 0.004}
    sub = fit(setup, track, coupling="subtracted", coupling_values=values)
    l = 0.515
    assert neglected.added_mass.value - sub.added_mass.value == pytest.approx(
        (2 * 0.01 * l + 0.004) / l ** 2)
    assert sub.coupling["subtracted"]["A55"] == 0.004
    with pytest.raises(FitError, match="needs A15 and A55"):
        fit(setup, track, coupling="subtracted")


def test_scale_added_mass_exponents():
    assert decay_runs.scale_added_mass(2.6425, "surge", 2.0) == pytest.approx(21.14)   # R³
    assert decay_runs.scale_added_mass(0.1131, "roll", 2.0) == pytest.approx(3.6192)   # R⁵
    assert decay_runs.scale_added_mass(1.0, "heave", 2.0, 998.0, 1025.0) == pytest.approx(
        8 * 1025 / 998)


# --- bad input ------------------------------------------------------------------------------

def _track(x, y, path="bad_track.csv"):
    n = len(x)
    return Track("marker", path, "plain-track", np.arange(n), x, y, np.arange(n) + 3, "px",
                 False, 2)


@pytest.mark.parametrize("x, words", [
    (np.array([700.0, 710.0, 690.0, 650.0, 600.0]), "only 5 finite points"),
    (np.full(40, np.nan), "no finite point"),
])
def test_too_few_points_or_only_nan(x, words):
    with pytest.raises(FitError, match=words) as err:
        decay.analyse_decay(pendulum_setup(), _track(x, np.full(len(x), 1100.0)))
    assert (err.value.path, err.value.line) == ("bad_track.csv", 2)
    assert isinstance(err.value, AuvModelError)
    assert "bad_track.csv:2:" in str(err.value)
    assert pickle.loads(pickle.dumps(err.value)).line == 2


def test_overdamped_creep_does_not_oscillate():
    t = np.arange(90) / 30.0
    th = 0.3 * np.exp(-t / 0.8)                                # creeps back, never crosses
    x = np.round(PIVOT_PX[0] + 1000 * np.sin(th))
    y = np.round(PIVOT_PX[1] + 1000 * np.cos(th))
    with pytest.raises(FitError, match="does not oscillate") as err:
        fit(pendulum_setup(), _track(x, y, "creep.csv"))
    assert (err.value.path, err.value.line) == ("creep.csv", 2)


@pytest.mark.filterwarnings("ignore::Warning")
def test_experiment_decay_command_writes_beside_the_matrix(tmp_path):
    import yaml as _yaml
    from click.testing import CliRunner
    from auvmodel.cli.main import cli
    out = tmp_path / "s.yaml"
    png = tmp_path / "decay.png"
    plot = ["--plot", str(png)] if importlib.util.find_spec("matplotlib") else []
    res = CliRunner().invoke(cli, ["experiment", "decay", "--setup",
                                   str(DECAY / "setup_surge.yaml"), "--ratio", "3",
                                   "-o", str(out), *plot])
    assert res.exit_code == 0, res.stderr
    assert not plot or png.read_bytes()[:4] == b"\x89PNG"
    exp = _yaml.safe_load(out.read_text())["added_mass"]["experiments"]["decay"]
    assert exp["owner"] == "experiment" and exp["kind"] == "free-decay"
    assert exp["added_mass"]["value"] == pytest.approx(0.373, rel=0.03)
    assert exp["scaled"]["value"] == pytest.approx(27 * exp["added_mass"]["value"])
    assert exp["damping_linear"]["scale"] == "model"
    from conftest import BAD
    bad = CliRunner().invoke(cli, ["experiment", "decay", str(BAD / "track-only-nan.csv"),
                                   "--setup", str(DECAY / "setup_yaw.yaml")])
    assert bad.exit_code == 1 and "track-only-nan.csv" in bad.stderr


@pytest.mark.filterwarnings("ignore::Warning")
def test_coupling_subtracted_with_the_specs_panel_matrix(tmp_path):
    import yaml as _yaml
    from click.testing import CliRunner
    from auvmodel.cli.main import cli
    from conftest import FIXTURES
    out = tmp_path / "s.yaml"
    CliRunner().invoke(cli, ["added-mass", str(FIXTURES / "wamit" / "ciscrea_ma1.1"), "--rho",
                             "1025", "--length", "0.5", "-o", str(out)])
    res = CliRunner().invoke(cli, ["experiment", "decay", "--setup",
                                   str(DECAY / "setup_surge.yaml"), "--ratio", "3",
                                   "--coupling", "subtracted", "-o", str(out)])
    assert res.exit_code == 0, res.stderr
    exp = _yaml.safe_load(out.read_text())["added_mass"]["experiments"]["decay"]
    sub = exp["coupling"]["subtracted"]
    # eq. 12's A15 = 0.308 kg m and A55 = 0.791 kg m², brought to model scale (R⁴, R⁵, ρ)
    assert sub["A15"] == pytest.approx(0.308 / 3 ** 4 * 998.2 / 1025)
    assert sub["A55"] == pytest.approx(0.791 / 3 ** 5 * 998.2 / 1025)
    none = CliRunner().invoke(cli, ["experiment", "decay", "--setup",
                                    str(DECAY / "setup_surge.yaml"), "--coupling", "subtracted"])
    assert none.exit_code == 1 and "--ratio" in none.stderr
