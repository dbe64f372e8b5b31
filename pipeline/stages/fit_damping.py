"""The damping path: input files → sources → a spec with fitted, merged damping.

``read_sources`` turns each input (sweep table, sweep file, published fits) into source
blocks; ``update_spec`` puts them into a new or existing spec under the ownership rule and
re-merges every DOF it touched.  The CLI's ``fit-damping`` is one call of ``fit_damping``.

Long inputs: the fit uses every point (vectorised; above ``fit.GRAM_ROWS`` points through
the normal equations, so memory stays a few columns), but a source keeps its points in the
spec only up to MAX_STORED_POINTS per direction; beyond that ``points_binned`` holds the
bounded summary described at MAX_STORED_POINTS, so a million-row table gives a spec of a
few kilobytes that still names the input (sha256) and its row count.
"""
from __future__ import annotations

import copy
import os
from dataclasses import dataclass, field, replace

import numpy as np

from auvmodel.parsers import registry
from auvmodel.parsers.errors import ConventionError, FitError
from auvmodel.parsers.records import (CfdConventions, PublishedFits, SweepFile, Table)
from auvmodel.parsers.sweepfile import parse_conventions

from auvmodel.pipeline.core import spec as specs
from auvmodel.pipeline.stages import damping_merge
from auvmodel.pipeline.damping.convergence import Criteria
from auvmodel.pipeline.damping.fit import DampingFit, DirectionFit, fit_sweep
from auvmodel.pipeline.core.ownership import put_block
from auvmodel.pipeline.core.provenance import InputFile, display_path
from auvmodel.pipeline.damping.sweep import (DragSweep, dofs_in_table, require_moment_point,
                    sweep_from_file, sweep_from_table)

OWNER = "fit-damping"
FAMILIES = ("table", "sweep-file", "published-fit")
DIRECTION_KEYS = {+1: "positive", -1: "negative"}


@dataclass(frozen=True)
class FitDampingOptions:
    """Settings of ``fit-damping`` (none of them is a result)."""
    dof: str | None = None
    source: str | None = None
    format: str | None = None
    units: dict | str | None = None
    column: str | None = None
    x_kind: str | None = None                         # what a table's first column holds
    model: str = "both"
    conventions: dict = field(default_factory=dict)   # velocity, force, axes, moment_point
    rho: float | None = None                          # density of the inputs' fluid
    kind: str | None = None                           # cfd | experiment
    criteria: Criteria | None = None
    force_unconverged: bool = False


@dataclass(frozen=True)
class SourceResult:
    dof: str
    name: str
    block: dict
    assumptions: tuple[str, ...]
    moment_point: tuple[float, float, float] | None = None


def _where(w: str) -> str:
    path, _, line = w.rpartition(":")
    return f"{display_path(path)}:{line}"


def _coef(c) -> dict:
    out = {"value": c.value, "state": c.state}
    if c.stderr is not None:
        out["stderr"] = c.stderr
        out["ci95"] = list(c.ci95)
    if c.unconstrained is not None:
        out["unconstrained"] = c.unconstrained
    return out


# The spec keeps every point of a sweep of up to MAX_STORED_POINTS points.  A longer sweep
# (a table of a million rows) is kept as a bounded summary: its points binned by |speed|
# into SUMMARY_BINS equal bins from 0 to the largest speed, each bin with its point count,
# mean speed, mean force, force spread and mean residual, beside the row count and the
# sha256 of the input the points came from.  The fit itself always uses every point.
MAX_STORED_POINTS = 200
SUMMARY_BINS = 50


def binned_points(speeds, forces, residuals, bins: int = SUMMARY_BINS) -> list[dict]:
    """The points binned by speed (non-empty bins only), in one vectorised pass."""
    v = np.asarray(speeds, float)
    top = float(v.max()) if len(v) else 0.0
    if top <= 0:
        index = np.zeros(len(v), dtype=np.int64)
    else:
        index = np.minimum((v / top * bins).astype(np.int64), bins - 1)
    count = np.bincount(index, minlength=bins)

    def mean(x):
        return np.bincount(index, weights=x, minlength=bins) / np.maximum(count, 1)
    f = np.asarray(forces, float)
    f_mean = mean(f)
    f_var = mean((f - f_mean[index]) ** 2)          # two passes: no cancellation
    v_mean, res_mean = mean(v), mean(np.asarray(residuals, float))
    width = top / bins
    out = []
    for k in np.flatnonzero(count):
        out.append({"speed": float(v_mean[k]), "force": float(f_mean[k]),
                    "force_std": float(np.sqrt(f_var[k])),
                    "residual": float(res_mean[k]), "count": int(count[k]),
                    "bin": [float(k * width), float((k + 1) * width)]})
    return out


