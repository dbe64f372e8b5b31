"""The identification benchmark of ``make bench`` on a 5-minute log (15,000 samples at 50 Hz)
instead of ``make bench-identify``'s 30 minutes: the same script, workload and checks
(:mod:`bench_identify`), with the time budget scaled to the log's length (10 minutes for
30 minutes of log -> 100 s for 5), so that ``make bench`` stays within a few minutes.
"""
from __future__ import annotations

import os
import sys

sys.path.insert(0, os.path.dirname(__file__))
import bench_identify  # noqa: E402

MINUTES = 5.0

if __name__ == "__main__":
    scale = MINUTES * 60.0 / bench_identify.DURATION
    bench_identify.DURATION = MINUTES * 60.0
    bench_identify.TARGET_S = bench_identify.TARGET_S * scale
    print(f"identification on a {MINUTES:g}-minute log (make bench-identify: the full "
          f"30 minutes); budget {bench_identify.TARGET_S:.0f} s", flush=True)
    sys.exit(bench_identify.main())
