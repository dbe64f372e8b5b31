"""``validate``: a spec against free-running logs — fit % per DOF and window, and a gate.

The spec's model (:func:`auvmodel.pipeline.vehicle.plant.vehicle_from_spec`) replays the
logged τ (:mod:`auvmodel.pipeline.experiments.validation`); with ``per_source`` each damping
source of the spec is also validated alone (its DOF's nominal replaced by that source's
fit), so the user sees which source predicts the vehicle best.  The gate: every excited
DOF's fit ≥ ``min_fit`` [%].
"""
from __future__ import annotations

import copy
from dataclasses import dataclass

from auvmodel.pipeline.experiments.log_series import DEFAULT_WINDOW
from auvmodel.pipeline.experiments.validation import Validation, validate_series
from auvmodel.pipeline.experiments.commands import CommandOptions
from auvmodel.pipeline.stages.trajectory import log_inputs, read_series, segment_spans
from auvmodel.pipeline.vehicle.thrusters import thrusters_from_spec
from auvmodel.pipeline.vehicle.plant import vehicle_from_spec


@dataclass(frozen=True)
class ValidateOptions:
    """Settings of ``validate``."""
    horizon: float = 60.0                   # prediction windows [s]; 0: whole segments
    window: float = DEFAULT_WINDOW          # Savitzky–Golay window of the initial states [s]
    rate: float | None = None
    start: float | None = None
    stop: float | None = None
    format: str | None = None
    min_fit: float | None = None            # [%]
    per_source: bool = False
    topics: tuple[str, ...] | None = None   # ROLE=NAME for bag and telemetry-log readers
    time_offset: float = 0.0                # [s] the motion channels' lag behind τ
    segments: str | None = None             # "auto": steady thrust steps only
    commands: CommandOptions = CommandOptions()
    plot: str | None = None                 # PNG file or folder of the overlay plots


def _block(v: Validation) -> dict:
    return {"log": v.path, "horizon": v.horizon,
            "dofs": {d: {"fit_percent": f.fit, "nrmse": f.nrmse, "rmse": f.rmse,
                         **({"note": f.note} if f.note else {})} for d, f in v.dofs.items()},
            "windows": [{"t": list(span), "fit_percent": w}
                        for span, w in zip(v.spans, v.windows)],
            "min_fit_percent": v.min_fit}


def _source_specs(spec: dict) -> dict[str, dict]:
    """Per source name, the spec with that source's fit as the nominal of its DOFs."""
    out: dict[str, dict] = {}
    for dof, entry in (spec.get("damping") or {}).items():
        for name, src in (entry.get("sources") or {}).items():
            s = out.setdefault(name, copy.deepcopy(spec))
            sym = src["symmetric"]
            s["damping"][dof]["nominal"] = {"linear": sym["linear"],
                                            "quadratic": sym["quadratic"]}
    return out


def validate(spec: dict, paths: list[str], opts: ValidateOptions = ValidateOptions()) -> dict:
    """The validation report (a plain mapping): per log the fits, the gate's verdict and,
    with ``per_source``, the same per damping source."""
    series = read_series(paths, opts.format, opts.rate, opts.start, opts.stop,
                         opts.topics, thrusters_from_spec(spec), opts.commands,
                         opts.time_offset, opts.segments)
    v = vehicle_from_spec(spec)
    runs = [validate_series(v, s, opts.horizon, opts.window) for s in series]
    plots = []
    if opts.plot:
        from auvmodel.pipeline.experiments.validation_plot import plot_paths, plot_validation
        for s, r, target in zip(series, runs, plot_paths(opts.plot, paths)):
            plot_validation(s, r, target)
            plots.append(str(target))
    fits = [r.min_fit for r in runs if r.min_fit is not None]
    worst = min(fits) if fits else None
    report = {"auvmodel_validation": 1, "vehicle": spec.get("vehicle"),
              "fit": "100 (1 - |y - yhat| / |y - mean(y)|) per DOF (MATLAB compare)",
              "inputs": [i.record() for i in log_inputs(paths, opts.format)],
              "runs": [_block(r) for r in runs], "min_fit_percent": worst,
              "time_offset": opts.time_offset, "segments": segment_spans(series),
              "tau": ["from the thruster commands through the spec's actuators block"
                      if s.tau_from == "commands" else "as logged" for s in series]}
    if plots:
        report["plots"] = plots
    if opts.per_source:
        report["sources"] = {}
        for name, s in _source_specs(spec).items():
            vs = vehicle_from_spec(s)
            rs = [validate_series(vs, x, opts.horizon, opts.window) for x in series]
            report["sources"][name] = {
                "runs": [{"log": r.path, "dofs": {d: f.fit for d, f in r.dofs.items()
                                                  if f.fit is not None}} for r in rs],
                "min_fit_percent": min((r.min_fit for r in rs if r.min_fit is not None),
                                       default=None)}
        ranked = [(v["min_fit_percent"], n) for n, v in report["sources"].items()
                  if v["min_fit_percent"] is not None]
        # the source whose worst DOF fits best predicts the vehicle best
        report["best_source"] = max(ranked)[1] if ranked else None
    if opts.min_fit is not None:
        failed = [(r.path, d, f.fit) for r in runs for d, f in r.dofs.items()
                  if f.fit is not None and f.fit < opts.min_fit]
        report["gate"] = {"min_fit_percent": opts.min_fit, "passed": not failed,
                          "failed": [{"log": p, "dof": d, "fit_percent": f}
                                     for p, d, f in failed]}
    return report


def validation_text(report: dict) -> str:
    """A short table of the fits for stderr."""
    lines = []
    for run in report["runs"]:
        lines.append(f"{run['log']} (horizon {run['horizon']:g} s)")
        for dof, d in run["dofs"].items():
            f = d["fit_percent"]
            lines.append(f"  {dof:6s} " + (f"fit {f:6.2f} %  NRMSE {d['nrmse']:.4f}"
                                           if f is not None else d.get("note", "")))
    for name, s in (report.get("sources") or {}).items():
        f = s["min_fit_percent"]
        lines.append(f"source {name}: min fit " + ("-" if f is None else f"{f:.2f} %")
                     + (" (predicts best)" if name == report.get("best_source") else ""))
    for p in report.get("plots") or ():
        lines.append(f"plot: {p}")
    gate = report.get("gate")
    if gate:
        lines.append(f"gate fit >= {gate['min_fit_percent']:g} %: "
                     + ("passed" if gate["passed"] else "FAILED: " + ", ".join(
                         f"{g['dof']} {g['fit_percent']:.2f} %" for g in gate["failed"])))
    return "\n".join(lines) + "\n"
