"""Benchmark: ``auvmodel fit-damping`` on plain sweep tables of 1,000,000 and 10,000,000 rows.

Each table (speed, surge force; F = 10·v + 20·v² plus noise) is written to a temporary
folder and fitted by the real command in a child process; the wall time and the child's
peak resident memory (``os.wait4``'s rusage of that one child) are reported.
Targets: 1 M rows in ≤ 30 s and ≤ 1000 MB; 10 M rows end without a traceback (a fit, or a
refusal with a message) — its time and memory are reported.
"""
from __future__ import annotations

import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, os.path.dirname(__file__))
from _report import check, exit_code  # noqa: E402

BLOCK = 1_000_000


def make_sweep(path: Path, rows: int, seed: int = 11) -> None:
    """A plain CSV sweep, written a million rows at a time (fixed-point micro-units: the
    numbers are formatted as integers, which is several times faster than %g)."""
    rng = np.random.default_rng(seed)
    with open(path, "w", encoding="utf-8") as fh:
        fh.write("speed (m/s),surge (N)\n")
        for start in range(0, rows, BLOCK):
            n = min(BLOCK, rows - start)
            v = rng.uniform(0.05, 2.0, n)
            f = 10.0 * v + 20.0 * v * v + rng.normal(0.0, 0.1, n)
            micro_v = np.round(v * 1e6).astype(np.int64).tolist()
            micro_f = np.round(f * 1e6).astype(np.int64).tolist()
            fh.write("".join(f"{a}e-6,{b}e-6\n" for a, b in zip(micro_v, micro_f)))


def run_fit(table: Path, spec: Path) -> tuple[float, float, int, str]:
    """Wall time [s], peak RSS [MB], exit status and stderr of one fit-damping child."""
    cmd = [sys.executable, "-m", "auvmodel.cli", "fit-damping", str(table), "-o", str(spec),
           "-q"]
    with tempfile.TemporaryFile() as err:
        t0 = time.perf_counter()
        child = subprocess.Popen(cmd, stdout=subprocess.DEVNULL, stderr=err)
        _, status, usage = os.wait4(child.pid, 0)
        wall = time.perf_counter() - t0
        child.returncode = os.waitstatus_to_exitcode(status)
        err.seek(0)
        text = err.read().decode("utf-8", "replace")
    return wall, usage.ru_maxrss / 1024.0, child.returncode, text   # ru_maxrss is in KiB


def main() -> int:
    with tempfile.TemporaryDirectory(prefix="auvmodel-bench-scale-") as tmp:
        for rows in (1_000_000, 10_000_000):
            table = Path(tmp) / f"sweep_{rows}.csv"
            t0 = time.perf_counter()
            make_sweep(table, rows)
            made = time.perf_counter() - t0
            wall, peak, code, err = run_fit(table, Path(tmp) / f"spec_{rows}.yaml")
            size = table.stat().st_size / 1e6
            print(f"fit-damping, {rows:,}-row plain sweep ({size:.0f} MB, written in "
                  f"{made:.1f} s): exit {code}")
            traceback = "Traceback (most recent call last)" in err
            if code not in (0, 1) or traceback:
                print("  stderr (end): " + err[-800:].replace("\n", "\n    "))
            elif code == 1:
                print("  refused: " + err.strip().splitlines()[0])
            if rows == 1_000_000:
                print(check(f"  wall {wall:8.2f} s", wall, "<= 30"))
                print(check(f"  peak RSS {peak:8.0f} MB", peak, "<= 1000"))
                print(check(f"  exit status {code}", code, "<= 0"))
            else:
                print(f"  wall {wall:8.2f} s")
                print(f"  peak RSS {peak:8.0f} MB")
                print(check(f"  tracebacks {int(traceback)}", int(traceback), "<= 0"))
                print(check(f"  exit status {code} (0 fit, 1 refused)", code, "<= 1"))
    return exit_code()


if __name__ == "__main__":
    sys.exit(main())
