"""``experiment trajectory``: free-running logs → identified damping sources in the spec.

Each log is read (registry family ``trajectory-log``), its thruster commands turned into τ
through the spec's thruster block when it has no τ
(:mod:`auvmodel.pipeline.experiments.commands`), its motion channels moved back by a fixed
``time_offset`` if one is given, resampled on one grid
(:mod:`auvmodel.pipeline.experiments.log_series`), cut to ``start``/``stop`` and, with
``segments="auto"``, to its steady thrust steps (:mod:`auvmodel.pipeline.experiments.
segments`); all logs are identified together
(:mod:`auvmodel.pipeline.experiments.identification`).  Every DOF whose
D_L and D_Q are both identifiable becomes a damping source (kind ``experiment``), with its
95 % intervals, the identified (M_RB + M_A)_ii, both steps' estimates and the inputs'
sha256; the DOF is then re-merged with its other sources.  A DOF that is not identifiable is
reported and warned about, and never written as a number.
"""
from __future__ import annotations

import os
from dataclasses import dataclass, replace

from auvmodel.parsers import registry
from auvmodel.parsers.errors import FitError

from auvmodel.pipeline.core.progress import Task
from auvmodel.pipeline.core.provenance import InputFile, folder_sha256
from auvmodel.pipeline.experiments.identification import (TERMS, Z95, Coefficient,
                                                          Identification, IdentifyOptions,
                                                          identify)
from auvmodel.pipeline.experiments.commands import CommandOptions, tau_from_commands
from auvmodel.pipeline.experiments.log_series import (SG_ORDER, resample, select,
                                                      shift_motion, with_segments)
from auvmodel.pipeline.experiments.segments import spans, steady_segments
from auvmodel.pipeline.vehicle.thrusters import thrusters_from_spec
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
    topics: tuple[str, ...] | None = None   # ROLE=NAME for bag and telemetry-log readers
    time_offset: float | str = "auto"       # "auto": estimated per sensor clock; or [s]
    segments: str | None = None             # "auto": steady thrust steps only
    commands: CommandOptions = CommandOptions()
    progress: object = None                 # a pipeline.core.progress reporter


def log_format(path: str, fmt: str | None = None) -> str:
    """The format a log is read as: the named one, ``ros2-bag`` for a folder (a bag folder
    with its metadata.yaml), else the one detected from the file."""
    if fmt:
        return fmt
    if os.path.isdir(path):
        return "ros2-bag"
    return registry.detect(path, FAMILY).name


def log_inputs(paths: list[str], fmt: str | None = None) -> list[InputFile]:
    """Provenance of the logs; a bag folder is hashed over its files (names and bytes)."""
    out = []
    for p in paths:
        if not os.path.isdir(p):
            out.append(InputFile.of(p, log_format(p, fmt)))
            continue
        out.append(InputFile(str(p), folder_sha256(p), log_format(p, fmt)))
    return out


def read_series(paths: list[str], fmt: str | None = None, rate: float | None = None,
                start: float | None = None, stop: float | None = None,
                topics=None, thrusters=None, commands: CommandOptions = CommandOptions(),
                time_offset: float = 0.0, segments: str | None = None) -> list:
    """Each log read and put on its grid (``start``/``stop`` select a time span [s]).
    ``topics`` (``ROLE=NAME`` strings) go to the bag and telemetry-log readers; a log with
    thruster commands and no τ gets τ through ``thrusters`` (:mod:`commands`); the motion
    channels are moved back by ``time_offset`` [s]; ``segments="auto"`` keeps the steady
    thrust steps (:mod:`segments`)."""
    out = []
    for p in paths:
        log = registry.read(p, log_format(p, fmt), families=FAMILY, topics=topics or None)
        with_tau = tau_from_commands(log, thrusters, commands)
        s = resample(shift_motion(with_tau, float(time_offset)), rate)
        if with_tau is not log:
            s = replace(s, tau_from="commands")
        if start is not None or stop is not None:
            s = select(s, start, stop)
        if segments == "auto":
            s = with_segments(s, steady_segments(s))
        elif segments is not None:
            raise FitError(f"--segments {segments!r}: not a segment rule", hint="auto")
        out.append(s)
    return out