def _points_block(d: DirectionFit, uncertainties: dict[str, float],
                  inputs: list[dict]) -> dict:
    if d.n_points <= MAX_STORED_POINTS:
        return {"points": _point_list(d, uncertainties)}
    return {"points_binned": {
        "rule": f"more than {MAX_STORED_POINTS} points: binned by |speed| into "
                f"{SUMMARY_BINS} equal bins from 0 to the largest speed (the fit used every "
                "point)",
        "rows": d.n_points,
        "inputs": [{"path": i["path"], "sha256": i["sha256"]} for i in inputs],
        "bins": binned_points(d.speeds, d.forces, d.residuals)}}


def _point_list(d: DirectionFit, uncertainties: dict[str, float]) -> list[dict]:
    points = []
    for v, r, res, w in zip(d.speeds, d.forces, d.residuals, d.where or [""] * len(d.speeds)):
        point = {"speed": float(v), "force": float(r), "residual": float(res)}
        if uncertainties.get(w):
            point["uncertainty"] = uncertainties[w]
        if w:
            point["at"] = _where(w)
        points.append(point)
    return points


def _direction_block(d: DirectionFit, uncertainties: dict[str, float],
                     inputs: list[dict]) -> dict:
    return {"model": d.model, "linear": _coef(d.linear), "quadratic": _coef(d.quadratic),
            # not computable (as many terms as observations): null, never NaN in a spec
            "rmse": d.rmse if np.isfinite(d.rmse) else None,
            "rms": d.rms if np.isfinite(d.rms) else None, "n_points": d.n_points,
            "n_observations": d.n_observations, "p": d.p,
            "speed_range": list(d.speed_range), **_points_block(d, uncertainties, inputs)}


def _symmetric(fit: DampingFit) -> dict:
    ci = {}
    for term in ("linear", "quadratic"):
        cis = [getattr(d, term).ci95 for d in fit.directions if getattr(d, term).ci95]
        ci[term] = [min(c[0] for c in cis), max(c[1] for c in cis)] if cis else None
    return {"linear": fit.linear, "quadratic": fit.quadratic,
            "half_difference": list(fit.half_difference), "speed_range": list(fit.speed_range),
            "ci95": ci}


def _conventions_block(conv: CfdConventions) -> dict:
    return {"velocity": conv.velocity, "force": conv.force, "axes": conv.axes,
            "moment_point": None if conv.moment_point is None else list(conv.moment_point),
            "stated": sorted(conv.stated)}


def sweep_block(sweep: DragSweep, fit: DampingFit, model: str) -> dict:
    unc = {sweep.where[int(i)]: float(sweep.uncertainties[i])
           for i in np.flatnonzero(sweep.uncertainties)}
    inputs = [{"path": display_path(i.path), "sha256": i.sha256, "read_as": i.read_as}
              for i in sweep.inputs]
    block = {"kind": sweep.kind, "code": sweep.code, "rho": sweep.rho, "model": model,
             "symmetric": _symmetric(fit),
             "directions": {DIRECTION_KEYS[d.direction]: _direction_block(d, unc, inputs)
                            for d in fit.directions},
             "conventions": _conventions_block(sweep.conventions),
             "inputs": inputs}
    if sweep.runs:
        block["runs"] = [{"file": display_path(r.file), "speed": r.speed, "value": r.value,
                          "uncertainty": r.uncertainty, "status": r.status, "used": r.used,
                          **({"note": r.note} if r.note else {})} for r in sweep.runs]
    if sweep.options:
        block["options"] = {k: v for k, v in sweep.options.items() if v is not None}
    return block


def _merged_conventions(base: CfdConventions, override: dict) -> CfdConventions:
    if not override:
        return base
    raw = {"velocity": base.velocity, "force": base.force, "axes": base.axes,
           "moment_point": base.moment_point}
    for k in base.stated:
        if k in override and override[k] is not None and str(override[k]) != str(raw[k]):
            raise ConventionError(f"the sweep file states {k} = {raw[k]!r} but the command line "
                                  f"says {override[k]!r}", hint="drop one of the two")
    raw.update({k: v for k, v in override.items() if v is not None})
    conv = parse_conventions(raw)
    return replace(conv, stated=base.stated | {k for k, v in override.items() if v is not None})


