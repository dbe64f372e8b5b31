"""Benchmark: reading a 1,000,000-row STAR-CCM+ monitor history.

Reports the ratio of the medians of auvmodel's reader (detection, header, units, fast
path, row-line check) and a bare ``pandas.read_csv`` of the same file, interleaved in this
run.
Target: ≤ 1.5×.
"""
from __future__ import annotations

import os
import sys
from pathlib import Path

import numpy as np

sys.path.insert(0, os.path.dirname(__file__))
from _report import exit_code, interleaved, line, ratio  # noqa: E402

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
    t = interleaved({"pandas": lambda: pd.read_csv(path),
                     "ours": lambda: registry.read(path)}, 7)
    print(f"parse {ROWS:,}-row STAR-CCM+ history ({path.stat().st_size / 1e6:.1f} MB)")
    print(line("pandas.read_csv", t["pandas"]))
    print(line("auvmodel reader", t["ours"]))
    print(ratio("ratio (median)", t["ours"], t["pandas"], "<= 1.5x"))
    return exit_code()


if __name__ == "__main__":
    sys.exit(main())
