"""Benchmark: reading a generated 10-body WAMIT ``.1`` file with 200 periods, as a ratio to
a bare ``pandas.read_csv`` of the same file in the same run (target ≤ 1.5×)."""
from __future__ import annotations

import os
import sys
from pathlib import Path

import numpy as np

sys.path.insert(0, os.path.dirname(__file__))
from _report import exit_code, interleaved, line, ratio  # noqa: E402

OUT = Path(__file__).resolve().parent.parent / "bench-out"
BODIES, PERIODS = 10, 200


def make_file(path: Path) -> None:
    rng = np.random.default_rng(3)
    n = 6 * BODIES
    i, j = np.meshgrid(np.arange(1, n + 1), np.arange(1, n + 1), indexing="ij")
    i, j = i.ravel(), j.ravel()
    with open(path, "w") as fh:
        for per in (-1.0, 0.0):
            a = rng.normal(size=len(i))
            np.savetxt(fh, np.column_stack([np.full(len(i), per), i, j, a]),
                       fmt=["%13.6E", "%5d", "%5d", "%13.6E"])
        for per in np.linspace(30.0, 2.0, PERIODS):
            a, b = rng.normal(size=len(i)), rng.normal(size=len(i))
            np.savetxt(fh, np.column_stack([np.full(len(i), per), i, j, a, b]),
                       fmt=["%13.6E", "%5d", "%5d", "%13.6E", "%13.6E"])


def main() -> int:
    import pandas as pd

    from auvmodel.parsers.wamit import read_wamit_1
    OUT.mkdir(exist_ok=True)
    path = OUT / f"wamit_{BODIES}bodies_{PERIODS}periods.1"
    if not path.exists():
        make_file(path)
    rec = read_wamit_1(path, nondimensional=True)
    assert rec.n_dof == 60 and len(rec.blocks) == PERIODS
    t = interleaved({"pandas": lambda: pd.read_csv(path, sep=r"\s+", header=None,
                                                   names=range(5)),
                     "ours": lambda: read_wamit_1(path, nondimensional=True)}, 7)
    rows = 3600 * (PERIODS + 2)
    print(f"read a {BODIES}-body WAMIT .1 with {PERIODS} periods ({rows:,} rows, "
          f"{path.stat().st_size / 1e6:.1f} MB)")
    print(line("pandas.read_csv", t["pandas"]))
    print(line("auvmodel read_wamit_1", t["ours"]))
    print(ratio("ratio (median)", t["ours"], t["pandas"], "<= 1.5x"))
    return exit_code()


if __name__ == "__main__":
    sys.exit(main())