def segment_spans(series: list) -> list[dict]:
    """Per log, the segments used [s from the start of the log's grid]."""
    return [{"log": s.path, "segments": spans(s, s.segments)} for s in series]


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
                           f"(Levenberg-Marquardt) over {ident.n_windows} windows of "
                           f"{opts.identify.oe_window:g} s, each window's initial velocity "
                           "and each sensor clock's time offset estimated with the "
                           "coefficients" if ident.output_error is not None
                           else "equation error on Savitzky-Golay derivatives (order "
                                f"{SG_ORDER}, window {ident.window:g} s)"),
                "model": "m ν̇ + C(ν)ν + D_L ν + D_Q |ν|ν + g(η) = τ, diagonal M, g of the "
                         "restoring terms below",
                "restoring": {n: _coef(c) for n, c in ident.restoring.items()},
                "restoring_held": list(ident.held),
                "time_offset": ("estimated per sensor clock" if opts.time_offset == "auto"
                                else f"{float(opts.time_offset):g} s, fixed (motion channels "
                                     "moved back by it)"),
                "time_offsets": [{"channels": list(o.channels), "offset": o.value,
                                  "stderr": o.stderr} for o in ident.offsets],
                "segments": [{"log": p, "t": [list(x) for x in segs]}
                             for p, segs in ident.segments],
                "inertia": _coef(r.inertia), "linear": _coef(r.linear),
                "quadratic": _coef(r.quadratic), "corr_linear_quadratic": r.correlation,
                "residual_rms": r.rms, "residual_autocorrelation_factor": r.kappa,
                "condition_number": ident.condition_number, "estimates": steps,
                "n_samples": ident.n_samples, "duration": ident.duration},
            "inputs": [i.record() for i in inputs]}
        out.append(SourceResult(dof, opts.source, block, ()))
    return out


def experiment_trajectory(paths: list[str], spec: dict | None, command: str,
                          opts: TrajectoryOptions = TrajectoryOptions(),
                          thrusters_from: dict | None = None
                          ) -> tuple[dict, Identification]:
    """Identify the logs and put the identifiable DOFs into ``spec`` (module docstring).
    Logged commands reach τ through the actuators block of ``thrusters_from`` (default:
    ``spec``'s).

    Raises
    ------
    FitError : no DOF's damping is identifiable from the logs.
    """
    fixed = opts.time_offset != "auto"
    names = paths[0] if len(paths) == 1 else f"{len(paths)} logs"
    with Task(opts.progress, f"identifying from {names}") as step:
        series = read_series(paths, opts.format, opts.rate, opts.start, opts.stop, opts.topics,
                             thrusters_from_spec(thrusters_from or spec or {}), opts.commands,
                             float(opts.time_offset) if fixed else 0.0, opts.segments)
        step.advance(note=f"read {sum(s.t.size for s in series)} samples")
        ident = identify(series, replace(opts.identify, estimate_offsets=not fixed),
                         tick=lambda note: step.advance(note=note))
    inputs = log_inputs(paths, opts.format)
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
    for n, c in ident.restoring.items():
        lines.append(f"restoring {n}: {c.value:.5g}  95% [{c.ci95[0]:.5g}, {c.ci95[1]:.5g}]")
    for why in ident.held:
        lines.append(f"restoring {why}")
    for o in ident.offsets:
        lines.append(f"time offset of {' '.join(o.channels)}: {1e3 * o.value:.2f} ms "
                     f"+- {1e3 * Z95 * o.stderr:.2f} ms (95 %) after tau")
    for path, segs in ident.segments:
        lines.append(f"segments of {path}: " + ", ".join(f"{a:.1f}-{b:.1f} s"
                                                         for a, b in segs))
    return "\n".join(lines) + "\n"
