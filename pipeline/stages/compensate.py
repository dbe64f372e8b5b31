"""``compensate``: a DOF's compensator from a spec (or from numbers) into the spec."""
from __future__ import annotations

from auvmodel.parsers.errors import SpecError

from auvmodel.pipeline.core import spec as specs
from auvmodel.pipeline.core.ownership import put_block
from auvmodel.pipeline.control.compensator import Coeffs, CompensatorError, as_block, design

OWNER = "compensate"


def nominal_from_spec(spec: dict, dof: str, use_intervals: bool = True) -> Coeffs:
    entry = (spec.get("damping") or {}).get(dof)
    if not entry or not entry.get("nominal"):
        have = ", ".join(spec.get("damping") or {}) or "none"
        raise SpecError(f"the spec has no damping nominal for {dof}",
                        hint=f"DOFs with damping: {have}; fit it first with fit-damping")
    nom, margin = entry["nominal"], entry.get("margin") or {}
    intervals = [tuple(margin[t]["interval"]) if use_intervals and margin.get(t) else None
                 for t in ("linear", "quadratic")]
    return Coeffs(nom["linear"], nom["quadratic"], *intervals)


def model_from_spec(spec: dict, dof: str, name: str) -> Coeffs:
    sources = ((spec.get("damping") or {}).get(dof) or {}).get("sources") or {}
    if name not in sources:
        raise SpecError(f"{dof} has no damping source named '{name}'",
                        hint=f"the sources are {', '.join(sources) or 'none'}")
    sym = sources[name]["symmetric"]
    return Coeffs(sym["linear"], sym["quadratic"])


def compensate(spec: dict | None, dof: str, speed_range: tuple[float, float],
               d_la: float | None, target_margin: float | None,
               nominal: tuple[float, float] | None, model_name: str | None,
               model: tuple[float, float] | None, tau_max: float | None, x0: float,
               refuse_violations: bool, command: str, use_intervals: bool = True):
    """Design the compensator and write it into ``spec`` (a new one when ``None``)."""
    if (model_name is None) == (model is None):
        raise CompensatorError("give exactly one of --source NAME and --model-coeffs LIN QUAD")
    if nominal is not None:
        nom = Coeffs(*nominal)
    elif spec is not None:
        nom = nominal_from_spec(spec, dof, use_intervals)
    else:
        raise CompensatorError("no nominal model: give a SPEC or --nominal-coeffs LIN QUAD")
    if model_name is not None:
        if spec is None:
            raise CompensatorError("--source NAME needs a SPEC to find the source in")
        mod = model_from_spec(spec, dof, model_name)
    else:
        mod = Coeffs(*model)
    for label, k in (("nominal", nom), ("model", mod)):
        if k.linear < 0 or k.quadratic < 0:
            raise CompensatorError(f"the {label} coefficients must be positive D entries",
                                   hint="linear then quadratic, e.g. 0.021 0.2496")
    limit_from = None                         # recorded only when it is not given
    if tau_max is None:                       # thrusters: the attainable torque of the DOF
        from auvmodel.pipeline.stages.thrusters import attainable_limit
        tau_max = attainable_limit(spec, dof)
        limit_from = None if tau_max is None else f"actuators: attainable {dof}, others at 0"
    result = design(dof, nom, mod, speed_range, d_la, target_margin, tau_max, x0)
    if result.limits and result.limits.violations and refuse_violations:
        raise CompensatorError(f"{dof}: D_LA = {result.d_la:.4g} is beyond the thruster "
                               f"limit: " + "; ".join(result.limits.violations),
                               hint="lower --target-linear, narrow --range, or pass "
                                    "--warn-limits to keep it anyway")
    out = spec if spec is not None else specs.new_spec()
    block = as_block(result)
    block["owner"] = OWNER
    block["source"] = {"nominal": "command line" if nominal is not None else
                       f"damping.{dof}.nominal", "model": model_name or "command line"}
    if limit_from is not None and "limits" in block:
        block["limits"]["source"] = limit_from
    coupling = _coupling_check(out, dof, speed_range)
    if coupling:
        block["coupling"] = coupling
        import warnings

        from auvmodel.parsers.errors import AssumptionWarning
        warnings.warn(f"compensator {dof}: the spec's damping_matrix couples other DOFs into "
                      f"it ({coupling['terms']}); the compensator does not cancel them: up to "
                      f"{coupling['max_force']:.4g} at the range's end speed in the coupled "
                      "DOFs, a disturbance for the linear plant", AssumptionWarning,
                      stacklevel=2)
    out = put_block(out, "compensator", dof, block, OWNER)
    specs.record_command(out, command, [])
    return out, result


def _coupling_check(spec: dict, dof: str, speed_range) -> dict | None:
    """The coupling terms into the compensated DOF (row of ``damping_matrix``) and the force
    they give with every coupled velocity at the range's largest |x| (an upper bound)."""
    cross = spec.get("damping_matrix") or {}
    from auvmodel.parsers.records import DOFS
    k = DOFS.index(dof)
    s = max(abs(float(speed_range[0])), abs(float(speed_range[1])))
    terms, force = [], 0.0
    for term, power in (("linear", 1), ("quadratic", 2)):
        row = (cross.get(term) or [[0.0] * 6] * 6)[k]
        for j, c in enumerate(row):
            if j != k and c:
                terms.append(f"{term} {DOFS[j]} {c:.4g}")
                force += abs(c) * s ** power
    return {"terms": ", ".join(terms), "max_force": force,
            "note": "not cancelled by the compensator (it cancels the DOF's own damping)"
            } if terms else None