def _published_results(pf: PublishedFits, opts: FitDampingOptions) -> list[SourceResult]:
    name = opts.source or pf.source
    inputs = [{"path": display_path(pf.path), "sha256": InputFile.of(pf.path, pf.format).sha256,
               "read_as": pf.format}]
    by_dof: dict[str, list] = {}
    for fit in pf.fits:
        if opts.dof and fit.dof != opts.dof:
            continue
        by_dof.setdefault(fit.dof, []).append(fit)
    results = []
    for dof, fits in by_dof.items():
        dirs = {}
        for f in fits:
            key = "symmetric" if f.direction is None else DIRECTION_KEYS[f.direction]
            if key in dirs:
                raise FitError(f"{dof}: two published fits for the same direction", pf.path,
                               f.line)
            dirs[key] = {"linear": {"value": f.linear, "state": "published"},
                         "quadratic": {"value": f.quadratic, "state": "published"},
                         "rmse": f.rmse,
                         "speed_range": None if f.speed_range is None else list(f.speed_range),
                         "at": f"{display_path(pf.path)}:{f.line}"}
        if "symmetric" in dirs and len(dirs) > 1:
            raise FitError(f"{dof}: a symmetric fit and directional fits in one source",
                           pf.path, fits[0].line)
        lin = [d["linear"]["value"] for d in dirs.values()]
        quad = [d["quadratic"]["value"] for d in dirs.values()]
        ranges = [d["speed_range"] for d in dirs.values() if d["speed_range"]]
        sym = {"linear": float(np.mean(lin)), "quadratic": float(np.mean(quad)),
               "half_difference": [(max(lin) - min(lin)) / 2, (max(quad) - min(quad)) / 2],
               "speed_range": [min(r[0] for r in ranges), max(r[1] for r in ranges)]
               if ranges else None, "ci95": {"linear": None, "quadratic": None}}
        block = {"kind": pf.kind, "reference": pf.reference, "rho": pf.rho or opts.rho,
                 "model": "published", "symmetric": sym,
                 "directions": {k: v for k, v in dirs.items() if k != "symmetric"},
                 "inputs": inputs}
        assumptions = []
        if block["rho"] is None:
            assumptions.append(f"{name} {dof}: fluid density of the published fit not stated")
        results.append(SourceResult(dof, name, block, tuple(assumptions)))
    return results


def read_sources(files: list[str], opts: FitDampingOptions) -> list[SourceResult]:
    """Every input file → its source results (one per DOF it holds)."""
    if opts.source and len(files) > 1:
        raise ConventionError("--source names one source; give one file with it",
                              hint="or put `source:` into each sweep file")
    results: list[SourceResult] = []
    for path in files:
        extra = {"x_kind": opts.x_kind} if opts.x_kind else {}
        data = registry.read(path, opts.format, families=FAMILIES, units=opts.units, **extra)
        if isinstance(data, PublishedFits):
            results += _published_results(data, opts)
            continue
        if isinstance(data, SweepFile):
            if opts.dof and data.dof != opts.dof:
                raise ConventionError(f"the sweep file is for {data.dof}, not {opts.dof}", path)
            conv = _merged_conventions(data.conventions, opts.conventions)
            sf = replace(data, conventions=conv, source=opts.source or data.source,
                         rho=_rho(data.rho, opts.rho, path), kind=opts.kind or data.kind)
            sweeps = [sweep_from_file(sf, opts.criteria, opts.units if isinstance(
                opts.units, dict) else None, opts.force_unconverged)]
        else:
            sweeps = _table_sweeps(data, path, opts)
        for sweep in sweeps:
            fit = fit_sweep(sweep, opts.model)
            results.append(SourceResult(sweep.dof, sweep.source, sweep_block(sweep, fit,
                                                                             opts.model),
                                        sweep.assumptions, sweep.conventions.moment_point))
    seen = set()
    for r in results:
        if (r.dof, r.name) in seen:
            raise ConventionError(f"two inputs give the {r.dof} source '{r.name}'",
                                  hint="name them apart with `source:` or --source")
        seen.add((r.dof, r.name))
    return results


