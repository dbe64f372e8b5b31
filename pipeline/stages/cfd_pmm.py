"""PMM results into the spec: each run's diagonal damping and added-mass terms become
sources (owner ``cfd pmm``) that inform only what they measured, at their frequency."""
from __future__ import annotations

import numpy as np

from auvmodel.parsers.records import DOFS

from auvmodel.pipeline.core import spec as specs
from auvmodel.pipeline.stages import damping_merge
from auvmodel.pipeline.added_mass.sources import merged_block, refresh_totals

OWNER = "cfd pmm"


def put_pmm_sources(spec: dict | None, block: dict, command: str, rho: float | None = None
                    ) -> tuple[dict, list[str]]:
    """Diagonal PMM terms → damping sources (``informs: [linear]``) and added-mass sources
    (``entries``); cross terms stay in the PMM report only.  Returns the names written."""
    out = spec if spec is not None else specs.new_spec(rho=rho)
    written = []
    for src in block["damping"]["sources"]:
        if src["row"] != src["column"]:
            continue
        name = f"pmm-{src['frequency_hz']:.4g}Hz"
        dof = src["row"]
        specs.put_damping_source(out, dof, name, {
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
    am = out.setdefault("added_mass", {"sources": {}})
    am.setdefault("sources", {})
    for src in block["added_mass"]["sources"]:
        k, j = DOFS.index(src["row"]), DOFS.index(src["column"])
        m = np.zeros((6, 6))
        m[k, j] = src["value"]
        name = f"pmm-{src['row']}-{src['column']}-{src['frequency_hz']:.4g}Hz"
        old = am["sources"].get(name)
        if old is not None and old.get("owner") != OWNER:
            continue
        am["sources"][name] = {"owner": OWNER, "kind": "pmm", "format": "pmm",
                               "matrix": m.tolist(), "entries": [[k + 1, j + 1]],
                               "frequency_rad_s": src["frequency_rad_s"], "std": src["std"],
                               "inputs": [{"path": src["file"], "read_as": "pmm"}]}
        written.append(f"added_mass.{name}")
    sources = am["sources"]
    am.clear()
    am.update(merged_block(sources, 0.01))
    am["sources"] = sources
    refresh_totals(out)
    specs.record_command(out, command, [])
    return out, written
