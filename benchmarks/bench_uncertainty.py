"""Benchmark of the vectorised uncertainty sampling (``make bench-uncertainty``).

10,000 sampled vehicles, each a 6-DOF nonlinear step response of 10 s at 100 Hz (fixed-step
RK4 over the array of vehicles, :func:`auvmodel.pipeline.vehicle.ensemble.rk4`), against a
loop of per-sample ``solve_ivp`` runs of the same model (``auvmodel.pipeline.simulation.
simulate``, the path ``auvmodel simulate`` takes) timed on a subset in the same run and
scaled to 10,000.  Target: ≥ 20×.  Threads as installed (nothing is pinned here); the
thread settings are printed.  The two paths must also agree (final velocities), or the
ratio would compare different models.
"""
from __future__ import annotations

import os
import sys
import time
import warnings
from dataclasses import replace
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parent.parent
N, SUBSET, DURATION, DT = 10_000, 6, 10.0, 0.01
TARGET = 20.0


def vehicle_and_samples():
    """A coupled 6-DOF test vehicle (every DOF damped, CB above CG: righting moments; the
    added mass coupled and known to ±10 % per entry) and N Latin-hypercube samples."""
    sys.path.insert(0, str(ROOT / "tests"))
    from conftest import decoupled_spec
    warnings.simplefilter("ignore")             # its two sources' disagreement: not timed
    from auvmodel.pipeline.stages.rigid_body import put_rigid_body
    from auvmodel.pipeline.vehicle.plant import vehicle_from_spec
    from auvmodel.pipeline.vehicle.uncertain import parameters_from_spec
    from auvmodel.pipeline.control.sampling import unit_samples
    spec = decoupled_spec()
    spec = put_rigid_body(spec, "bench", mass=15.5, r_g=(0, 0, 0.01), moments=(0.28, 0.34, 0.36),
                          volume=15.5 / 1000.0, r_b=(0, 0, -0.02),
                          tolerances={"mass_percent": 2, "inertia_percent": 10})
    ma = np.diag([12.0, 20.3, 67.1, 0.385, 0.791, 0.138])
    ma[1, 3] = ma[3, 1] = 0.3
    ma[0, 4] = ma[4, 0] = 0.4
    spec["added_mass"] = {"matrix": ma.tolist(), "margin": {
        "interval_low": (ma - 0.1 * np.abs(ma)).tolist(),
        "interval_high": (ma + 0.1 * np.abs(ma)).tolist()}}
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        v = vehicle_from_spec(spec)
    pset = parameters_from_spec(spec, v)
    return v, pset, pset.scale(unit_samples("lhs", len(pset.names), N, seed=0))


def single(v, ens, k):
    """Sample k of the ensemble as a plant.Vehicle for the solve_ivp path."""
    from auvmodel.pipeline.vehicle.rigid_body import RigidBody
    body = RigidBody(float(ens.mass[k]), ens.r_g[:, k], ens.inertia_o[:, :, k], None,
                     ens.r_b[:, k])
    return replace(v, body=body, added_mass=ens.added_mass[:, :, k],
                   linear=ens.linear[:, k], quadratic=ens.quadratic[:, k],
                   weight=float(ens.weight[k]), buoyancy=float(ens.buoyancy[k]))


def threads() -> str:
    env = ", ".join(f"{k}={os.environ.get(k, 'unset')}" for k in
                    ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS"))
    try:
        from threadpoolctl import threadpool_info
        pools = "; ".join(f"{p['internal_api']} {p['num_threads']} thread(s)"
                          for p in threadpool_info())
    except ImportError:
        pools = "threadpoolctl not installed"
    return f"{os.cpu_count()} CPU(s); {env}; {pools or 'no BLAS pool'}"


def main() -> int:
    from auvmodel.pipeline.vehicle.uncertain import sample_ensemble
    from auvmodel.pipeline.vehicle.ensemble import rk4
    from auvmodel.pipeline.simulation.simulate import simulate
    v, pset, values = vehicle_and_samples()
    tau = np.array([10.0, 5.0, 8.0, 0.2, 0.2, 1.0])      # every DOF stepped at once
    print(f"threads: {threads()} (as installed, not pinned)", flush=True)
    t0 = time.perf_counter()
    ens = sample_ensemble(v, pset, values, hold=False)
    rec = rk4(ens, tau, DURATION, DT)
    vec = time.perf_counter() - t0
    finals = []
    t0 = time.perf_counter()
    for k in range(SUBSET):
        _, _, nu = simulate(single(v, ens, k), tau, DURATION, DT)
        finals.append(nu[-1])
    per = (time.perf_counter() - t0) / SUBSET
    gap = float(np.max(np.abs(np.array(finals) - rec.final[6:, :SUBSET].T)))
    loop = per * N
    ratio = loop / vec
    print(f"{N} samples x 6-DOF nonlinear step ({DURATION:g} s at {1 / DT:g} Hz): "
          f"vectorised RK4 {vec:.2f} s wall; solve_ivp loop {per * 1e3:.1f} ms per sample on "
          f"{SUBSET} samples -> {loop:.0f} s for {N}; ratio {ratio:.1f}x (target >= {TARGET:g}x);"
          f" largest final-velocity difference {gap:.2e}", flush=True)
    ok = ratio >= TARGET and gap < 1e-4
    if not ok:
        print("MISSED" + ("" if gap < 1e-4 else ": the two paths disagree"), flush=True)
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main())
