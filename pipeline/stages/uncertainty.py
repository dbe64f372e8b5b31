"""``uncertainty``: a spec's intervals → sampled responses, bands, margins, sensitivity.

The adapter of :mod:`auvmodel.pipeline.control.uncertainty_study`: it reads the spec (every
interval, :func:`~auvmodel.pipeline.vehicle.uncertain.parameters_from_spec`), builds the
manoeuvre (thrust steps, PID loops), runs the study and gives back one plain document (for
YAML or JSON), the plots and a short text for the terminal.  The spec is not changed.
"""
from __future__ import annotations

import warnings
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from auvmodel.parsers.errors import AssumptionWarning, AuvModelError
from auvmodel.parsers.records import DOFS

from auvmodel.pipeline.vehicle.ensemble import free_dofs
from auvmodel.pipeline.vehicle.plant import vehicle_from_spec
from auvmodel.pipeline.vehicle.uncertain import parameters_from_spec
from auvmodel.pipeline.control.frequency import Pid
from auvmodel.pipeline.control.propagation import Manoeuvre, default_steps, parse_pid
from auvmodel.pipeline.control.uncertainty_study import (StudyOptions, run_study,
                                                         sensitivity_block, statistics)


@dataclass(frozen=True)
class UncertaintyOptions:
    """Settings of ``auvmodel uncertainty`` (and of a manifest's ``uncertainty`` section)."""
    samples: int = 1000
    design: str = "lhs"
    seed: int = 0
    corners: bool = True
    duration: float = 10.0
    dt: float = 0.01
    steps: dict = field(default_factory=dict)          # dof → thrust; empty: default steps
    pid: dict = field(default_factory=dict)            # dof → "KP,KI,KD[,TF]" or Pid
    nu0: tuple = (0.0,) * 6
    sensitivity_samples: int = 0
    measure_next: int = 5
    added_mass: str = "all"
    compensate: bool = True
    scheduler: object = None
    chunk: int = 2000
    progress: object = None            # a pipeline.core.progress reporter (the sampling)


def _pid(value) -> Pid:
    if isinstance(value, Pid):
        return value
    if isinstance(value, (list, tuple)):
        return Pid(*map(float, value))
    return parse_pid(str(value))


def run(spec: dict, opts: UncertaintyOptions):
    """The study of ``spec``: (document, StudyResult)."""
    if opts.samples < 2:
        raise AuvModelError("an uncertainty study needs at least 2 samples",
                            hint="give --samples N (1000 is a good start)")
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        v = vehicle_from_spec(spec)
    pset = parameters_from_spec(spec, v, opts.added_mass)
    steps = dict(opts.steps) or default_steps(spec, v, opts.compensate)
    unknown = [d for d in list(steps) + list(opts.pid) if d not in DOFS]
    if unknown:
        raise AuvModelError(f"unknown DOF {unknown[0]!r}", hint=f"use one of {', '.join(DOFS)}")
    free = free_dofs(v)
    held = [d for d, f in zip(DOFS, free) if not f]
    bode = tuple(d for d in DOFS if d in steps or d in opts.pid)
    man = Manoeuvre(steps, opts.duration, opts.dt, tuple(opts.nu0),
                    {d: _pid(p) for d, p in opts.pid.items()}, opts.compensate,
                    bode_dofs=bode, series=True)
    res = run_study(v, pset, man, StudyOptions(opts.samples, opts.design, opts.seed,
                                               opts.corners, opts.sensitivity_samples,
                                               opts.measure_next, opts.chunk, opts.scheduler,
                                               progress=opts.progress))
    stats = statistics(res)
    failed = int(np.sum(res.samples["finite"] == 0))
    pitched = int(np.sum(res.samples["pitched_over"] > 0))
    if pitched or res.nominal["pitched_over"][0] > 0:
        # Euler angles are singular at θ = ±90°: such runs are wrong, so they are dropped
        who = f"{pitched} of {opts.samples} samples" + (
            " and the nominal vehicle" if res.nominal["pitched_over"][0] > 0 else "")
        message = (f"{who} pitched through ±90° in the step responses, where Euler angles "
                   "are singular: those runs are dropped (counted as failed); give smaller "
                   "--step thrusts or a shorter --duration")
        warnings.warn(message, AssumptionWarning, stacklevel=2)
        caught.append(warnings.WarningMessage(message, AssumptionWarning, __file__, 0))
    doc = {
        "auvmodel_uncertainty": 1,
        "vehicle": spec.get("vehicle"),
        "convention": "outputs of the nonlinear 6-DOF model (steps from rest) and of its "
                      "linearisation at nu0; SI units; every interval sampled uniformly",
        "design": {"kind": opts.design, "samples": opts.samples, "seed": opts.seed,
                   "corners": 0 if res.corners is None else len(res.corner_values),
                   "percentiles_over": "the sampled rows (corners are not random draws)",
                   "envelope_over": "every row: nominal, corners, samples",
                   "model_runs": res.n_evaluations, "failed_samples": failed,
                   "pitched_over_samples": pitched},
        "parameters": [p.as_block() for p in pset.parameters],
        "exact": [{"quantity": q, "why": why} for q, why in pset.exact],
        "held_dofs": {d: "no damping and no restoring in the spec: held at zero in the "
                         "simulations" for d in held},
        "manoeuvre": {"steps": {d: float(t) for d, t in steps.items()},
                      "duration": opts.duration, "dt": opts.dt,
                      "integrator": "fixed-step RK4 over the array of vehicles",
                      "compensated": list(v.compensators) if opts.compensate else [],
                      "nu0": list(map(float, opts.nu0)),
                      "pid": {d: {"kp": p.kp, "ki": p.ki, "kd": p.kd, "tf": p.tf}
                              for d, p in man.pid.items()}},
        "outputs": stats,
        "sensitivity": sensitivity_block(res),
        "measure_next": res.measure_next[:12],
        "assumptions": [str(w.message) for w in caught],
    }
    return doc, res


