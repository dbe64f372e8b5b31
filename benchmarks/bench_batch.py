"""Benchmarks of `auvmodel batch`:

* 40 jobs of at least 0.5 s of work each, ``--jobs 2`` against ``--jobs 1`` (target ≥ 1.7×
  on 2 cores: 20 s of work, against which starting the two workers is small);
* one batch of 20 small builds against 20 separate ``auvmodel build`` invocations of the same
  manifests (target ≥ 10×: each invocation pays the interpreter's and the imports' start-up,
  the batch pays it once).
Sizes chosen so that ``make bench`` stays within a few minutes; ``python bench_batch.py
--jobs-count N`` runs N of each.
"""
from __future__ import annotations

import subprocess
import sys
import tempfile
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
from _report import check, exit_code  # noqa: E402

ROOT = Path(__file__).resolve().parent.parent
TABLE = ROOT / "fixtures" / "ciscrea" / "tables" / "table7_starccm.csv"
N_POOL, N_CLI = 40, 20


def timed(fn) -> float:
    t0 = time.perf_counter()
    fn()
    return time.perf_counter() - t0


def main(parts=("pool", "cli")) -> int:
    from auvmodel.pipeline.build.batch import Job, run_batch
    if "pool" in parts:
        pool_part(Job, run_batch)
    if "cli" in parts:
        cli_part(Job, run_batch)
    return exit_code()


def pool_part(Job, run_batch) -> None:
    heavy = [Job(f"j{k:03d}", "auvmodel.pipeline.build.batch:demo_job", {"n": k, "seconds": 0.5})
             for k in range(N_POOL)]
    t1 = timed(lambda: run_batch(heavy, 1))
    t2 = timed(lambda: run_batch(heavy, 2))
    print(check(f"{N_POOL} jobs of 0.5 s: --jobs 1 {t1:.1f} s, --jobs 2 {t2:.1f} s, "
                f"speed-up {t1 / t2:.2f}x", t1 / t2, ">= 1.7x"), flush=True)


def cli_part(Job, run_batch) -> None:
    with tempfile.TemporaryDirectory() as tmp:
        tmp = Path(tmp)
        manifests = []
        for k in range(N_CLI):
            p = tmp / f"v{k:03d}.yaml"
            p.write_text(f"auvmodel_manifest: 1\nname: v{k}\nfluid: {{rho: {1000 + k}.0}}\n"
                         f"damping:\n  - {{file: {TABLE}}}\nplots: false\n")
            manifests.append(p)
        small = [Job(f"b{k:03d}", "auvmodel.pipeline.build.build:build_job",
                     {"manifest": str(p), "outdir": str(tmp / "batch" / p.stem)})
                 for k, p in enumerate(manifests)]
        tb = timed(lambda: run_batch(small, 1))
        exe = str(Path(sys.executable).parent / "auvmodel")

        def separate():
            for p in manifests:
                subprocess.run([exe, "build", str(p), "--outdir", str(tmp / "cli" / p.stem)],
                               check=True, capture_output=True)
        tc = timed(separate)
        print(check(f"{N_CLI} small builds (damping-only manifests, no plot): one batch "
                    f"{tb:.1f} s, {N_CLI} CLI invocations {tc:.1f} s, ratio {tc / tb:.1f}x",
                    tc / tb, ">= 10x"), flush=True)


if __name__ == "__main__":
    args = sys.argv[1:]
    if "--jobs-count" in args:
        i = args.index("--jobs-count")
        N_POOL = N_CLI = int(args[i + 1])
        del args[i:i + 2]
    sys.exit(main(tuple(args) or ("pool", "cli")))
