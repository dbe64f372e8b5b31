"""The nonlinear damping compensator and its uncertainty margin (seed 000 §5, eq. 18–23).

The controller cancels the vehicle's nonlinear damping with a model estimate (D_LD, D_ND)
and imposes an artificial linear damping D_LA:

    τ_com = (D_LA − D_LD − D_ND|x|)·x                         (eq. 21)
    τ_thr = τ_lin − τ_com

so the plant seen by a linear controller is (M + M_A)ẋ + (D_LA + δ(x))x = τ_lin with

    δ(x) = (D_N − D_ND)|x| + (D_L − D_LD)                     (eq. 22)

over the operating range.  δ is affine in |x|, so its extremes over a range are at the
smallest and largest |x|; with intervals on the nominal (D_L, D_N) they are also at the
corners of the intervals.  Margins reported side by side (the last two are defined here, not
in the paper):

* compensated: max|δ| / D_LA (eq. 23, the paper's 23.7 %), and the recentred plant
  D_LA + mid(δ) with margin ½(max δ − min δ)/(D_LA + mid(δ));
* absorbed (eq. 20): effective D_L + D_N|x| over the range, nominal its midpoint, margin
  half-range / midpoint;
* linearised about x₀ (eq. 19): nominal D_L + 2·D_N|x₀| (the tangent), margin the largest
  relative gap to the secant coefficient D_L + D_N|x| over the range.
"""
from __future__ import annotations

from dataclasses import dataclass
from itertools import product

import numpy as np

from auvmodel.parsers.errors import AuvModelError


class CompensatorError(AuvModelError, ValueError):
    """The compensator cannot be designed as asked (range, D_LA, limits)."""


@dataclass(frozen=True)
class Coeffs:
    """Positive damping coefficients (linear, quadratic) with optional intervals."""
    linear: float
    quadratic: float
    linear_interval: tuple[float, float] | None = None
    quadratic_interval: tuple[float, float] | None = None

    def corners(self) -> list[tuple[float, float]]:
        lin = self.linear_interval or (self.linear, self.linear)
        quad = self.quadratic_interval or (self.quadratic, self.quadratic)
        return list(product(sorted(set(lin)), sorted(set(quad))))


@dataclass(frozen=True)
class Limits:
    """What the thrusters allow: the largest D_LA per criterion and the steady thrust."""
    tau_max: float
    compensation_max_d_la: float          # |τ_com(x)| ≤ τ_max over the range
    compensation_min_d_la: float          # (lower bound, usually ≤ 0)
    reach_nominal_max_d_la: float         # D_LA·x_max ≤ τ_max
    reach_worst_max_d_la: float           # (D_LA + max δ)·x_max ≤ τ_max
    steady_thrust_at_max: float           # D_N|x|x + D_L x at x_max (physical drag)
    max_compensation_torque: float        # max |τ_com| over the range at the chosen D_LA
    violations: tuple[str, ...]


@dataclass(frozen=True)
class Compensator:
    dof: str
    d_la: float
    speed_range: tuple[float, float]
    nominal: Coeffs
    model: Coeffs
    delta_range: tuple[float, float]          # at the nominal
    delta_range_intervals: tuple[float, float]  # over every nominal inside its interval
    delta_bound: float                        # max |δ| (intervals included)
    margin_percent: float                     # max|δ| / D_LA
    recentred_nominal: float
    recentred_half_width: float
    recentred_margin_percent: float
    absorbed_nominal: float
    absorbed_margin_percent: float
    linearised_x0: float
    linearised_nominal: float
    linearised_margin_percent: float
    limits: Limits | None


def abs_range(low: float, high: float) -> tuple[float, float]:
    """The range of |x| for x in [low, high]."""
    if not (np.isfinite(low) and np.isfinite(high)) or high <= low:
        raise CompensatorError(f"the range [{low:g}, {high:g}] is empty or reversed",
                               hint="give --range LOW HIGH with LOW < HIGH")
    lo = 0.0 if low <= 0.0 <= high else min(abs(low), abs(high))
    return lo, max(abs(low), abs(high))


