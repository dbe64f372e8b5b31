"""Free-decay results over runs (seed 002 §IV): per-amplitude groups, the all-run mean and
its trend with KC, similitude scale-up to full size, and seed 002 Table 9.

One run's analysis is :mod:`auvmodel.pipeline.experiments.decay`.  Runs are grouped by the
speed (or amplitude) they reached within a relative tolerance; the nominal added mass is the
all-run mean, or with ``select="lowest-error"`` seed 002's rule (the group of lowest mean
RMS, Tables 8a–d), which hides the amplitude dependence and warns.

Seed 002 Table 9 (:func:`seed002_table9`): the paper prints R = 3.33 but its numbers use
R = 10/3, and it scaled the yaw added inertia with R³ where its own Table 7 (eq. 14) gives
R⁵: with R⁵ the yaw difference is about 30 %, not 677 %.
"""
from __future__ import annotations

import math
import warnings
from dataclasses import dataclass, field
from typing import Literal, Sequence

import numpy as np
from scipy import special

from auvmodel.parsers.errors import FitError
from auvmodel.parsers.records import DOFS, ROTATIONAL

from auvmodel.pipeline.core.provenance import display_path
from auvmodel.pipeline.experiments.decay import G_STANDARD, DecayRun, finite_or_none, rig_units
from auvmodel.pipeline.experiments.decay_fit import DecayWarning
from auvmodel.pipeline.vehicle.matrix_checks import scale as similitude_scale

Select = Literal["all", "lowest-error"]


@dataclass(frozen=True)
class RunValues:
    """What the run summary needs of one run (a DecayRun, or a published table row)."""
    added_mass: float
    rms: float
    group_value: float                       # speed or amplitude the runs are grouped by
    kc: float | None = None
    label: str = ""


def _groups(values: Sequence[float], tolerance: float) -> list[list[int]]:
    order = np.argsort(values)
    groups: list[list[int]] = []
    for k in order:
        if groups and abs(values[k] - values[groups[-1][0]]) <= tolerance * abs(
                values[groups[-1][0]]):
            groups[-1].append(int(k))
        else:
            groups.append([int(k)])
    return groups


def _mean_block(x) -> dict:
    x = np.asarray(x, float)
    n = len(x)
    out = {"mean": float(x.mean()), "n": n}
    if n > 1:
        sd = float(x.std(ddof=1))
        half = float(special.stdtrit(n - 1, 0.975)) * sd / math.sqrt(n)
        out.update({"std": sd, "spread_percent": 100 * sd / abs(x.mean()),
                    "ci95": [out["mean"] - half, out["mean"] + half],
                    "range": [float(x.min()), float(x.max())]})
    return out


def summarize_runs(runs: Sequence[RunValues], select: Select = "all",
                   tolerance: float = 0.05) -> dict:
    """Per-group means (groups: ``group_value`` within ``tolerance`` relative), the all-run
    mean and spread, the trend with KC (or with the group value when KC is unknown), and the
    nominal: the all-run mean, or with ``select="lowest-error"`` seed 002's rule, the group
    of lowest mean RMS (DecayWarning: it hides the amplitude dependence)."""
    if not runs:
        raise FitError("no decay runs to summarise")
    am = np.array([r.added_mass for r in runs])
    groups = []
    for idx in _groups([r.group_value for r in runs], tolerance):
        g = _mean_block(am[idx])
        g.update({"group_value": float(np.mean([runs[k].group_value for k in idx])),
                  "rms_mean": float(np.mean([runs[k].rms for k in idx])),
                  "runs": [runs[k].label or str(k) for k in idx]})
        kcs = [runs[k].kc for k in idx]
        if all(v is not None for v in kcs):
            g["kc"] = float(np.mean(kcs))
        groups.append(g)
    all_runs = _mean_block(am)
    use_kc = all(r.kc is not None for r in runs)
    xs = np.array([r.kc if use_kc else r.group_value for r in runs], float)
    trend = {"against": "KC" if use_kc else "group value"}
    if len(np.unique(xs)) >= 2:
        from scipy import stats             # only here: a second of import
        res = stats.linregress(xs, am)
        change = res.slope * (xs.max() - xs.min()) / abs(am.mean())
        trend.update({"slope": float(res.slope), "slope_stderr": float(res.stderr),
                      "intercept": float(res.intercept),
                      "change_percent_over_range": float(100 * change),
                      "between_groups_percent": float(100 * (max(g["mean"] for g in groups)
                                                             - min(g["mean"] for g in groups))
                                                      / abs(am.mean()))})
    nominal = dict(all_runs, rule="all-run mean")
    if select == "lowest-error":
        best = min(groups, key=lambda g: g["rms_mean"])
        nominal = dict(best, rule="lowest-error group (seed 002 Tables 8a–d)")
        dev = 100 * (best["mean"] - all_runs["mean"]) / abs(all_runs["mean"])
        nominal["differs_from_all_runs_percent"] = float(dev)
        if len(groups) > 1:
            warnings.warn(f"the lowest-error group's added mass {best['mean']:.4g} differs by "
                          f"{dev:+.1f} % from the all-run mean {all_runs['mean']:.4g}: the "
                          "selection hides the amplitude dependence", DecayWarning,
                          stacklevel=2)
    elif select != "all":
        raise ValueError(f"select must be 'all' or 'lowest-error', not {select!r}")
    return {"per_amplitude": groups, "all_runs": all_runs, "trend": trend,
            "nominal": nominal, "select": select}


