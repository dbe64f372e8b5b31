"""Converged values from monitor histories.

A steady run's value is the mean of its last window W once that window is flat (seed 001
§3.3: monitored drag varying by less than 0.5 % over the last 100 iterations): range
(max − min)/|mean| ≤ ``rel_range`` and drift (slope of a straight-line fit × W)/|mean| ≤
``rel_drift`` — the range test alone misses slow drifts.  When |mean| is below a reference
``scale`` (a side force near zero) the absolute tolerance ``abs_tol`` replaces the relative
one.  Uncertainty = ½(max − min) over W (the iterative uncertainty of ITTC 7.5-03-01-01).
Transient histories: the mean over a user-given time window, or over the last whole periods
of an oscillation.
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Literal

import numpy as np

Status = Literal["converged", "too-short", "not-flat", "drifting", "non-finite"]


@dataclass(frozen=True)
class Criteria:
    """Convergence settings (options, not results)."""
    window: int = 100
    rel_range: float = 0.005
    rel_drift: float = 0.001
    abs_tol: float | None = None
    scale: float | None = None

    def __post_init__(self):
        if self.window < 3:
            raise ValueError("the convergence window needs at least 3 samples")


def criteria_from_options(window=None, flat_tol_percent=None, drift_tol_percent=None,
                          abs_tol=None, scale=None) -> Criteria | None:
    """Criteria from command-line values [%], or None when none was given (so that a sweep
    file's own ``convergence:`` settings, or the defaults, apply)."""
    given = (window, flat_tol_percent, drift_tol_percent, abs_tol, scale)
    if all(v is None for v in given):
        return None
    d = Criteria()
    return Criteria(d.window if window is None else window,
                    d.rel_range if flat_tol_percent is None else flat_tol_percent / 100,
                    d.rel_drift if drift_tol_percent is None else drift_tol_percent / 100,
                    abs_tol, scale)


@dataclass(frozen=True)
class ConvergedValue:
    value: float
    uncertainty: float
    status: Status
    method: Literal["steady-window", "time-window", "periods"]
    first: int                    # index of the first sample used
    count: int                    # samples used
    range_rel: float | None       # (max - min)/|mean| over the window
    drift_rel: float | None       # |slope x W| / |mean|
    reason: str = ""
    periods: int = 0

    @property
    def converged(self) -> bool:
        return self.status == "converged"


def _flatness(y: np.ndarray, criteria: Criteria) -> tuple[Status, float, float, str]:
    mean = float(np.mean(y))
    spread = float(np.max(y) - np.min(y))
    slope = float(np.polyfit(np.arange(len(y), dtype=float), y, 1)[0])
    drift = abs(slope * len(y))
    use_abs = criteria.scale is not None and abs(mean) < criteria.scale
    if use_abs:
        tol = criteria.abs_tol if criteria.abs_tol is not None else \
            criteria.rel_range * criteria.scale
        denom = 1.0
        range_tol, drift_tol = tol, tol * criteria.rel_drift / criteria.rel_range
    else:
        denom = abs(mean) if mean != 0.0 else np.inf
        range_tol, drift_tol = criteria.rel_range, criteria.rel_drift
    range_rel, drift_rel = spread / denom, drift / denom
    unit = "" if not use_abs else " (absolute)"
    if range_rel > range_tol:
        return ("not-flat", range_rel, drift_rel,
                f"range over the last {len(y)} samples is {range_rel:.3g}{unit}, above "
                f"{range_tol:.3g}")
    if drift_rel > drift_tol:
        return ("drifting", range_rel, drift_rel,
                f"drift over the last {len(y)} samples is {drift_rel:.3g}{unit}, above "
                f"{drift_tol:.3g}")
    return "converged", range_rel, drift_rel, ""


def steady_value(y: np.ndarray, criteria: Criteria = Criteria()) -> ConvergedValue:
    """Value of a steady run: mean of the last ``criteria.window`` samples, if flat."""
    y = np.asarray(y, dtype=float)
    w = criteria.window
    if len(y) < w:
        tail = y
        status, reason = "too-short", f"{len(y)} samples, fewer than the window of {w}"
        return ConvergedValue(float(np.mean(tail)) if len(tail) else float("nan"),
                              float(np.ptp(tail)) / 2 if len(tail) else float("nan"),
                              status, "steady-window", 0, len(y), None, None, reason)
    tail = y[-w:]
    if not np.all(np.isfinite(tail)):
        return ConvergedValue(float("nan"), float("nan"), "non-finite", "steady-window",
                              len(y) - w, w, None, None, "non-finite values in the window")
    status, range_rel, drift_rel, reason = _flatness(tail, criteria)
    return ConvergedValue(float(np.mean(tail)), float(np.ptp(tail)) / 2, status,
                          "steady-window", len(y) - w, w, range_rel, drift_rel, reason)


def _weighted_mean(t: np.ndarray | None, y: np.ndarray) -> float:
    if t is None or len(y) < 2 or np.ptp(t) == 0:
        return float(np.mean(y))
    return float(np.trapezoid(y, t) / (t[-1] - t[0]))


def window_value(t: np.ndarray, y: np.ndarray, start: float, stop: float) -> ConvergedValue:
    """Mean over a user-given time window [start, stop] of a transient history."""
    t, y = np.asarray(t, float), np.asarray(y, float)
    mask = (t >= start) & (t <= stop)
    idx = np.flatnonzero(mask)
    if len(idx) < 2:
        return ConvergedValue(float("nan"), float("nan"), "too-short", "time-window",
                              int(idx[0]) if len(idx) else 0, len(idx), None, None,
                              f"fewer than 2 samples between t = {start} and {stop}")
    yy = y[idx]
    if not np.all(np.isfinite(yy)):
        return ConvergedValue(float("nan"), float("nan"), "non-finite", "time-window",
                              int(idx[0]), len(idx), None, None, "non-finite values")
    return ConvergedValue(_weighted_mean(t[idx], yy), float(np.ptp(yy)) / 2, "converged",
                          "time-window", int(idx[0]), len(idx), None, None)


def periodic_value(y: np.ndarray, t: np.ndarray | None = None, periods: int = 3,
                   criteria: Criteria = Criteria()) -> ConvergedValue:
    """Mean over the last ``periods`` whole periods of an oscillating history.

    Periods run between upward crossings of the mean of the second half of the record.
    With fewer than two crossings the history is not oscillating and the steady test
    applies.  Uncertainty = ½ (max − min) of the per-period means.
    """
    y = np.asarray(y, dtype=float)
    half = y[len(y) // 2:]
    if len(half) < 4 or not np.all(np.isfinite(half)):
        return steady_value(y, criteria)
    level = float(np.mean(half))
    s = np.sign(half - level)
    ups = np.flatnonzero((s[:-1] < 0) & (s[1:] >= 0)) + 1 + len(y) // 2
    if len(ups) < 2 or len(ups) < 3 and np.ptp(half) <= criteria.rel_range * abs(level):
        return steady_value(y, criteria)
    use = ups[-(periods + 1):]
    means = [_weighted_mean(None if t is None else np.asarray(t)[a:b + 1], y[a:b + 1])
             for a, b in zip(use[:-1], use[1:])]
    a, b = int(use[0]), int(use[-1])
    value = _weighted_mean(None if t is None else np.asarray(t)[a:b + 1], y[a:b + 1])
    return ConvergedValue(value, float(np.ptp(means)) / 2, "converged", "periods", a, b - a,
                          None, None, periods=len(means))


def residuals_status(values: np.ndarray, target: float, orders: float = 3.0) -> tuple[bool, str]:
    """Whether the last residuals are below ``target`` or ``orders`` below their early max."""
    values = np.asarray(values, dtype=float)
    if values.size == 0:
        return False, "no residuals"
    last = values[-1]
    early = np.max(values[: max(1, min(len(values), 10))], axis=0)
    ok = (last <= target) | (last <= early * 10.0 ** (-orders))
    if np.all(ok):
        return True, ""
    return False, (f"{int(np.sum(~ok))} residual(s) above {target:g} and less than "
                   f"{orders:g} orders below their early maximum")
