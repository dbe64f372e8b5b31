"""Benchmark: wall time of ``auvmodel --help`` against ``python -c "import click"``.

Both are started as fresh processes, interleaved, many times; the ratio of the best times
is reported.  Target: ≤ 1.2× (the command group imports click and nothing heavy).
"""
from __future__ import annotations

import shutil
import subprocess
import sys
import time
from pathlib import Path

RUNS = 20


def wall(cmd: list[str]) -> float:
    t0 = time.perf_counter()
    subprocess.run(cmd, check=True, stdout=subprocess.DEVNULL)
    return time.perf_counter() - t0


def main() -> int:
    exe = Path(sys.executable).parent / "auvmodel"
    script = [str(exe)] if exe.exists() else [shutil.which("auvmodel") or "auvmodel"]
    ours, base = [], []
    for _ in range(RUNS):
        base.append(wall([sys.executable, "-c", "import click"]))
        ours.append(wall(script + ["--help"]))
    print(f"auvmodel --help over {RUNS} runs (best / median)")
    print(f"  python -c 'import click'  {min(base) * 1e3:.1f} ms / {sorted(base)[RUNS // 2] * 1e3:.1f} ms")
    print(f"  auvmodel --help           {min(ours) * 1e3:.1f} ms / {sorted(ours)[RUNS // 2] * 1e3:.1f} ms")
    print(f"  ratio (best)              {min(ours) / min(base):.2f}x   (target <= 1.2x)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
