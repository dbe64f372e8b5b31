"""Benchmark: reading a 1,000,000-row STAR-CCM+ monitor history.

Reports the ratio of auvmodel's reader (detection, header, units, fast path, row-line
check) to a bare ``pandas.read_csv`` of the same file, both measured in this run.
Target: ≤ 1.5×.
"""
from __future__ import annotations

import statistics
import sys
import time
from pathlib import Path

import numpy as np

ROWS = 1_000_000
OUT = Path(__file__).resolve().parent.parent / "bench-out"


def make_history(path: Path) -> None:
    rng = np.random.default_rng(7)
    it = np.arange(1, ROWS + 1)
    drag = 6.539 * (1 - np.exp(-it / 2e4)) + rng.normal(0, 1e-4, ROWS)
    side = rng.normal(0, 1e-3, ROWS)
    with open(path, "w", encoding="utf-8") as fh:
        fh.write('"Iteration","Drag Monitor: Drag Monitor (N)","Side Force Monitor: Force (N)"\n')
        np.savetxt(fh, np.column_stack([it, drag, side]), fmt=["%d", "%.17g", "%.17g"],
                   delimiter=",")


def best_of(fn, n=5) -> float:
    times = []
    for _ in range(n):
        t0 = time.perf_counter()
        fn()
        times.append(time.perf_counter() - t0)
    return min(times), statistics.median(times)


def main() -> int:
    import pandas as pd

    from auvmodel.parsers import registry

    OUT.mkdir(exist_ok=True)
    path = OUT / "starccm_history_1M.csv"
    if not path.exists():
        make_history(path)
    table = registry.read(path)
    assert table.n_rows == ROWS and table.format == "starccm-csv"
    assert table.line_of_row(ROWS - 1) == ROWS + 1
    base_min, base_med = best_of(lambda: pd.read_csv(path))
    ours_min, ours_med = best_of(lambda: registry.read(path))
    print(f"parse {ROWS:,}-row STAR-CCM+ history ({path.stat().st_size / 1e6:.1f} MB)")
    print(f"  pandas.read_csv   best {base_min:.3f} s  median {base_med:.3f} s")
    print(f"  auvmodel reader   best {ours_min:.3f} s  median {ours_med:.3f} s")
    print(f"  ratio (best)      {ours_min / base_min:.2f}x   (target <= 1.5x)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
