"""How well a model predicts a logged run: replay of the logged τ, fit % and NRMSE per DOF.

The model's ν is simulated over windows of ``horizon`` seconds (each from the smoothed
logged ν at its start; ``horizon=0``: whole segments, MATLAB ``compare`` with initial
conditions estimated) through the full plant of the spec: M = M_RB + M_A, C(ν)ν of that M,
D_L, D_Q and the coupling damping, g(η) from the logged attitude (:mod:`replay`).  Per DOF::

    fit % = 100 · (1 − ‖y − ŷ‖ / ‖y − ȳ‖)       (MATLAB ``compare``, NRMSE fit)
    NRMSE = ‖y − ŷ‖ / ‖y − ȳ‖

with y the logged velocity and ŷ the prediction.  A DOF that the run does not excite (speed
RMS below 5 × its noise) has no meaningful fit (‖y − ȳ‖ is noise) and is reported as such.
"""
from __future__ import annotations

import warnings
from dataclasses import dataclass

import numpy as np

from auvmodel.parsers.errors import AssumptionWarning
from auvmodel.parsers.records import DOFS

from auvmodel.pipeline.experiments.log_series import DEFAULT_WINDOW, Series, smooth, windows
from auvmodel.pipeline.experiments.output_error import step_mean, step_slope
from auvmodel.pipeline.experiments.replay import pad_windows, replay
from auvmodel.pipeline.vehicle.plant import Vehicle, restoring_force

MIN_EXCITATION = 5.0


@dataclass(frozen=True)
class DofFit:
    dof: str
    fit: float | None                 # [%]
    nrmse: float | None
    rmse: float | None                # [m/s | rad/s]
    note: str | None = None


@dataclass(frozen=True)
class Validation:
    """Fit per DOF over the whole run, and per window (``windows[k][dof]``)."""
    path: str
    dofs: dict[str, DofFit]
    windows: tuple[dict[str, float | None], ...]
    spans: tuple[tuple[float, float], ...]     # grid time of each window [s]
    horizon: float
    predicted: np.ndarray                      # (n, 6) ŷ on the grid (NaN outside windows)

    @property
    def min_fit(self) -> float | None:
        fits = [d.fit for d in self.dofs.values() if d.fit is not None]
        return min(fits) if fits else None


def fit_percent(y: np.ndarray, yhat: np.ndarray) -> float:
    """100 (1 − ‖y − ŷ‖/‖y − ȳ‖) [%] (MATLAB ``compare``)."""
    den = np.linalg.norm(y - y.mean())
    return float(100.0 * (1.0 - np.linalg.norm(y - yhat) / den)) if den > 0 else float("nan")


def predict(v: Vehicle, series: Series, horizon: float = 60.0,
            window: float = DEFAULT_WINDOW) -> tuple[np.ndarray, list[tuple[int, int]]]:
    """ŷ (n, 6) of the vehicle over the windows of the run, and the windows [start, stop)."""
    nu_s, _ = smooth(series, window)
    wins = list(series.segments) if horizon <= 0 else windows(series, horizon)
    tau, mask = pad_windows(series.tau_step, wins)
    slope = None if series.tau_slope is None else pad_windows(series.tau_slope, wins)[0]
    g = None
    if v.weight or v.buoyancy:
        if series.attitude is None:
            warnings.warn(f"{series.path}: the spec has restoring forces but the log no "
                          "attitude (phi, theta): taken as level", AssumptionWarning,
                          stacklevel=2)
            att = np.zeros((series.t.size, 3))
        else:
            att = series.attitude
        eta = np.zeros((series.t.size, 6))
        eta[:, 3:] = att
        g_k = np.array([restoring_force(v, e) for e in eta])
        g = pad_windows(step_mean(g_k), wins)[0]
        g_slope = pad_windows(step_slope(g_k), wins)[0]
        slope = -g_slope if slope is None else slope - g_slope
    free = np.array(series.dofs_logged, float)
    nu0 = nu_s[[a for a, _ in wins]] * free
    lx = v.linear_cross if v.linear_cross is not None and np.any(v.linear_cross) else None
    qx = v.quadratic_cross if v.quadratic_cross is not None and np.any(v.quadratic_cross) \
        else None
    out = replay(v.mass[None], v.linear[None], v.quadratic[None], tau, nu0, series.dt, g,
                 lx, qx, slope=slope)[0]
    pred = np.full((series.t.size, 6), np.nan)
    for i, (a, b) in enumerate(wins):
        pred[a:b] = out[i, :b - a]
    return pred, wins


def validate_series(v: Vehicle, series: Series, horizon: float = 60.0,
                    window: float = DEFAULT_WINDOW) -> Validation:
    """Fit % and NRMSE of the vehicle's prediction of a run (module docstring)."""
    pred, wins = predict(v, series, horizon, window)
    nu_s, _ = smooth(series, window)
    ok = np.isfinite(pred[:, 0])
    y, yh = series.nu[ok], pred[ok]
    noise = np.std(series.nu[ok] - nu_s[ok], axis=0)
    rms = np.sqrt(np.mean(nu_s[ok] ** 2, axis=0))
    dofs, excited = {}, []
    for j, dof in enumerate(DOFS):
        if not series.dofs_logged[j]:
            dofs[dof] = DofFit(dof, None, None, None, "not in the log")
        elif rms[j] < MIN_EXCITATION * noise[j]:
            dofs[dof] = DofFit(dof, None, None, float(np.sqrt(np.mean((y[:, j] - yh[:, j]) ** 2))),
                               "not excited by the run: no fit")
        else:
            f = fit_percent(y[:, j], yh[:, j])
            dofs[dof] = DofFit(dof, f, 1.0 - f / 100.0,
                               float(np.sqrt(np.mean((y[:, j] - yh[:, j]) ** 2))))
            excited.append(j)
    per = []
    for a, b in wins:
        per.append({DOFS[j]: fit_percent(series.nu[a:b, j], pred[a:b, j]) for j in excited})
    spans = tuple((float(series.t[a]), float(series.t[b - 1])) for a, b in wins)
    return Validation(series.path, dofs, tuple(per), spans, horizon, pred)
