"""Regenerate the exact-text goldens under tests/goldens (run by `make goldens`).

The goldens lock the spec's key order and number formatting; change them only through this
script, and review the diff.  The tests compare the text between numbers exactly and the
numbers within a tolerance (tests/golden_text.py): the last digits differ between machines.
"""
from __future__ import annotations

import os
import sys
import warnings
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
GOLDENS = ROOT / "tests" / "goldens"

# (golden file, input files relative to the repository root, fit-damping options)
CASES = [
    ("table9_surge.yaml", ["fixtures/ciscrea/published/experiment_table9.yaml",
                           "fixtures/ciscrea/published/cfx_table8.yaml"], {"dof": "surge"}),
    ("table8_starccm.yaml", ["fixtures/ciscrea/tables/table7_starccm.csv"], {"source": "starccm"}),
]
COMMAND = "auvmodel fit-damping (golden)"


def render(files: list[str], options: dict) -> str:
    from auvmodel.pipeline.core import spec as specs
    from auvmodel.pipeline.stages.fit_damping import FitDampingOptions, fit_damping
    old = os.getcwd()
    os.chdir(ROOT)
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            spec, _ = fit_damping(files, FitDampingOptions(**options), None, COMMAND)
    finally:
        os.chdir(old)
    spec["tool"]["version"] = "GOLDEN"        # goldens do not change with each release
    return specs.dump(spec)


def render_matlab() -> str:
    sys.path.insert(0, str(ROOT / "tests"))
    from conftest import decoupled_spec               # the tests' own vehicle
    from auvmodel.pipeline.control.linear_models import matlab_script
    from auvmodel.pipeline.vehicle.plant import vehicle_from_spec
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        return matlab_script(vehicle_from_spec(decoupled_spec()), dofs=["surge", "yaw"])


def main() -> int:
    GOLDENS.mkdir(parents=True, exist_ok=True)
    for name, files, options in CASES:
        (GOLDENS / name).write_text(render(files, options), encoding="utf-8")
        print(f"wrote {GOLDENS / name}")
    (GOLDENS / "plant_decoupled.m").write_text(render_matlab(), encoding="utf-8")
    print(f"wrote {GOLDENS / 'plant_decoupled.m'}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
