"""Benchmark: the start-up cost of the small commands, in fresh processes, interleaved.

* a six-row ``auvmodel fit-damping`` (a plain speed/surge sweep, spec written to a temporary
  folder) against ``python -c "import numpy, scipy.optimize, pandas, yaml, click"`` — the
  libraries that command needs (target ≤ 1.3×: the rest of its imports and its work are
  small);
* ``auvmodel --help`` against ``python -c "import click"`` (target ≤ 1.2×: the command group
  imports click and nothing heavy).

Medians of interleaved runs, after one warm-up run that also writes the bytecode of the
project's modules (as an installed copy has it).  When a ratio slips,
``python -X importtime -m auvmodel.cli fit-damping ...`` shows what the command imports.
"""
from __future__ import annotations

import os
import shutil
import subprocess
import sys
import tempfile
from pathlib import Path

sys.path.insert(0, os.path.dirname(__file__))
from _report import exit_code, interleaved, line, ratio  # noqa: E402

RUNS = 9
HELP_RUNS = 31          # a --help run is 1/15 of a fit: more rounds for a steadier median
SWEEP = "speed (m/s),surge (N)\n0.1,0.273\n0.2,1.06\n0.3,2.39\n0.4,4.253\n0.5,6.539\n0.6,9.40\n"
LIBRARIES = "import numpy, scipy.optimize, pandas, yaml, click"


def _exe() -> list[str]:
    exe = Path(sys.executable).parent / "auvmodel"
    return [str(exe)] if exe.exists() else [shutil.which("auvmodel") or "auvmodel"]


def _run(cmd):
    return lambda: subprocess.run(cmd, check=True, stdout=subprocess.DEVNULL,
                                  stderr=subprocess.DEVNULL)


def main() -> int:
    exe = _exe()
    with tempfile.TemporaryDirectory() as tmp:
        sweep = Path(tmp) / "six_rows.csv"
        sweep.write_text(SWEEP)
        spec = Path(tmp) / "out" / "spec.yaml"
        spec.parent.mkdir()
        fit = exe + ["fit-damping", str(sweep), "--dof", "surge", "-o", str(spec), "-q"]
        # warm-up: the file cache, and the bytecode of the project's modules (written even
        # where PYTHONDONTWRITEBYTECODE is set, as pip writes it on install: without it
        # every run would compile the project's sources while the libraries' are compiled)
        warm = {k: v for k, v in os.environ.items() if k != "PYTHONDONTWRITEBYTECODE"}
        subprocess.run(fit, check=True, capture_output=True, env=warm)
        assert spec.exists()

        def fresh_fit():
            spec.unlink(missing_ok=True)
            subprocess.run(fit, check=True, stdout=subprocess.DEVNULL,
                           stderr=subprocess.DEVNULL)
        t = interleaved({"libs": _run([sys.executable, "-c", LIBRARIES]),
                         "fit": fresh_fit}, RUNS)
        t |= interleaved({"click": _run([sys.executable, "-c", "import click"]),
                          "help": _run(exe + ["--help"])}, HELP_RUNS)
    print(f"start-up of the small commands, {RUNS} (--help: {HELP_RUNS}) interleaved fresh "
          f"processes each; the libraries: python -c '{LIBRARIES}'")
    print(line("python -c 'import libraries'", t["libs"]))
    print(line("auvmodel fit-damping (6 rows)", t["fit"]))
    print(ratio("fit-damping / imports", t["fit"], t["libs"], "<= 1.3x"))
    print(line("python -c 'import click'", t["click"]))
    print(line("auvmodel --help", t["help"]))
    print(ratio("--help / import click", t["help"], t["click"], "<= 1.2x"))
    return exit_code()


if __name__ == "__main__":
    sys.exit(main())
