"""Pool runs timed by camera → steady speed against thrust → an experiment damping source.

Seed 000 §4 drives CISCREA across a pool at known bollard thrust and times it between two
marks.  Speed U = distance / ((frame_end − frame_start) / fps); each mark crossing is known
to ±½ frame, so the interval has σ = 1/(√6·fps).  The point estimate is the same unweighted
NNLS fit as for CFD sweeps (at steady speed the thrust equals the damping force); the frame
quantisation (Monte Carlo over uniform ±½-frame crossing errors) and an optional relative
thrust uncertainty widen the coefficient intervals:
σ_total² = σ_fit² + σ_MC².  A known tether (cable) drag c·v|v| can be subtracted first.
"""
from __future__ import annotations

import math
import warnings
from dataclasses import dataclass

import numpy as np

from auvmodel.parsers.errors import AssumptionWarning, FitError
from auvmodel.parsers.records import DOFS, ROTATIONAL, CfdConventions
from auvmodel.parsers.thrust import ThrustTable
from auvmodel.parsers.timing import TimingLog, TimingRun

from auvmodel.pipeline.damping.fit import DampingFit, fit_sweep
from auvmodel.pipeline.damping.sweep import DragSweep, InputFile


# Speeds a vehicle in a test pool can reach.  Small ROVs and AUVs run at 0.1-2 m/s and
# the fastest survey AUVs at about 5 m/s, so 10 m/s is never a pool run: a distance in cm
# read as m (×100) or a time in frames read as seconds gives such speeds.  Likewise
# 2 turns a second (4π rad/s) for a rotation.  Below 1 mm/s (or 0.001 rad/s) a run is
# equally doubtful (m read as mm): warned, as a slow run can be real.
MAX_SPEED = {"translation": 10.0, "rotation": 4.0 * math.pi}    # [m/s], [rad/s]
MIN_SPEED = 1e-3


def check_speed(run: "PoolRun") -> None:
    """Refuse a run whose speed no vehicle reaches in a pool (module constants, why)."""
    rotational = run.dof in ROTATIONAL
    limit = MAX_SPEED["rotation" if rotational else "translation"]
    unit, dist = ("rad/s", "rad") if rotational else ("m/s", "m")
    src = run.source
    line = src.lines.get("distance", src.line)
    said = (f"distance {run.distance:g} {dist} in {run.elapsed:.4g} s gives "
            f"{run.speed:.4g} {unit}")
    if run.speed > limit:
        raise FitError(f"run '{run.run}': {said}, faster than any vehicle in a pool "
                       f"({limit:.3g} {unit})", src.path, line,
                       hint="check the units: write them in the header, e.g. 'distance (cm)' "
                            "or 't_start (ms)', and that frames are not given as seconds")
    if run.speed < MIN_SPEED:
        warnings.warn(f"{src.path}:{line}: run '{run.run}': {said}, slower than "
                      f"{MIN_SPEED:g} {unit}; check the units (distance in mm read as m?)",
                      AssumptionWarning, stacklevel=3)


@dataclass(frozen=True)
class PoolRun:
    run: str
    dof: str
    direction: int
    thrust: float             # [N | N·m] magnitude, after the thrust deduction when applied
    elapsed: float            # [s] between the marks
    sigma_elapsed: float      # [s] frame quantisation, 1/(√6·rate); 0 for logged seconds
    distance: float           # [m | rad]
    speed: float              # [m/s | rad/s] magnitude
    rate: float | None
    where: str
    source: TimingRun


def pool_runs(log: TimingLog, table: ThrustTable | None = None,
              apply_deduction: bool = False) -> list[PoolRun]:
    out = []
    factor = 1.0
    if apply_deduction and table is not None and table.thrust_deduction is not None:
        factor = 1.0 - table.thrust_deduction
    for r in log.runs:
        rate = r.rate if r.frame_start is not None else None
        sigma = 1.0 / (math.sqrt(6.0) * rate) if rate else 0.0
        out.append(PoolRun(r.run, r.dof, r.direction, r.thrust_value(table) * factor,
                           r.elapsed, sigma, r.distance, r.distance / r.elapsed, rate,
                           f"{r.path}:{r.line}", r))
        check_speed(out[-1])
    return out


