"""An uncertainty study of one vehicle: sample its intervals, propagate, rank the causes.

Rows evaluated (every row is one vehicle; all rows go through
:func:`~auvmodel.pipeline.control.propagation.run_rows` together):

* the nominal;
* the corners of ``linearize`` — each DOF's damping terms at both ends together (D_LA + δ's
  ends for a compensated DOF), everything else nominal — so the bands reach the worst cases
  a robust design is checked against (up to 64 corners);
* ``samples`` rows of a Latin hypercube or Sobol design over every interval (uniform);
  percentiles are taken over these alone (corners are not random draws), envelopes over all;
* one-at-a-time swings (each parameter at its two ends, the others nominal) for the tornado
  chart;
* with ``sensitivity_samples`` = N > 0, the N(D + 2) rows of Saltelli's scheme
  (:mod:`auvmodel.pipeline.control.sobol`), and for the parameters of largest total index
  the sampled rows again with that one interval halved about its nominal (the same unit
  samples: common random numbers), which gives the "measure next" list: how much each
  output's 5–95 % spread shrinks if that coefficient were known twice as well.
"""
from __future__ import annotations

from dataclasses import dataclass, field, replace

import numpy as np

from auvmodel.pipeline.core.progress import Task
from auvmodel.pipeline.vehicle.plant import Vehicle
from auvmodel.pipeline.vehicle.uncertain import ParameterSet
from auvmodel.pipeline.control import sobol
from auvmodel.pipeline.control.propagation import Manoeuvre, run_rows, summary, unit_of
from auvmodel.pipeline.control.sampling import grouped_corners, sobol_pair, unit_samples

SCALAR_SKIP = ("finite", "pitched_over", "t", "w")


@dataclass(frozen=True)
class StudyOptions:
    """Settings of an uncertainty study (none of them is a result)."""
    samples: int = 1000
    design: str = "lhs"
    seed: int = 0
    corners: bool = True
    sensitivity_samples: int = 0
    measure_next: int = 5                  # parameters re-evaluated with a halved interval
    chunk: int = 2000
    scheduler: object = None
    progress: object = None                # a pipeline.core.progress reporter, or None


@dataclass(frozen=True, eq=False)
class StudyResult:
    pset: ParameterSet
    manoeuvre: Manoeuvre
    options: StudyOptions
    nominal: dict                          # outputs of the nominal row
    samples: dict                          # outputs of the sampled rows
    corners: dict | None
    corner_values: np.ndarray | None
    swings: dict                           # parameter → (outputs at low, at high)
    sensitivity: dict | None               # output → Indices
    measure_next: list = field(default_factory=list)
    n_evaluations: int = 0

    @property
    def outputs(self) -> list[str]:
        return [k for k, v in self.samples.items()
                if k not in SCALAR_SKIP and np.ndim(v) == 1 and not k.endswith(".settled")]


def _unit_nominal(pset: ParameterSet) -> np.ndarray:
    with np.errstate(invalid="ignore", divide="ignore"):
        return np.nan_to_num((pset.nominal - pset.low) / (pset.high - pset.low), nan=0.5)


def corner_groups(pset: ParameterSet) -> list[list[int]]:
    """One group per DOF: its damping terms, or its δ when compensated (linearize's box)."""
    groups: dict[str, list[int]] = {}
    for i, name in enumerate(pset.names):
        parts = name.split(".")
        if parts[0] == "damping" and parts[1] not in pset.compensated:
            groups.setdefault(parts[1], []).append(i)
        elif parts[0] == "compensator":
            groups.setdefault(parts[1], []).append(i)
    return list(groups.values())


