"""PMM results into the spec: each run's diagonal damping and added-mass terms become
sources (owner ``cfd pmm``) that inform only what they measured, at their frequency."""
from __future__ import annotations

import numpy as np

from auvmodel.parsers.plausibility import check_not_negative
from auvmodel.parsers.records import DOFS

from auvmodel.pipeline.core import spec as specs
from auvmodel.pipeline.stages import damping_merge
from auvmodel.pipeline.core.ownership import put_block
from auvmodel.pipeline.stages.added_mass_spec import remerge_added_mass

OWNER = "cfd pmm"
_SIGN_HINT = ("check that the force columns are the force on the body, the --body-mass and "
              "--restoring corrections, and that the start-up has been trimmed (--trim)")


def put_pmm_sources(spec: dict | None, block: dict, command: str, rho: float | None = None
                    ) -> tuple[dict, list[str]]:
    """Diagonal PMM terms → damping sources (``informs: [linear]``) and added-mass sources
    (``entries``); cross terms stay in the PMM report only.  Returns the names written."""
    out = spec if spec is not None else specs.new_spec(rho=rho)
    # a name taken by another command is refused (OwnershipError), never skipped silently
    written = []
    for src in block["damping"]["sources"]:
        if src["row"] != src["column"]:
            continue
        name = f"pmm-{src['frequency_hz']:.4g}Hz"
        dof = src["row"]
        check_not_negative(src["linear"], f"{name} {dof} damping (linear)", src["file"],
                           hint=_SIGN_HINT)
        out = put_block(out, f"damping.{dof}", name, {
            "kind": "pmm", "rho": rho, "model": "linear at one frequency",
            "frequency_rad_s": src["frequency_rad_s"], "amplitude": src["amplitude"],
            "symmetric": {"linear": src["linear"], "quadratic": 0.0,
                          "half_difference": [0.0, 0.0], "speed_range": None,
                          "ci95": {"linear": [src["linear"] - 1.96 * src["std"],
                                              src["linear"] + 1.96 * src["std"]],
                                   "quadratic": None},
                          "informs": ["linear"]},
            "directions": {}, "inputs": [{"path": src["file"], "read_as": "pmm"}]}, OWNER)
        damping_merge.remerge(out, dof)
        written.append(f"damping.{dof}.{name}")
    for src in block["added_mass"]["sources"]:
        k, j = DOFS.index(src["row"]), DOFS.index(src["column"])
        if k == j:                    # a cross term may have either sign; a diagonal not
            check_not_negative(src["value"], f"pmm-{src['frequency_hz']:.4g}Hz {src['row']} "
                               "added mass", src["file"], hint=_SIGN_HINT)
        m = np.zeros((6, 6))
        m[k, j] = src["value"]
        name = f"pmm-{src['row']}-{src['column']}-{src['frequency_hz']:.4g}Hz"
        out = put_block(out, "added_mass", name, {
            "kind": "pmm", "format": "pmm", "matrix": m.tolist(), "entries": [[k + 1, j + 1]],
            "frequency_rad_s": src["frequency_rad_s"], "std": src["std"],
            "inputs": [{"path": src["file"], "read_as": "pmm"}]}, OWNER)
        written.append(f"added_mass.{name}")
    remerge_added_mass(out)
    specs.record_command(out, command, [])
    return out, written
