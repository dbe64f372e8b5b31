"""Segments of steady thrust steps, detected from τ (``--segments auto``).

A step test holds each thrust level for a while and then jumps; a joystick, a ramp or a
closed-loop controller changes τ at almost every command sample (and a controller's τ
depends on the measured motion, so its noise enters the regressors).  The rule:

* τ_j *changes* at a grid point when it differs from the previous one by more than
  ``rel_tol`` × max |τ_j| (logged steps are exact, so the tolerance only absorbs rounding);
* a grid point is *steady* when, in the window of ``span`` seconds centred on it, every DOF's
  τ changes at most once (a single step; default 1 s);
* a segment is a run of steady points lasting at least ``min_length`` seconds (default 5 s);
  the rest of the log is left out (reported).
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from auvmodel.pipeline.experiments.log_series import Series


@dataclass(frozen=True)
class SegmentRule:
    span: float = 1.0              # [s] window in which each τ_j may step at most once
    min_length: float = 5.0        # [s] shortest segment kept
    rel_tol: float = 1e-3          # change threshold / max |τ_j|


def steady_segments(series: Series, rule: SegmentRule = SegmentRule()
                    ) -> list[tuple[int, int]]:
    """Grid index ranges [start, stop) of steady thrust steps (module docstring)."""
    tau = series.tau
    n = tau.shape[0]
    top = np.max(np.abs(tau), axis=0)
    change = np.zeros((n, 6), bool)
    change[1:] = np.abs(np.diff(tau, axis=0)) > rule.rel_tol * np.where(top > 0, top, np.inf)
    half = max(int(round(0.5 * rule.span / series.dt)), 1)
    csum = np.vstack([np.zeros((1, 6), int), np.cumsum(change, axis=0)])
    lo = np.clip(np.arange(n) - half, 0, n)
    hi = np.clip(np.arange(n) + half + 1, 0, n)
    counts = csum[hi] - csum[lo]                     # changes per DOF in the window
    steady = np.all(counts <= 1, axis=1)
    out, i = [], 0
    min_pts = max(int(round(rule.min_length / series.dt)), 10)
    while i < n:
        if not steady[i]:
            i += 1
            continue
        j = i
        while j < n and steady[j]:
            j += 1
        if j - i >= min_pts:
            out.append((i, j))
        i = j
    return out


def spans(series: Series, segments) -> list[list[float]]:
    """Segments as [t_start, t_stop] in grid time [s] (for reports)."""
    return [[float(series.t[a]), float(series.t[b - 1])] for a, b in segments]
