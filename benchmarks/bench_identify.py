"""Benchmark of trajectory identification (``make bench-identify``).

A 30-minute synthetic 6-DOF log at 50 Hz (90,000 grid samples; IMU 50 Hz, DVL 10 Hz, τ at
20 Hz, with noise, :mod:`auvmodel.pipeline.experiments.synthetic`) is written as CSV, then
read, resampled and identified — equation error and output error (with each 10-s window's
initial velocity and each sensor clock's time offset estimated), every DOF — the path
``auvmodel experiment trajectory`` takes; how many of the 18 true coefficients fall inside
their 95 % intervals is printed.  Reported: wall time of each step and the peak
Python memory of the identification (``tracemalloc``) and the process's peak RSS
(``resource.getrusage``).  The baseline measured in the same run is the equation-error step
alone; the target is identification within 10 minutes (prints MISSED and exits 1 otherwise).
Threads as installed (nothing pinned); the thread settings are printed.
"""
from __future__ import annotations

import os
import resource
import sys
import tempfile
import time
import tracemalloc
import warnings
from pathlib import Path

DURATION, RATE, TARGET_S = 1800.0, 50.0, 600.0


def main() -> int:
    from auvmodel.parsers.records import DOFS
    from auvmodel.pipeline.experiments import synthetic as sy
    from auvmodel.pipeline.experiments.identification import IdentifyOptions, identify
    from auvmodel.pipeline.stages.trajectory import read_series

    threads = {k: os.environ.get(k, "unset") for k in ("OMP_NUM_THREADS",
                                                        "OPENBLAS_NUM_THREADS")}
    print(f"threads: {threads}, cpus {os.cpu_count()}")
    warnings.simplefilter("ignore")
    with tempfile.TemporaryDirectory() as tmp:
        path = Path(tmp) / "run30min.csv"
        t = time.perf_counter()
        sy.write_csv(sy.synthesize(duration=DURATION, seed=11), path)
        print(f"synthesise + write: {time.perf_counter() - t:.1f} s "
              f"({path.stat().st_size / 1e6:.1f} MB)")
        t = time.perf_counter()
        series = read_series([str(path)], rate=RATE)
        print(f"read + resample: {time.perf_counter() - t:.1f} s, "
              f"{series[0].t.size} samples at {RATE:g} Hz")
    t = time.perf_counter()
    identify(series, IdentifyOptions(output_error=False))
    t_ee = time.perf_counter() - t
    tracemalloc.start()
    t = time.perf_counter()
    ident = identify(series)
    wall = time.perf_counter() - t
    _, peak = tracemalloc.get_traced_memory()
    tracemalloc.stop()
    rss = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024.0     # kB on Linux
    print(f"equation error alone: {t_ee:.2f} s")
    print(f"identification (EE + OE): {wall:.1f} s wall, peak traced memory "
          f"{peak / 1e6:.0f} MB, peak RSS {rss:.0f} MB; ratio to EE alone {wall / t_ee:.0f}x")
    worst, inside = 0.0, 0
    for j, dof in enumerate(DOFS):
        r = ident.dofs[dof]
        for term, truth in (("inertia", sy.ROV.mass[j]), ("linear", sy.ROV.linear[j]),
                            ("quadratic", sy.ROV.quadratic[j])):
            c = getattr(r, term)
            worst = max(worst, abs(c.value / truth - 1.0))
            inside += c.ci95[0] <= truth <= c.ci95[1]
    print(f"largest relative error of the 18 coefficients: {100 * worst:.2f} %; "
          f"{inside} of 18 true values inside their 95 % intervals")
    print(f"output error: {ident.n_windows} windows (initial velocities estimated); "
          + "; ".join(f"offset {' '.join(o.channels)} {1e3 * o.value:.2f} +- "
                      f"{1e3 * o.stderr:.2f} ms" for o in ident.offsets)
          + " (truth: DVL u v w 5 ms, IMU 0)")
    if wall > TARGET_S:
        print(f"MISSED: identification took {wall:.0f} s > {TARGET_S:.0f} s")
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