def runs_sweep(runs: list[PoolRun], dof: str, source: str, log_path: str,
               tether_quadratic: float = 0.0, extra_inputs=()) -> DragSweep:
    """The runs of one DOF as a sweep: v = direction·U, R = direction·(T − tether)."""
    sel = [r for r in runs if r.dof == dof]
    if not sel:
        raise FitError(f"the log has no {dof} runs", log_path)
    v = np.array([r.direction * r.speed for r in sel])
    force = np.array([r.direction * r.thrust for r in sel])
    force = force - tether_quadratic * v * np.abs(v)
    conv = CfdConventions("body", "resisting", "FRD", None,
                          frozenset({"velocity", "force", "axes"}))
    return DragSweep(dof, source, "experiment", v, force, np.zeros_like(v),
                     tuple(r.where for r in sel), None, None, conv,
                     (InputFile.of(log_path, "timing-log"),) + tuple(extra_inputs), ())


def monte_carlo(runs: list[PoolRun], dof: str, model: str, draws: int = 2000,
                thrust_sigma: float = 0.0, tether_quadratic: float = 0.0,
                seed: int = 0) -> dict[int, np.ndarray]:
    """Per direction, (draws × 2) coefficients refitted with each mark crossing moved by a
    uniform ±½ frame and the thrust by a relative normal error ``thrust_sigma``."""
    from auvmodel.pipeline.damping.fit import fit_coefficients
    rng = np.random.default_rng(seed)
    sel = [r for r in runs if r.dof == dof]
    out = {}
    for direction in (+1, -1):
        rs = [r for r in sel if r.direction == direction]
        if not rs:
            continue
        base_dt = np.array([r.elapsed for r in rs])
        frames = np.array([1.0 / r.rate if r.rate else 0.0 for r in rs])
        dist = np.array([r.distance for r in rs])
        thrust = np.array([r.thrust for r in rs])
        coefs = np.empty((draws, 2))
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            for k in range(draws):
                jitter = (rng.uniform(-0.5, 0.5, len(rs)) - rng.uniform(-0.5, 0.5, len(rs)))
                dt = base_dt + jitter * frames
                u = dist / dt
                t = thrust * (1.0 + thrust_sigma * rng.standard_normal(len(rs)))
                coefs[k] = fit_coefficients(u, t - tether_quadratic * u * u, model)
        out[direction] = coefs
    return out


def widen(fit: DampingFit, mc: dict[int, np.ndarray]) -> dict:
    """Intervals with the timing uncertainty added in quadrature to the fit's."""
    from scipy import special
    out = {}
    for d in fit.directions:
        key = "positive" if d.direction > 0 else "negative"
        draws = mc.get(d.direction)
        entry = {}
        for k, term in enumerate(("linear", "quadratic")):
            c = getattr(d, term)
            if c.state != "fitted" or draws is None:
                continue
            sd_mc = float(np.std(draws[:, k], ddof=1))
            dof = max(d.n_points - d.p, 1)
            t = float(special.stdtrit(dof, 0.975))
            se = math.hypot(c.stderr or 0.0, sd_mc)
            entry[term] = {"stderr_fit": c.stderr, "stderr_timing": sd_mc, "stderr": se,
                           "ci95": [c.value - t * se, c.value + t * se],
                           "mc95": [float(np.percentile(draws[:, k], 2.5)),
                                    float(np.percentile(draws[:, k], 97.5))]}
        out[key] = entry
    return out


def fit_runs(runs: list[PoolRun], dof: str, source: str, log_path: str, model: str = "both",
             draws: int = 2000, thrust_sigma: float = 0.0, tether_quadratic: float = 0.0,
             extra_inputs=()) -> tuple[DragSweep, DampingFit, dict]:
    sweep = runs_sweep(runs, dof, source, log_path, tether_quadratic, extra_inputs)
    fit = fit_sweep(sweep, model)
    mc = monte_carlo(runs, dof, model, draws, thrust_sigma, tether_quadratic)
    if not any(r.rate for r in runs if r.dof == dof) and thrust_sigma == 0:
        warnings.warn(f"{dof}: the runs are timed in seconds with no frame rate: no timing "
                      "uncertainty is added", AssumptionWarning, stacklevel=2)
    return sweep, fit, widen(fit, mc)


def dofs_of(runs: list[PoolRun]) -> list[str]:
    present = {r.dof for r in runs}
    return [d for d in DOFS if d in present]


__all__ = ["PoolRun", "pool_runs", "runs_sweep", "fit_runs", "monte_carlo", "widen",
           "dofs_of"]