def run_study(vehicle: Vehicle, pset: ParameterSet, man: Manoeuvre,
              opts: StudyOptions) -> StudyResult:
    """The study of the module docstring."""
    d = len(pset.parameters)
    u0 = _unit_nominal(pset)
    unit = unit_samples(opts.design, d, opts.samples, opts.seed)
    corners = None
    groups = corner_groups(pset)
    if opts.corners and groups and 2 ** len(groups) <= 64:
        corners = grouped_corners(groups, d)
        corners = np.where(np.isnan(corners), u0, corners)
    swing = []
    for i in range(d):
        for end in (0.0, 1.0):
            row = u0.copy()
            row[i] = end
            swing.append(row)
    blocks = [u0[None], unit, *( [corners] if corners is not None else []),
              np.array(swing).reshape(-1, d)]
    rows = np.concatenate(blocks)
    sobol_rows = opts.sensitivity_samples * (d + 2) if opts.sensitivity_samples > 0 and d else 0
    next_rows = min(opts.measure_next, d) * len(unit) if sobol_rows else 0
    tracker = Task(opts.progress, "sampling", total=len(rows) + sobol_rows + next_rows)
    series_run = run_rows(vehicle, pset, pset.scale(rows), man, opts.chunk, opts.scheduler,
                          tracker)
    n_eval = len(rows)
    cut = np.cumsum([len(b) for b in blocks])
    part = lambda s, e: {k: (v if k in ("t", "w") else v[s:e])  # noqa: E731
                         for k, v in series_run.items()}
    nominal = part(0, 1)
    samples = part(1, cut[1])
    corner_out = part(cut[1], cut[2]) if corners is not None else None
    sw_start = cut[2] if corners is not None else cut[1]
    sw = part(sw_start, cut[-1])
    swings = {name: ({k: v[2 * i] for k, v in sw.items() if np.ndim(v) == 1},
                     {k: v[2 * i + 1] for k, v in sw.items() if np.ndim(v) == 1})
              for i, name in enumerate(pset.names)}
    sens, ranked = None, []
    if opts.sensitivity_samples > 0 and d > 0:
        scalar = replace(man, series=False)
        a, b = sobol_pair(d, opts.sensitivity_samples, opts.seed + 1)
        y = run_rows(vehicle, pset, pset.scale(sobol.saltelli_design(a, b)), scalar,
                     opts.chunk, opts.scheduler, tracker)
        n_eval += len(a) * (d + 2)
        # outputs that are undefined for every row (a bandwidth of an integrator) or never
        # vary (a loop stable everywhere) have no variance to share out
        names = [k for k in y if k not in SCALAR_SKIP and not k.endswith(".settled")
                 and np.isfinite(y[k]).any() and np.nanstd(y[k]) > 0]
        # the few undefined rows of an output (no crossover) take its mean: stated in README
        sens = {k: sobol.sobol_indices(np.where(np.isfinite(y[k]), y[k],
                                                np.nanmean(y[k][np.isfinite(y[k])])), d,
                                       seed=opts.seed) for k in names}
        ranked, extra = _measure_next(vehicle, pset, scalar, opts, unit, samples, sens, tracker)
        n_eval += extra
    tracker.finish(f"{n_eval} evaluations")
    return StudyResult(pset, man, opts, nominal, samples, corner_out,
                       None if corners is None else pset.scale(corners), swings, sens,
                       ranked, n_eval)


def _spread(x: np.ndarray) -> float:
    ok = x[np.isfinite(x)]
    return float(np.subtract(*np.percentile(ok, [95, 5]))) if ok.size else float("nan")


def _measure_next(vehicle, pset, man, opts, unit, samples, sens, tracker=None):
    """For the parameters of largest total index: each output's 5-95 % spread with that
    interval halved about its nominal, on the same unit samples."""
    outputs = [k for k in sens if not k.endswith(".stable")]
    if not outputs or opts.measure_next <= 0:
        return [], 0
    st = np.array([np.clip(sens[k].st, 0, None) for k in outputs])        # (outputs, D)
    top = list(np.argsort(-st.max(axis=0))[:opts.measure_next])
    rows = []
    for i in top:
        narrow = pset.narrowed(pset.names[i])
        y = run_rows(vehicle, narrow, narrow.scale(unit), man, opts.chunk, opts.scheduler,
                     tracker)
        for k in outputs:
            before, after = _spread(samples[k]), _spread(y[k])
            if before > 0 and np.isfinite(after):
                rows.append({"parameter": pset.names[i], "output": k, "unit": unit_of(k),
                             "spread": before, "spread_halved": after,
                             "reduction_percent": 100.0 * (1.0 - after / before),
                             "total_index": float(sens[k].st[i])})
    rows.sort(key=lambda r: -r["reduction_percent"])
    return rows, len(top) * len(unit)


def statistics(res: StudyResult) -> dict:
    """Per output: the summary over the sampled rows, the nominal, the envelope over every
    row (nominal, corners, samples) and, for PID loops, the stable fraction."""
    out = {}
    for k in res.outputs:
        s = summary(res.samples[k], res.nominal[k][0])
        every = [res.samples[k], res.nominal[k]] + ([res.corners[k]] if res.corners else [])
        allv = np.concatenate(every)
        ok = allv[np.isfinite(allv)]
        if ok.size:
            s["envelope"] = [float(ok.min()), float(ok.max())]
        s["unit"] = unit_of(k)
        fin = res.samples[k][np.isfinite(res.samples[k])]
        if k.endswith(".phase_margin") and fin.size:     # the worst sample: least margin
            s["worst"] = float(fin.min())
        if k.endswith(".gain_margin_db") and fin.size:   # closest to 0 dB, either side
            s["worst"] = float(fin[np.argmin(np.abs(fin))])
        if k.endswith(".stable"):
            s = {"stable_fraction": float(np.mean(res.samples[k])),
                 "nominal": bool(res.nominal[k][0]), "unit": "-",
                 "corners_stable": None if res.corners is None
                 else float(np.mean(res.corners[k]))}
        out[k] = s
    return out


def sensitivity_block(res: StudyResult, top: int = 8) -> dict | None:
    """The indices (largest total first, ``top`` per output) in plain form for the report."""
    if not res.sensitivity:
        return None
    block = {"method": sobol.METHOD, "base_samples": res.options.sensitivity_samples,
             "model_runs": res.options.sensitivity_samples * (len(res.pset.names) + 2),
             "outputs": {}}
    for k, ind in res.sensitivity.items():
        order = np.argsort(-ind.st)[:top]
        block["outputs"][k] = [{"parameter": res.pset.names[i], "S1": float(ind.s1[i]),
                                "S1_ci95": [float(x) for x in ind.s1_ci[i]],
                                "ST": float(ind.st[i]),
                                "ST_ci95": [float(x) for x in ind.st_ci[i]]} for i in order]
    return block
