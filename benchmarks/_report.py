"""Shared timing helpers for the benchmarks: interleaved repeats, medians, ratio lines."""
from __future__ import annotations

import statistics
import time


def interleaved(fns: dict, repeats: int) -> dict[str, list[float]]:
    """Run each function once per round, ``repeats`` rounds; wall times per function."""
    times = {name: [] for name in fns}
    for _ in range(repeats):
        for name, fn in fns.items():
            t0 = time.perf_counter()
            fn()
            times[name].append(time.perf_counter() - t0)
    return times


def line(label: str, times: list[float]) -> str:
    return (f"  {label:28s} best {min(times):8.3f} s  median "
            f"{statistics.median(times):8.3f} s")


# labels of the targets missed in this run; main() returns exit_code() so a miss fails make
MISSES: list[str] = []


def meets(value: float, target: str) -> bool:
    """``target`` is '<= 1.5x', '>= 10x' or '<= 1e-5' (the x is a ratio's unit)."""
    op, bound = target.split()
    bound = float(bound.rstrip("x"))
    return value <= bound if op == "<=" else value >= bound


def check(text: str, value: float, target: str) -> str:
    """``text`` with the target, and MISSED (remembered for the exit code) when missed."""
    ok = meets(value, target)
    if not ok:
        MISSES.append(text.strip())
    return f"{text}   (target {target}){'' if ok else '   MISSED'}"


def ratio(label: str, numerator: list[float], denominator: list[float], target: str) -> str:
    r = statistics.median(numerator) / statistics.median(denominator)
    return check(f"  {label:28s} {r:8.2f}x", r, target)


def threads() -> str:
    """The thread settings the run had (as installed: the benchmarks pin nothing)."""
    import os
    env = ", ".join(f"{k}={os.environ.get(k, 'unset')}" for k in
                    ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS"))
    return f"{os.cpu_count()} CPUs; {env}"


def exit_code() -> int:
    if MISSES:
        print(f"MISSED {len(MISSES)} target(s): " + "; ".join(MISSES), flush=True)
    return 1 if MISSES else 0
