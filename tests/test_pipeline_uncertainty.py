"""Sampling a spec's intervals: the vectorised vehicles equal the single-vehicle model, the
sampled steady speed follows the analytic distribution, Bode bands hold the nominal and the
corners, Sobol indices reproduce the Ishigami values, PID margins match python-control."""
from __future__ import annotations

import warnings

import numpy as np
import pytest

from conftest import decoupled_spec

from auvmodel.parsers.records import DOFS
from auvmodel.pipeline.core import spec as specs
from auvmodel.pipeline.stages import damping_merge
from auvmodel.pipeline.stages.rigid_body import put_rigid_body
from auvmodel.pipeline.vehicle import ensemble as en
from auvmodel.pipeline.vehicle.plant import (corner_models, derivatives, linear_damping,
                                             vehicle_from_spec)
from auvmodel.pipeline.vehicle.uncertain import parameters_from_spec, sample_ensemble
from auvmodel.pipeline.control import sampling, sobol
from auvmodel.pipeline.control.frequency import Pid, loop_margins
from auvmodel.pipeline.control.propagation import Manoeuvre, evaluate, run_rows
from auvmodel.pipeline.control.uncertainty_study import StudyOptions, run_study


def quiet(fn, *a, **k):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        return fn(*a, **k)


def surge_spec(sources):
    """A rigid body with only surge damping from the given (linear, quadratic) sources."""
    spec = specs.new_spec("t", rho=1000.0, g=9.81)
    for name, (lin, quad) in sources.items():
        spec = specs.put_damping_source(spec, "surge", name, {
            "symmetric": {"linear": lin, "quadratic": quad, "half_difference": [0, 0],
                          "speed_range": [0.0, 2.0], "ci95": {"linear": None, "quadratic": None}},
            "rho": None}, "fit-damping")
    quiet(damping_merge.remerge, spec, "surge")
    spec = put_rigid_body(spec, "t", mass=15.5, r_g=(0, 0, 0), moments=(0.28, 0.34, 0.36))
    spec["added_mass"] = {"matrix": np.diag([12.0, 20.3, 67.1, 0.385, 0.791, 0.138]).tolist()}
    return spec


def test_the_ensemble_is_the_single_vehicle_model():
    spec = decoupled_spec()
    spec["rigid_body"]["r_g"] = [0.01, -0.02, 0.03]
    spec["rigid_body"]["r_b"] = [0.0, 0.01, -0.02]
    spec["added_mass"]["matrix"][1][3] = spec["added_mass"]["matrix"][3][1] = 0.3
    v = quiet(vehicle_from_spec, spec)
    rng = np.random.default_rng(1)
    x, tau = rng.normal(size=(12, 4)) * 0.3, rng.normal(size=(6, 4))
    e = en.ensemble_of(v, 4)
    for comp in (False, True):
        d = en.derivatives(e, x, tau, comp)
        for k in range(4):
            de, dn = derivatives(v, x[:6, k], x[6:, k], tau[:, k], compensate=comp)
            assert d[:, k] == pytest.approx(np.r_[de, dn], rel=1e-10, abs=1e-12)


def test_the_nominal_row_is_the_nominal_vehicle():
    v = quiet(vehicle_from_spec, decoupled_spec())
    pset = parameters_from_spec(decoupled_spec(), v)
    assert sample_ensemble(v, pset, pset.nominal[None], hold=False).isclose(en.ensemble_of(v))


@pytest.mark.slow
def test_sampled_steady_speed_follows_the_analytic_distribution():
    # D_L = 0: the steady speed is sqrt(tau/D_Q) with D_Q uniform on [20, 30]
    spec = surge_spec({"a": (0.0, 20.0), "b": (0.0, 30.0)})
    v = quiet(vehicle_from_spec, spec)
    pset = parameters_from_spec(spec, v)
    assert pset.names == ("damping.surge.quadratic",)
    tau = 10.0
    man = Manoeuvre(steps={"surge": tau}, duration=30.0, dt=0.02)
    res = run_study(v, pset, man, StudyOptions(samples=1000, corners=False))
    speed = res.samples["surge.steady"]
    lo, hi = 20.0, 30.0
    mean = np.sqrt(tau) * 2 * (np.sqrt(hi) - np.sqrt(lo)) / (hi - lo)
    assert speed.mean() == pytest.approx(mean, rel=2e-4)
    for p in (5, 95):      # the p-th percentile of sqrt(tau/D) is at D's (100 - p)-th
        q = lo + (1 - p / 100) * (hi - lo)
        assert np.percentile(speed, p) == pytest.approx(np.sqrt(tau / q), rel=1e-3)
    assert res.nominal["surge.steady"][0] == pytest.approx(np.sqrt(tau / 25.0), rel=1e-6)


