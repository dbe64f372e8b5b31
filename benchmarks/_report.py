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


def ratio(label: str, numerator: list[float], denominator: list[float], target: str) -> str:
    r = statistics.median(numerator) / statistics.median(denominator)
    return f"  {label:28s} {r:8.2f}x   (target {target})"