def write_plots(res, prefix: str | Path) -> list[str]:
    """``<prefix>_responses.png``, ``_bode.png`` and ``_tornado.png``."""
    from auvmodel.pipeline.control.uncertainty_plot import plot_bode, plot_responses, plot_tornado
    prefix = str(prefix)
    files = []
    if res.manoeuvre.steps:
        plot_responses(res, prefix + "_responses.png")
        files.append(prefix + "_responses.png")
    if res.manoeuvre.bode_dofs:
        plot_bode(res, prefix + "_bode.png")
        files.append(prefix + "_bode.png")
    if res.pset.parameters:
        plot_tornado(res, prefix + "_tornado.png")
        files.append(prefix + "_tornado.png")
    return files


def _g(x) -> str:
    return "-" if x is None else f"{x:.4g}"


def text_report(doc: dict) -> str:
    """What the terminal shows: the design, each output's percentiles, the loops, the list."""
    d = doc["design"]
    lines = [f"{doc['vehicle'] or 'vehicle'}: {d['samples']} samples ({d['kind']}, seed "
             f"{d['seed']}) + {d['corners']} corners over {len(doc['parameters'])} intervals; "
             f"{d['model_runs']} model runs, {d['failed_samples']} failed"]
    for q in doc["exact"]:
        lines.append(f"  exact: {q['quantity']} ({q['why']})")
    for dof, why in doc["held_dofs"].items():
        lines.append(f"  held: {dof} ({why})")
    lines.append(f"  {'output':32s} {'nominal':>10s} {'p5':>10s} {'p50':>10s} {'p95':>10s}"
                 f" {'min':>10s} {'max':>10s}  unit")
    for name, s in doc["outputs"].items():
        if "stable_fraction" in s:
            lines.append(f"  {name:32s} stable in {100 * s['stable_fraction']:.1f} % of the "
                         "samples" + ("" if s["corners_stable"] is None else
                                      f", {100 * s['corners_stable']:.0f} % of the corners"))
            continue
        env = s.get("envelope") or [None, None]
        lines.append(f"  {name:32s} {_g(s['nominal']):>10s} {_g(s.get('p5')):>10s} "
                     f"{_g(s.get('p50')):>10s} {_g(s.get('p95')):>10s} {_g(env[0]):>10s} "
                     f"{_g(env[1]):>10s}  {s['unit']}"
                     + (f"  (worst sample {_g(s['worst'])})" if "worst" in s else ""))
    if doc["measure_next"]:
        lines.append("  measure next (interval halved about its nominal → 5-95 % spread):")
        for r in doc["measure_next"][:8]:
            lines.append(f"    {r['parameter']:28s} {r['output']:26s} "
                         f"-{r['reduction_percent']:.0f} % ({_g(r['spread'])} → "
                         f"{_g(r['spread_halved'])} {r['unit']})")
    return "\n".join(lines) + "\n"
