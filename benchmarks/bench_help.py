"""Benchmark: wall time of ``auvmodel --help`` against ``python -c "import click"``.

Both are started as fresh processes, interleaved, many times; the ratio of the median
times is reported.  Target: ≤ 1.2× (the command group imports click and nothing heavy).
"""
from __future__ import annotations

import os
import shutil
import subprocess
import sys
from pathlib import Path

sys.path.insert(0, os.path.dirname(__file__))
from _report import exit_code, interleaved, line, ratio  # noqa: E402

RUNS = 20


def main() -> int:
    exe = Path(sys.executable).parent / "auvmodel"
    script = [str(exe)] if exe.exists() else [shutil.which("auvmodel") or "auvmodel"]
    def run(cmd):
        return lambda: subprocess.run(cmd, check=True, stdout=subprocess.DEVNULL)
    t = interleaved({"click": run([sys.executable, "-c", "import click"]),
                     "ours": run(script + ["--help"])}, RUNS)
    print(f"auvmodel --help, {RUNS} interleaved runs")
    print(line("python -c 'import click'", t["click"]))
    print(line("auvmodel --help", t["ours"]))
    print(ratio("ratio (median)", t["ours"], t["click"], "<= 1.2x"))
    return exit_code()


if __name__ == "__main__":
    sys.exit(main())