def _rho(file_rho, opt_rho, path):
    if file_rho is not None and opt_rho is not None and file_rho != opt_rho:
        raise ConventionError(f"the file states rho = {file_rho:g} but --input-rho is "
                              f"{opt_rho:g}", path,
                              hint="drop --input-rho (the file's is used); --rho sets the "
                                   "spec's density, to which the file's is scaled")
    return file_rho if file_rho is not None else opt_rho


def _table_sweeps(table: Table, path: str, opts: FitDampingOptions) -> list[DragSweep]:
    conv = parse_conventions({k: v for k, v in opts.conventions.items() if v is not None})
    dofs = [opts.dof] if opts.dof else dofs_in_table(table)
    if not dofs:
        raise FitError("no column is named after a DOF", path, table.header_line,
                       hint="name the DOF with --dof (and the column with --column)")
    name = opts.source or os.path.splitext(os.path.basename(path))[0]
    return [sweep_from_table(table, dof, name, conv, opts.column, opts.kind or "cfd", opts.rho)
            for dof in dofs]


def update_spec(spec: dict | None, results: list[SourceResult], command: str,
                spec_rho: float | None = None, reference_point: dict | None = None,
                vehicle: str | None = None, owner: str = OWNER) -> dict:
    """Put the sources into ``spec`` (a new one when ``None``) and re-merge their DOFs."""
    assumptions = [a for r in results for a in r.assumptions]
    if spec is None:
        rhos = {r.block.get("rho") for r in results if r.block.get("rho") is not None}
        rho = spec_rho
        if rho is None and len(rhos) == 1:
            rho = rhos.pop()
            assumptions.append(f"spec fluid rho = {rho:g} kg/m^3, taken from the inputs")
        if reference_point is None:
            reference_point = _reference_from_inputs(results)
        spec = specs.new_spec(vehicle, rho, None, reference_point)
    else:
        spec = copy.deepcopy(spec)               # the caller's spec is never changed
        specs.check_fluid_density(spec)
        specs.require_same_fluid(spec, spec_rho, command)
        if spec_rho is not None:
            spec["fluid"]["rho"] = spec_rho
    ref = spec["frame"]["reference_point"]["position"]
    for r in results:
        require_moment_point(r.dof, r.moment_point, ref, r.block["inputs"][0]["path"])
    for r in results:
        spec = put_block(spec, f"damping.{r.dof}", r.name, r.block, owner)
    for dof in dict.fromkeys(r.dof for r in results):
        damping_merge.remerge(spec, dof)
    specs.record_command(spec, command, assumptions)
    return spec


def _reference_from_inputs(results: list[SourceResult]) -> dict:
    points = {r.moment_point for r in results if r.moment_point is not None}
    if len(points) == 1:
        p = points.pop()
        return {"name": "CFD moment point", "position": list(p), "assumed": True,
                "note": "no reference point given: the CFD moment point of the inputs"}
    if len(points) > 1:
        raise ConventionError("the inputs take moments about different points",
                              hint="give the spec's reference point with --reference-point")
    return {"name": specs.DEFAULT_REFERENCE_NAME, "position": [0.0, 0.0, 0.0],
            "assumed": True, "note": "no reference point given: the origin of the inputs"}


def fit_damping(files: list[str], opts: FitDampingOptions, spec: dict | None, command: str,
                spec_rho: float | None = None, reference_point: dict | None = None,
                vehicle: str | None = None) -> tuple[dict, list[SourceResult]]:
    results = read_sources(files, opts)
    if not results:
        raise FitError("the inputs hold no damping data" +
                       (f" for {opts.dof}" if opts.dof else ""))
    return update_spec(spec, results, command, spec_rho, reference_point, vehicle), results


def merge_spec(spec: dict, dofs: list[str] | None, weights: dict[str, float] | None,
               command: str, method: str | None = None,
               floor_percent: float | None = None) -> dict:
    """``auvmodel merge``: re-merge the DOFs of a spec, optionally with new weights, another
    merge method or another floor of the disagreement test (kept by later re-merges)."""
    spec = copy.deepcopy(spec)
    todo = dofs or list(spec["damping"])
    for dof in todo:
        if dof not in spec["damping"]:
            raise FitError(f"the spec has no damping for {dof}")
        damping_merge.remerge(spec, dof, weights, method, floor_percent)
    specs.record_command(spec, command, [])
    return spec