# --- analysed runs of one DOF ---------------------------------------------------------------

def run_values(run: DecayRun, group_by: Literal["u_max", "amplitude"] = "u_max"
               ) -> RunValues:
    return RunValues(run.added_mass.value, run.rms, getattr(run, group_by), run.kc,
                     display_path(run.angle.path))


def scale_added_mass(value: float, dof: str, ratio: float, rho_model: float | None = None,
                     rho_full: float | None = None) -> float:
    """A diagonal added mass [kg] or inertia [kg m²] of ``dof`` scaled by similitude:
    R³ translation, R⁵ rotation and the density ratio (seed 002 Table 7, eq. 14);
    ``ratio`` = L_full / L_model."""
    k = DOFS.index(dof)
    m = np.zeros((6, 6))
    m[k, k] = value
    return float(similitude_scale(m, ratio, rho_model, rho_full)[k, k])


@dataclass(frozen=True, eq=False)
class DecayAnalysis:
    """One DOF's free-decay result over its runs, ready for the spec (:meth:`as_block`)."""
    dof: str
    rig: str
    runs: tuple[DecayRun, ...]
    summary: dict
    scaled: dict | None = None
    g: float = G_STANDARD
    assumptions: tuple[str, ...] = field(default=())

    def isclose(self, other: "DecayAnalysis", rtol: float = 1e-9) -> bool:
        return len(self.runs) == len(other.runs) and all(
            a.isclose(b, rtol) for a, b in zip(self.runs, other.runs))

    def as_block(self) -> dict:
        units = rig_units(self.rig)
        nominal = self.summary["nominal"]
        ref = self.runs[0]
        if len(self.runs) == 1:
            am = ref.added_mass.block()
        else:
            am = {"value": nominal["mean"], "unit": units[0], "rule": nominal["rule"]}
            if "std" in nominal:
                am.update({"stderr": nominal["std"] / math.sqrt(nominal["n"]),
                           "ci95": nominal["ci95"]})

        def mean_est(name):
            vals = [getattr(r, name) for r in self.runs]
            if len(vals) == 1:
                return dict(vals[0].block(), scale="model")
            return dict(_mean_block([v.value for v in vals]), unit=vals[0].unit,
                        scale="model", value=float(np.mean([v.value for v in vals])))
        periods = [r.period for r in self.runs]
        block = {
            "kind": "free-decay", "dof": self.dof, "rig": self.rig,
            "added_mass": am,
            "damping_linear": mean_est("damping_linear"),
            "damping_quadratic": mean_est("damping_quadratic"),
            "rms": {"value": float(np.mean([r.rms for r in self.runs])), "unit": "rad"},
            "period": {"value": float(np.mean(periods)), "unit": "s",
                       "from": "zero crossings"},
            "zeta": {"log_decrement": finite_or_none(np.mean([r.zeta for r in self.runs
                                                  if r.zeta is not None]) if any(
                         r.zeta is not None for r in self.runs) else None),
                     "fit_linear": float(np.mean([r.zeta_fit for r in self.runs]))},
            "coupling": ref.coupling,
            "runs": [r.summary() for r in self.runs],
            "per_amplitude": self.summary["per_amplitude"],
            "all_runs": self.summary["all_runs"],
            "trend": self.summary["trend"],
            "select": self.summary["select"],
            "kc_length": {"value": finite_or_none(ref.size), "unit": "m",
                          "what": "equivalent-sphere diameter (6V/pi)^(1/3) unless given"},
            "fluid": {"g": self.g},
            "uncertainty": "Jacobian covariance of the ODE fit (track noise only; setup "
                           "inertia, restoring moment and l are taken as exact)",
            "assumptions": sorted(set(a for r in self.runs for a in r.assumptions)
                                  | set(self.assumptions)),
            "inputs": [i for r in self.runs for i in r.inputs],
        }
        if self.scaled is not None:
            block["scaled"] = self.scaled
        return _plain(block)