def _freq(ss, k, w):
    """|ν_k/τ_k| of one state space by a plain solve (independent of the batched code)."""
    return np.array([np.linalg.solve(1j * x * np.eye(12) - ss.a, ss.b[:, k])[6 + k] for x in w])


@pytest.mark.slow
def test_sampled_bode_bands_contain_the_nominal_and_every_corner_plant():
    spec = decoupled_spec()
    v = quiet(vehicle_from_spec, spec)
    pset = parameters_from_spec(spec, v)
    w = np.logspace(-2, 2, 60)
    man = Manoeuvre(bode_dofs=("surge", "yaw"), frequencies=w, series=True)
    res = run_study(v, pset, man, StudyOptions(samples=300))
    nominal, chosen, corners = corner_models(v)
    assert len(res.corner_values) == len(corners) == 2 ** len(chosen) == 64
    for dof in ("surge", "yaw"):
        k = DOFS.index(dof)
        every = np.abs(np.concatenate([res.samples[f"{dof}.bode"], res.nominal[f"{dof}.bode"],
                                       res.corners[f"{dof}.bode"]]))
        lo, hi = every.min(axis=0), every.max(axis=0)
        for _, ss in [(None, nominal)] + corners:
            h = np.abs(_freq(ss, k, w))
            assert np.all(h >= lo * (1 - 1e-9)) and np.all(h <= hi * (1 + 1e-9))
        # the sampled 5-95 % band alone is narrower than the corners' envelope
        p5, p95 = np.percentile(np.abs(res.samples[f"{dof}.bode"]), [5, 95], axis=0)
        assert np.all(p95 - p5 <= hi - lo)


def test_sobol_indices_of_the_ishigami_function():
    a, b = sampling.sobol_pair(3, 2 ** 13, seed=3)
    x = sobol.saltelli_design(a, b) * 2 * np.pi - np.pi
    ind = sobol.sobol_indices(sobol.ishigami(x), 3)
    assert ind.s1 == pytest.approx([0.314, 0.442, 0.0], abs=0.03)
    assert ind.st == pytest.approx([0.558, 0.442, 0.244], abs=0.03)
    assert np.all(ind.st_ci[:, 0] <= ind.st) and np.all(ind.st <= ind.st_ci[:, 1])


@pytest.mark.slow
@pytest.mark.parametrize("tau, dominant", [(0.02, "linear"), (60.0, "quadratic")])
def test_surge_only_which_term_decides_the_steady_speed(tau, dominant):
    spec = surge_spec({"a": (2.0, 15.0), "b": (4.0, 30.0)})
    v = quiet(vehicle_from_spec, spec)
    pset = parameters_from_spec(spec, v)
    man = Manoeuvre(steps={"surge": tau}, duration=120.0, dt=0.1)
    res = run_study(v, pset, man, StudyOptions(samples=64, corners=False,
                                                sensitivity_samples=256, measure_next=2))
    ind = res.sensitivity["surge.steady"]
    other = "quadratic" if dominant == "linear" else "linear"
    i, j = (pset.index(f"damping.surge.{t}") for t in (dominant, other))
    assert ind.st[i] > 0.8 and ind.st[j] < 0.2 and ind.s1[i] > ind.s1[j]
    first = next(r for r in res.measure_next if r["output"] == "surge.steady")
    assert first["parameter"] == f"damping.surge.{dominant}"


