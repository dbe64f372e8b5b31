"""``experiment trajectory``: free-running logs → identified damping sources in the spec.

Each log is read (registry family ``trajectory-log``), resampled on one grid
(:mod:`auvmodel.pipeline.experiments.log_series`), cut to ``start``/``stop``, and all logs are
identified together (:mod:`auvmodel.pipeline.experiments.identification`).  Every DOF whose
D_L and D_Q are both identifiable becomes a damping source (kind ``experiment``), with its
95 % intervals, the identified (M_RB + M_A)_ii, both steps' estimates and the inputs'
sha256; the DOF is then re-merged with its other sources.  A DOF that is not identifiable is
reported and warned about, and never written as a number.
"""
from __future__ import annotations

from dataclasses import dataclass

from auvmodel.parsers import registry
from auvmodel.parsers.errors import FitError

from auvmodel.pipeline.core.provenance import InputFile
from auvmodel.pipeline.experiments.identification import (TERMS, Coefficient, Identification,
                                                          IdentifyOptions, identify)
from auvmodel.pipeline.experiments.log_series import SG_ORDER, resample, select
from auvmodel.pipeline.stages.fit_damping import SourceResult, update_spec

OWNER = "experiment"
FAMILY = ("trajectory-log",)


@dataclass(frozen=True)
class TrajectoryOptions:
    """Settings of ``experiment trajectory``."""
    source: str = "trajectory"
    format: str | None = None
    rate: float | None = None               # grid rate [Hz]; default: fastest velocity
    start: float | None = None              # [s] from the start of each log
    stop: float | None = None
    identify: IdentifyOptions = IdentifyOptions()


def read_series(paths: list[str], fmt: str | None = None, rate: float | None = None,
                start: float | None = None, stop: float | None = None) -> list:
    """Each log read and put on its grid (``start``/``stop`` select a time span [s])."""
    out = []
    for p in paths:
        log = registry.read(p, fmt, families=FAMILY)
        s = resample(log, rate)
        if start is not None or stop is not None:
            s = select(s, start, stop)
        out.append(s)
    return out


def _coef(c: Coefficient) -> dict:
    if c.status != "identified":
        return {"value": None, "state": c.status, "reason": c.reason}
    return {"value": c.value, "state": c.status, "stderr": c.stderr, "ci95": list(c.ci95)}


def source_blocks(ident: Identification, inputs: list[InputFile], opts: TrajectoryOptions
                  ) -> list[SourceResult]:
    """One damping source per DOF whose damping is identifiable."""
    out = []
    for dof, r in ident.dofs.items():
        if not r.damping_identified:
            continue
        k = {n: i for i, n in enumerate(ident.names)}
        steps = {"equation_error": {t: float(ident.equation_error[k[f"{dof}.{t}"]])
                                    for t in TERMS}}
        if ident.output_error is not None:
            steps["output_error"] = {t: float(ident.output_error[k[f"{dof}.{t}"]])
                                     for t in TERMS}
        block = {
            "kind": "experiment", "code": "trajectory", "rho": None, "model": "both",
            "symmetric": {"linear": r.linear.value, "quadratic": r.quadratic.value,
                          "half_difference": [0.0, 0.0], "speed_range": list(r.speed_range),
                          "ci95": {"linear": list(r.linear.ci95),
                                   "quadratic": list(r.quadratic.ci95)}},
            "identification": {
                "method": ("equation error on Savitzky-Golay derivatives (order "
                           f"{SG_ORDER}, window {ident.window:g} s), then output error "
                           "(scipy least_squares) over windows of "
                           f"{opts.identify.oe_window:g} s" if ident.output_error is not None
                           else "equation error on Savitzky-Golay derivatives (order "
                                f"{SG_ORDER}, window {ident.window:g} s)"),
                "model": "m ν̇ + C(ν)ν + D_L ν + D_Q |ν|ν = τ, diagonal M, no restoring",
                "inertia": _coef(r.inertia), "linear": _coef(r.linear),
                "quadratic": _coef(r.quadratic), "corr_linear_quadratic": r.correlation,
                "residual_rms": r.rms, "residual_autocorrelation_factor": r.kappa,
                "condition_number": ident.condition_number, "estimates": steps,
                "n_samples": ident.n_samples, "duration": ident.duration},
            "inputs": [i.record() for i in inputs]}
        out.append(SourceResult(dof, opts.source, block, ()))
    return out


def experiment_trajectory(paths: list[str], spec: dict | None, command: str,
                          opts: TrajectoryOptions = TrajectoryOptions()
                          ) -> tuple[dict, Identification]:
    """Identify the logs and put the identifiable DOFs into ``spec`` (module docstring).

    Raises
    ------
    FitError : no DOF's damping is identifiable from the logs.
    """
    series = read_series(paths, opts.format, opts.rate, opts.start, opts.stop)
    ident = identify(series, opts.identify)
    inputs = [InputFile.of(p, s_fmt) for p, s_fmt in
              ((p, registry.detect(p, FAMILY).name if opts.format is None else opts.format)
               for p in paths)]
    results = source_blocks(ident, inputs, opts)
    if not results:
        raise FitError(f"{paths[0]}: no DOF's damping is identifiable from the log",
                       hint="excite the DOFs over a wider speed range (see the warnings)")
    spec = update_spec(spec, results, command, owner=OWNER)
    return spec, ident


def identification_report(ident: Identification) -> str:
    """The identified coefficients as text, with intervals or the reason they are absent."""
    lines = [f"{ident.n_samples} samples, {ident.duration:.1f} s; condition number "
             f"{ident.condition_number:.3g}"]
    for dof, r in ident.dofs.items():
        for term in TERMS:
            c = getattr(r, term)
            if c.status == "identified":
                lines.append(f"{dof:6s} {term:9s} {c.value:12.5g}  95% [{c.ci95[0]:.5g}, "
                             f"{c.ci95[1]:.5g}]")
            else:
                lines.append(f"{dof:6s} {term:9s} not identifiable: {c.reason}")
    for dof, why in ident.idle.items():
        lines.append(f"{dof:6s} not identifiable: {why}")
    return "\n".join(lines) + "\n"