def _plain(v):
    """Builtin types only (YAML-able): numpy scalars → float/int, tuples → lists."""
    if isinstance(v, dict):
        return {str(k): _plain(x) for k, x in v.items()}
    if isinstance(v, (list, tuple, np.ndarray)):
        return [_plain(x) for x in v]
    if isinstance(v, (bool, np.bool_)):
        return bool(v)
    if isinstance(v, (int, np.integer)):
        return int(v)
    if isinstance(v, (float, np.floating)):
        return float(v)
    return v


def analyse_runs(runs: Sequence[DecayRun], *, select: Select = "all",
                 group_by: Literal["u_max", "amplitude"] = "u_max", tolerance: float = 0.05,
                 ratio: float | None = None, rho_full: float | None = None,
                 panel_value: float | None = None, g: float = G_STANDARD) -> DecayAnalysis:
    """Combine the runs of one DOF; with ``ratio`` (L_full/L_model) scale the nominal added
    mass to full size (density ratio when ``rho_full`` is given) and compare it with a
    full-scale ``panel_value`` as |panel − experiment| / experiment (seed 002 Table 9).
    Damping is not scaled (it stays at model scale)."""
    if not runs:
        raise FitError("no decay runs to combine")
    dofs = {r.dof for r in runs}
    if len(dofs) > 1:
        raise FitError(f"the runs are of different DOFs ({', '.join(sorted(dofs))})")
    summary = summarize_runs([run_values(r, group_by) for r in runs], select, tolerance)
    scaled = None
    if ratio is not None:
        rho_model = runs[0].rho
        value = summary["nominal"]["mean"]
        full = scale_added_mass(value, runs[0].dof, ratio, rho_model if rho_full else None,
                                rho_full)
        k = 5 if runs[0].dof in ROTATIONAL else 3
        scaled = {"value": full, "unit": rig_units(runs[0].rig)[0], "ratio": float(ratio),
                  "exponent": k, "density_ratio": (rho_full / rho_model) if rho_full else 1.0,
                  "model_value": value, "damping": "not scaled (model scale)"}
        if panel_value is not None:
            scaled["panel"] = {"value": float(panel_value), "percent_difference":
                               100 * abs(panel_value - full) / abs(full)}
    return DecayAnalysis(runs[0].dof, runs[0].rig, tuple(runs), summary, scaled, g)


# --- seed 002 Table 9 ----------------------------------------------------------------------------

SEED002_SCALE = {"surge": 0.580, "sway": 1.489, "heave": 3.069, "yaw": 0.008}  # Table 9/8a–d
SEED002_WAMIT = {"surge": 21.140, "sway": 51.700, "heave": 92.450, "yaw": 2.303}  # Table 9
SEED002_PRINTED = {"surge": 2.0, "sway": 6.0, "heave": 19.0, "yaw": 677.0}      # [%]
SEED002_RATIO = 10 / 3                      # its numbers; the text prints 3.33


@dataclass(frozen=True)
class Table9Row:
    dof: str
    scale_value: float                      # [kg] or [kg m²], model scale
    exponent: int                           # R^k
    full_scale: float
    wamit: float
    percent: float                          # |WAMIT − experiment| / experiment [%]
    paper_percent: float
    note: str = ""


def seed002_table9(yaw_exponent: Literal[3, 5] = 5, ratio: float = SEED002_RATIO
                   ) -> tuple[Table9Row, ...]:
    """Seed 002 Table 9: the scale-model added masses scaled up by similitude and compared
    with WAMIT as |WAMIT − experiment| / experiment.

    ``yaw_exponent=5`` is the paper's own rule (Table 7, eq. 14: rotation–rotation R⁵) and
    gives about 30 %; ``yaw_exponent=3`` reproduces the printed 677 %, which came from
    scaling the added inertia like a mass.  Surge, sway and heave (R³) give 2, 6 and 19 %
    with R = 10/3 (0.580·(10/3)³ = 21.48, the printed scale-up).
    """
    rows = []
    for dof, value in SEED002_SCALE.items():
        if dof == "yaw" and yaw_exponent == 3:
            full, k = value * ratio ** 3, 3
            note = ("the paper's yaw row: the added inertia scaled with R³ like a mass; by "
                    "its own Table 7 rule it scales with R⁵")
        else:
            full = scale_added_mass(value, dof, ratio)
            k = 5 if dof in ROTATIONAL else 3
            note = ("R⁵ (Table 7, eq. 14): the paper printed 677 % because it used R³"
                    if dof == "yaw" else "")
        wamit = SEED002_WAMIT[dof]
        rows.append(Table9Row(dof, value, k, full, wamit, 100 * abs(wamit - full) / full,
                              SEED002_PRINTED[dof], note))
    return tuple(rows)