def delta_extremes(nominal: Coeffs, model: Coeffs, s_lo: float, s_hi: float,
                   use_intervals: bool) -> tuple[float, float]:
    corners = nominal.corners() if use_intervals else [(nominal.linear, nominal.quadratic)]
    values = [(dn - model.quadratic) * s + (dl - model.linear)
              for dl, dn in corners for s in (s_lo, s_hi)]
    return float(min(values)), float(max(values))


def _limits(d_la, nominal: Coeffs, model: Coeffs, s_lo, s_hi, delta_max, tau_max) -> Limits:
    # |(D_LA − D_LD − D_ND s)| s ≤ τ for every s in [s_lo, s_hi]:
    #   D_LA ≤ D_LD + D_ND s + τ/s  and  D_LA ≥ D_LD + D_ND s − τ/s
    s = np.linspace(max(s_lo, 1e-12), s_hi, 2001)
    upper = float(np.min(model.linear + model.quadratic * s + tau_max / s))
    lower = float(np.max(model.linear + model.quadratic * s - tau_max / s))
    reach = tau_max / s_hi
    worst = tau_max / s_hi - delta_max
    steady = nominal.quadratic * s_hi * s_hi + nominal.linear * s_hi
    tau_com = np.abs((d_la - model.linear - model.quadratic * s) * s)
    violations = []
    if d_la > upper + 1e-12 or d_la < lower - 1e-12:
        violations.append(f"compensation torque reaches {tau_com.max():.4g} > {tau_max:g} "
                          f"(D_LA must lie in [{max(lower, 0):.4g}, {upper:.4g}])")
    if d_la > reach + 1e-12:
        violations.append(f"the linear plant cannot reach {s_hi:g}: D_LA·x_max = "
                          f"{d_la * s_hi:.4g} > {tau_max:g} (D_LA ≤ {reach:.4g})")
    if d_la > worst + 1e-12:
        violations.append(f"with the worst δ the plant cannot reach {s_hi:g}: (D_LA + max δ)·"
                          f"x_max = {(d_la + delta_max) * s_hi:.4g} > {tau_max:g} "
                          f"(D_LA ≤ {worst:.4g})")
    if steady > tau_max:
        violations.append(f"the steady thrust at {s_hi:g} is {steady:.4g} > {tau_max:g}: the "
                          "thrusters cannot hold the range's end whatever D_LA is")
    return Limits(tau_max, upper, lower, reach, worst, steady, float(tau_com.max()),
                  tuple(violations))


def design(dof: str, nominal: Coeffs, model: Coeffs, speed_range: tuple[float, float],
           d_la: float | None = None, target_margin: float | None = None,
           tau_max: float | None = None, x0: float = 0.0) -> Compensator:
    """Design (or evaluate) the compensator of one DOF; see the module docstring."""
    if (d_la is None) == (target_margin is None):
        raise CompensatorError("give exactly one of --target-linear and --target-margin")
    s_lo, s_hi = abs_range(*speed_range)
    d_lo, d_hi = delta_extremes(nominal, model, s_lo, s_hi, False)
    i_lo, i_hi = delta_extremes(nominal, model, s_lo, s_hi, True)
    bound = max(abs(i_lo), abs(i_hi))
    if target_margin is not None:
        if target_margin <= 0:
            raise CompensatorError("--target-margin must be positive [%]")
        d_la = bound / (target_margin / 100.0)
    if d_la <= 0:
        raise CompensatorError(f"D_LA = {d_la:g} must be positive",
                               hint="the artificial linear damping is a positive D entry")
    mid = 0.5 * (i_lo + i_hi)
    half = 0.5 * (i_hi - i_lo)
    rec = d_la + mid
    # eq. 20: D_L + D_N|x| over the range (intervals included)
    eff = [dl + dn * s for dl, dn in nominal.corners() for s in (s_lo, s_hi)]
    abs_mid, abs_half = 0.5 * (max(eff) + min(eff)), 0.5 * (max(eff) - min(eff))
    # eq. 19: the tangent at x0 against the secant coefficient over the range
    tangent = nominal.linear + 2.0 * nominal.quadratic * abs(x0)
    gaps = [abs(dl + dn * s - tangent) for dl, dn in nominal.corners() for s in (s_lo, s_hi)]
    limits = None
    if tau_max is not None:
        if tau_max <= 0:
            raise CompensatorError("--torque-limit must be positive [N or N·m]")
        limits = _limits(d_la, nominal, model, s_lo, s_hi, bound, tau_max)
    return Compensator(dof, float(d_la), tuple(map(float, speed_range)), nominal, model,
                       (d_lo, d_hi), (i_lo, i_hi), bound, 100.0 * bound / d_la, rec, half,
                       100.0 * half / rec if rec > 0 else float("inf"), abs_mid,
                       100.0 * abs_half / abs_mid if abs_mid > 0 else float("inf"), float(x0),
                       tangent, 100.0 * max(gaps) / tangent if tangent > 0 else float("inf"),
                       limits)