@pytest.mark.slow
def test_pid_on_yaw_over_a_thousand_samples():
    control = pytest.importorskip("control")
    spec = decoupled_spec()
    v = quiet(vehicle_from_spec, spec)
    pset = parameters_from_spec(spec, v)
    pid = Pid(2.0, 0.5, 1.0, 0.05)
    man = Manoeuvre(pid={"yaw": pid})
    res = run_study(v, pset, man, StudyOptions(samples=1000, corners=False))
    stable = res.samples["yaw.pid.stable"]
    assert len(stable) == 1000 and stable.mean() == 1.0
    pm, gm = res.samples["yaw.pid.phase_margin"], res.samples["yaw.pid.gain_margin_db"]
    assert np.all(np.isfinite(pm)) and pm.min() < res.nominal["yaw.pid.phase_margin"][0]
    from auvmodel.pipeline.control.uncertainty_study import statistics
    st = statistics(res)
    assert st["yaw.pid.stable"]["stable_fraction"] == 1.0
    assert st["yaw.pid.phase_margin"]["worst"] == pytest.approx(pm.min())
    assert abs(st["yaw.pid.gain_margin_db"]["worst"]) == pytest.approx(
        np.min(np.abs(gm[np.isfinite(gm)])))
    # the nominal margins are python-control's
    from auvmodel.pipeline.vehicle.plant import linearise
    ss = linearise(v, np.zeros(6), None, linear_damping(v, np.zeros(6)))
    p = control.ss(ss.a, ss.b[:, 5:6], np.eye(12)[5:6], 0)
    c = control.tf([pid.kd + pid.kp * pid.tf, pid.kp + pid.ki * pid.tf, pid.ki], [pid.tf, 1, 0])
    with warnings.catch_warnings(), np.errstate(invalid="ignore"):
        # python-control's own NaN comparisons on the 12-state loop (its business)
        warnings.simplefilter("ignore", RuntimeWarning)
        gm_c, pm_c, _, wpc, wgc, _ = control.stability_margins(c * p)
    assert res.nominal["yaw.pid.phase_margin"][0] == pytest.approx(pm_c, rel=1e-6)
    assert res.nominal["yaw.pid.gain_margin_db"][0] == pytest.approx(20 * np.log10(gm_c),
                                                                     rel=1e-6)


def test_an_unstable_loop_is_found_and_hidden_modes_are_not_counted():
    v = quiet(vehicle_from_spec, decoupled_spec())
    e = en.ensemble_of(v, 2)
    d = np.repeat(linear_damping(v, np.zeros(6))[:, None], 2, axis=1)
    a, b = en.linearise(e, np.zeros(6), np.zeros(6), d)
    assert loop_margins(a, b, 5, Pid(2.0, 0.5, 1.0, 0.05)).stable.all()
    # negative derivative gain: a right-half-plane pole the loop sees
    assert not loop_margins(a, b, 5, Pid(2.0, 0.0, -3.0, 0.05)).stable.any()


def test_the_rows_give_the_same_outputs_in_chunks():
    spec = decoupled_spec()
    v = quiet(vehicle_from_spec, spec)
    pset = parameters_from_spec(spec, v)
    x = pset.scale(sampling.unit_samples("lhs", len(pset.names), 12, seed=4))
    man = Manoeuvre(steps={"surge": 5.0}, duration=2.0, dt=0.05, bode_dofs=("surge",))
    whole, parts = evaluate(v, pset, x, man), run_rows(v, pset, x, man, chunk=5)
    for k in whole:
        assert parts[k] == pytest.approx(whole[k])


def test_designs_are_seeded():
    a = sampling.unit_samples("lhs", 3, 10, seed=1)
    assert np.array_equal(a, sampling.unit_samples("lhs", 3, 10, seed=1))
    assert not np.array_equal(a, sampling.unit_samples("lhs", 3, 10, seed=2))
    s = sampling.unit_samples("sobol", 3, 16, seed=1)
    assert s.shape == (16, 3) and np.all((s >= 0) & (s <= 1))


@pytest.mark.slow
def test_the_sampling_runs_on_a_dask_cluster():
    pytest.importorskip("dask.distributed")
    from dask.distributed import Client, LocalCluster
    spec = decoupled_spec()
    v = quiet(vehicle_from_spec, spec)
    pset = parameters_from_spec(spec, v)
    x = pset.scale(sampling.unit_samples("lhs", len(pset.names), 40, seed=5))
    man = Manoeuvre(steps={"yaw": 0.5}, duration=2.0, dt=0.05)
    with LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                      dashboard_address=None) as cluster, Client(cluster) as client:
        remote = run_rows(v, pset, x, man, chunk=10, scheduler=client)
    local = run_rows(v, pset, x, man, chunk=40)
    assert np.array_equal(remote["yaw.steady"], local["yaw.steady"])


def test_a_vehicle_pitching_through_90_degrees_is_dropped_and_counted():
    # Euler angles are singular at θ = ±90°: past it a run is wrong, not inexact
    v = quiet(vehicle_from_spec, decoupled_spec())
    e = en.ensemble_of(v, 3)
    tau = np.zeros((6, 3))
    tau[4] = [0.0, 0.05, 40.0]                     # pitch torque [N m]: none, small, tumbling
    rec = en.rk4(e, tau, 10.0, 0.01, record=(4, 10))
    assert rec.pitched_over.tolist() == [False, False, True]
    assert rec.finite.tolist() == [True, True, False]
    assert np.isnan(rec.x[:, 2]).all() and np.isfinite(rec.x[:, :2]).all()
    assert np.abs(rec.x[0, 1]).max() < np.radians(80)          # the small torque: no flag
