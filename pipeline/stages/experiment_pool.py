"""``experiment pool``: a timing log (and thrust table) → experiment damping sources."""
from __future__ import annotations

import numpy as np

from auvmodel.parsers import registry
from auvmodel.parsers.errors import AuvModelError
from auvmodel.parsers.records import DOFS

from auvmodel.pipeline.stages.fit_damping import SourceResult, sweep_block, update_spec
from auvmodel.pipeline.experiments.pool import dofs_of, fit_runs, pool_runs
from auvmodel.pipeline.experiments.pool_transient import correct
from auvmodel.pipeline.core.provenance import InputFile

OWNER = "experiment"


def inertia_of(spec: dict | None, dof: str, given: dict[str, float]) -> float | None:
    """M + M_A of a DOF: given on the command line, else the spec's blocks."""
    if dof in given:
        return given[dof]
    if not spec:
        return None
    k = DOFS.index(dof)
    am = (spec.get("added_mass") or {}).get("total_mass_matrix")
    if am is not None:
        return float(np.array(am)[k, k])
    rb = (spec.get("rigid_body") or {}).get("mass_matrix")
    return None if rb is None else float(np.array(rb)[k, k])


def experiment_pool(log_path: str, table_path: str | None, spec: dict | None, command: str,
                    source: str = "pool", model: str = "both", deduction: bool = False,
                    transient: bool = False, inertia: dict[str, float] | None = None,
                    tether_quadratic: float = 0.0, thrust_sigma: float = 0.0,
                    draws: int = 2000, rho: float | None = None) -> tuple[dict, list]:
    log = registry.read(log_path, families=("timing-log",))
    table = registry.read(table_path, families=("thrust-table",)) if table_path else None
    runs = pool_runs(log, table, deduction)
    extra = (InputFile.of(table_path, "thrust-table"),) if table_path else ()
    results, corrections = [], {}
    for dof in dofs_of(runs):
        sweep, fit, widened = fit_runs(runs, dof, source, log_path, model, draws,
                                       thrust_sigma, tether_quadratic, extra)
        block = sweep_block(sweep, fit, model)
        block["rho"] = rho
        for key, entry in widened.items():
            for term, w in entry.items():
                block["directions"][key][term]["with_timing"] = w
        block["runs"] = [{"run": r.run, "direction": r.direction, "thrust": r.thrust,
                          "elapsed": r.elapsed, "sigma_elapsed": r.sigma_elapsed,
                          "speed": r.speed, "at": r.where} for r in runs if r.dof == dof]
        if deduction and table is not None and table.thrust_deduction is not None:
            block["thrust_deduction"] = table.thrust_deduction
        if tether_quadratic:
            block["tether_quadratic_subtracted"] = tether_quadratic
        if transient:
            m = inertia_of(spec, dof, inertia or {})
            if m is None:
                raise AuvModelError(f"{dof}: the transient correction needs M + M_A",
                                    hint="write the spec's rigid-body (and added-mass) "
                                         "blocks, or give --inertia DOF=VALUE")
            fixed = {}
            for d in fit.directions:
                sel = [r for r in runs if r.dof == dof and r.direction == d.direction]
                c = correct(sel, m, (d.linear.value, d.quadratic.value))
                key = "positive" if d.direction > 0 else "negative"
                fixed[key] = c
                block["directions"][key]["steady_assumption"] = {
                    "linear": d.linear.value, "quadratic": d.quadratic.value}
                block["directions"][key]["linear"]["value"] = c["linear"]
                block["directions"][key]["quadratic"]["value"] = c["quadratic"]
            lin = float(np.mean([c["linear"] for c in fixed.values()]))
            quad = float(np.mean([c["quadratic"] for c in fixed.values()]))
            block["symmetric"].update({"linear": lin, "quadratic": quad})
            block["transient_correction"] = fixed
            corrections[dof] = fixed
        results.append(SourceResult(dof, source, block, sweep.assumptions))
    spec = update_spec(spec, results, command, owner=OWNER)
    return spec, results