def compensation_torque(c: Compensator, x) -> np.ndarray:
    """τ_com(x) = (D_LA − D_LD − D_ND|x|)·x (eq. 21) [N or N·m]."""
    x = np.asarray(x, float)
    return (c.d_la - c.model.linear - c.model.quadratic * np.abs(x)) * x


def as_block(c: Compensator) -> dict:
    """The compensator as the spec's YAML block (positive D entries, SI)."""
    def coeffs(k: Coeffs):
        out = {"linear": k.linear, "quadratic": k.quadratic}
        if k.linear_interval:
            out["linear_interval"] = list(k.linear_interval)
        if k.quadratic_interval:
            out["quadratic_interval"] = list(k.quadratic_interval)
        return out
    block = {
        "d_la": c.d_la, "range": list(c.speed_range),
        "nominal": coeffs(c.nominal), "model": coeffs(c.model),
        "law": "tau_com = (d_la - model.linear - model.quadratic|x|) x; "
               "tau_thr = tau_lin - tau_com",
        "delta": {"definition": "(nominal.quadratic - model.quadratic)|x| + "
                                "(nominal.linear - model.linear)",
                  "range": list(c.delta_range), "range_with_intervals":
                  list(c.delta_range_intervals), "bound": c.delta_bound},
        "margins": {
            "compensated": {"nominal": c.d_la, "percent": c.margin_percent,
                            "definition": "max|delta| / d_la (seed 000 eq. 23)"},
            "recentred": {"nominal": c.recentred_nominal, "half_width": c.recentred_half_width,
                          "percent": c.recentred_margin_percent,
                          "definition": "d_la + mid(delta), half-range / nominal (ours)"},
            "absorbed": {"nominal": c.absorbed_nominal, "percent": c.absorbed_margin_percent,
                         "definition": "linear + quadratic|x| over the range: midpoint, "
                                       "half-range / midpoint (ours, seed 000 eq. 20)"},
            "linearised": {"x0": c.linearised_x0, "nominal": c.linearised_nominal,
                           "percent": c.linearised_margin_percent,
                           "definition": "tangent linear + 2 quadratic|x0|; largest relative "
                                         "gap to the secant over the range (ours, eq. 19)"},
        },
    }
    if c.limits is not None:
        lim = c.limits
        block["limits"] = {
            "tau_max": lim.tau_max,
            "max_d_la": {"compensation_torque": lim.compensation_max_d_la,
                         "reach_nominal": lim.reach_nominal_max_d_la,
                         "reach_worst_case": lim.reach_worst_max_d_la},
            "max_compensation_torque": lim.max_compensation_torque,
            "steady_thrust_at_range_end": lim.steady_thrust_at_max,
            "violations": list(lim.violations)}
    return block
