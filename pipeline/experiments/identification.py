"""Identification of M_ii, D_L and D_Q from free-running logs: equation error, then output error.

The model (diagonal M = M_RB + M_A, the coupling through C(ν)ν of that M, no restoring —
neutral trim is assumed; Fossen 2021 eq. 7.181)::

    m_i ν̇_i + [C(ν)ν]_i + D_L,i ν_i + D_Q,i |ν_i| ν_i = τ_i

is linear in θ = (m, D_L, D_Q): m_j multiplies only ν̇_j and the C(ν)ν terms of ν_j
(:mod:`replay`).  Two steps:

1. **equation error**: least squares of that equation on Savitzky–Golay-smoothed ν and
   its derivative (:mod:`log_series`, window stated there).  Fast, but the regressors carry
   the sensor noise, so the estimates are biased (errors in variables: a noisy ν̇ pulls m
   towards zero);
2. **output error**: from the equation-error estimate, ``scipy.optimize.least_squares``
   minimises Σ (ν_sim − ν_log)²/σ² with ν_sim the replay of the logged τ over windows of the
   log, each from its smoothed initial state, at the logged sample times of each
   sensor.  Only the outputs carry noise, so the bias goes.

Covariance: (JᵀJ)⁻¹ of the residuals scaled per DOF by 1/(σ_i √κ_i), with κ_i = 1 + 2Σρ_k
the integrated autocorrelation of DOF i's residuals (Bartlett window of 5 s of lags): interpolated
DVL samples and filtered data are not independent, and pretending they are would make the
intervals too narrow by √κ.  95 % intervals are ±1.96 σ_θ.

A coefficient is *not identifiable* — reported with the reason, never as a number — when
its DOF is not excited (smoothed speed RMS below ``min_excitation`` × the noise), when the
speed range covered (5th to 95th percentile of |ν|) is narrower than ``min_speed_span`` × its
top (D_L and D_Q), or when its 95 % half-width exceeds ``max_relative`` × |value|; the
correlation of D_L and D_Q and the range covered are stated.
"""
from __future__ import annotations

import warnings
from dataclasses import dataclass, field

import numpy as np
from scipy.optimize import least_squares

from auvmodel.parsers.errors import FitError, FitWarning
from auvmodel.parsers.records import DOFS

from auvmodel.pipeline.experiments.log_series import DEFAULT_WINDOW, Series, smooth, windows
from auvmodel.pipeline.experiments.replay import coriolis_force, pad_windows, replay

TERMS = ("inertia", "linear", "quadratic")
Z95 = 1.959963984540054


@dataclass(frozen=True)
class IdentifyOptions:
    """Settings of the identification (none of them is a result)."""
    window: float = DEFAULT_WINDOW          # Savitzky–Golay window [s]
    oe_window: float = 60.0                 # output-error simulation windows [s]
    output_error: bool = True
    min_excitation: float = 5.0             # speed RMS / noise below which a DOF is idle
    max_relative: float = 0.5               # 95 % half-width / |value| above which: refused
    min_speed_span: float = 0.5             # (high − low) / high of |ν| below which D_L and
                                            # D_Q are not told apart
    dofs: tuple[str, ...] | None = None     # restrict to these DOFs


@dataclass(frozen=True)
class Coefficient:
    """One identified coefficient: value and 95 % interval, or None and the reason."""
    value: float | None
    ci95: tuple[float, float] | None
    stderr: float | None
    status: str                             # identified | not-identifiable
    reason: str | None = None


@dataclass(frozen=True)
class DofResult:
    dof: str
    inertia: Coefficient                    # (M_RB + M_A)_ii [kg | kg m^2]
    linear: Coefficient                     # D_L [N s/m | N m s/rad]
    quadratic: Coefficient                  # D_Q [N s²/m² | N m s²]
    speed_range: tuple[float, float]        # |ν| covered (smoothed) [m/s | rad/s]
    rms: float                              # output-error residual RMS
    kappa: float                            # residual autocorrelation inflation
    correlation: float | None               # corr(D_L, D_Q) of the estimate

    @property
    def damping_identified(self) -> bool:
        return self.linear.status == self.quadratic.status == "identified"


@dataclass(frozen=True)
class Identification:
    """The result: per DOF coefficients, both steps' estimates, diagnostics."""
    dofs: dict[str, DofResult]
    idle: dict[str, str]                    # DOF → why it was not identified at all
    names: tuple[str, ...]                  # parameter names "surge.linear" …
    equation_error: np.ndarray
    output_error: np.ndarray | None
    covariance: np.ndarray
    ee_covariance: np.ndarray
    condition_number: float                 # of the scaled equation-error regressors
    n_samples: int
    duration: float                         # [s]
    window: float                           # Savitzky–Golay window [s]
    noise: dict[str, float] = field(default_factory=dict)   # estimated ν noise per DOF


def kappa(residuals: np.ndarray, max_lag: int = 250) -> float:
    """Integrated autocorrelation 1 + 2 Σ w_k ρ_k of a residual series, Bartlett weights
    w_k = 1 − k/(L + 1) up to L = ``max_lag`` (Newey & West 1987).  A fixed lag window, not
    "sum while ρ > 0.05": the decaying error of each window's initial state is a small,
    long-correlated part of the residual that such a cut-off drops."""
    r = residuals - residuals.mean()
    n = r.size
    if n < 4 or not np.any(r):
        return 1.0
    f = np.fft.rfft(r, 2 * n)
    lag = min(max_lag, n // 10)
    acf = np.fft.irfft(f * np.conj(f))[:lag + 1]
    rho = acf[1:] / acf[0]
    w = 1.0 - np.arange(1, lag + 1) / (lag + 1.0)
    return float(max(1.0, 1.0 + 2.0 * np.sum(w * rho)))


def _regressors(nu: np.ndarray, nu_d: np.ndarray, active: list[int]) -> np.ndarray:
    """(n, 6, 18) d τ_i / d θ_k of the model (θ = m, D_L, D_Q)."""
    n = nu.shape[0]
    phi = np.zeros((n, 6, 18))
    for j in active:
        unit = np.zeros((1, 6))
        unit[0, j] = 1.0
        phi[:, :, j] = coriolis_force(unit, nu[None])[0]
        phi[:, j, j] += nu_d[:, j]
        phi[:, j, 6 + j] = nu[:, j]
        phi[:, j, 12 + j] = np.abs(nu[:, j]) * nu[:, j]
    return phi


def _split(theta: np.ndarray, cols: list[int]) -> np.ndarray:
    full = np.zeros(18)
    full[:6] = 1.0                           # a placeholder mass for held DOFs
    full[cols] = theta
    return full


def identify(series: list[Series], opts: IdentifyOptions = IdentifyOptions()) -> Identification:
    """Identify the model of the module docstring from one or more resampled logs.

    Raises
    ------
    FitError : no DOF of the logs is excited.
    """
    nus, nuds, taus, raws, wins_all = [], [], [], [], []
    for s in series:
        nu_s, nu_d = smooth(s, opts.window)
        ok = np.isfinite(nu_s[:, 0])
        nus.append(nu_s[ok]); nuds.append(nu_d[ok]); taus.append(s.tau[ok])
        raws.append(s.nu[ok])
        wins_all.append((s, windows(s, opts.oe_window), nu_s))
    nu, nu_d, tau, raw = (np.concatenate(a) for a in (nus, nuds, taus, raws))
    logged = np.logical_and.reduce([np.array(s.dofs_logged) for s in series])
    noise = np.std(raw - nu, axis=0) + 1e-12
    rms = np.sqrt(np.mean(nu ** 2, axis=0))
    idle, active = {}, []
    for j, dof in enumerate(DOFS):
        if opts.dofs is not None and dof not in opts.dofs:
            idle[dof] = "not asked for"
        elif not logged[j]:
            idle[dof] = "not in the log"
        elif rms[j] < opts.min_excitation * noise[j]:
            idle[dof] = (f"not excited: speed RMS {rms[j]:.3g} is below {opts.min_excitation:g}"
                         f" x the noise {noise[j]:.3g}")
        else:
            active.append(j)
    if not active:
        raise FitError(f"{series[0].path}: no DOF of the log is excited",
                       hint="log runs with thrust in the DOFs to identify")
    cols = [k for j in active for k in (j, 6 + j, 12 + j)]
    cols.sort()
    names = tuple(f"{DOFS[k % 6]}.{TERMS[k // 6]}" for k in cols)
    phi = _regressors(nu, nu_d, active)
    a = phi[:, active][:, :, cols]                     # (n, eq, p)
    y = tau[:, active]
    # per-equation weights from an unweighted first pass (forces and moments differ in size)
    th0 = np.linalg.lstsq(a.reshape(-1, len(cols)), y.reshape(-1), rcond=None)[0]
    res0 = y - a @ th0
    scale = 1.0 / (np.std(res0, axis=0) + 1e-12)
    aw = (a * scale[None, :, None]).reshape(-1, len(cols))
    th_ee = np.linalg.lstsq(aw, (y * scale).reshape(-1), rcond=None)[0]
    res_ee = y - a @ th_ee
    lag = int(round(5.0 / series[0].dt))
    kap = np.array([kappa(res_ee[:, i], lag) for i in range(len(active))])
    sig = np.std(res_ee, axis=0)
    aj = (a / (sig * np.sqrt(kap))[None, :, None]).reshape(-1, len(cols))
    cov_ee = np.linalg.pinv(aj.T @ aj)
    colnorm = np.linalg.norm(aw, axis=0)
    cond = float(np.linalg.cond(aw / np.where(colnorm > 0, colnorm, 1.0)))
    theta, cov, fit_rms, fit_kappa = th_ee, cov_ee, np.zeros(6), np.ones(6)
    if opts.output_error:
        theta, cov, fit_rms, fit_kappa = _output_error(wins_all, th_ee, cols, active, noise)
    else:
        fit_rms[active], fit_kappa[active] = sig, kap
    results = {}
    speed = np.abs(nu)
    for j in active:
        i_m, i_l, i_q = (cols.index(k) for k in (j, 6 + j, 12 + j))
        coefs = [_coef(theta[i], cov[i, i], opts.max_relative) for i in (i_m, i_l, i_q)]
        corr = float(cov[i_l, i_q] / np.sqrt(cov[i_l, i_l] * cov[i_q, i_q])) \
            if cov[i_l, i_l] > 0 and cov[i_q, i_q] > 0 else None
        lo, hi = (float(np.percentile(speed[:, j], 5)), float(np.percentile(speed[:, j], 95)))
        if hi <= 0 or hi - lo < opts.min_speed_span * hi:
            # over a narrow speed band D_L ν and D_Q |ν|ν are nearly the same regressor:
            # the fit returns a split between them that the data do not determine
            for k in (1, 2):
                coefs[k] = Coefficient(None, None, coefs[k].stderr, "not-identifiable",
                                       f"speed range too narrow to separate D_L from D_Q "
                                       f"((high - low) / high < {opts.min_speed_span:g})")
        rho = float("nan") if corr is None else corr
        for k in (1, 2):
            if coefs[k].status != "identified":
                coefs[k] = Coefficient(None, None, coefs[k].stderr, coefs[k].status,
                                       f"{coefs[k].reason}; corr(D_L, D_Q) = {rho:.3f} over "
                                       f"|speed| {lo:.3g} to {hi:.3g}")
        results[DOFS[j]] = DofResult(DOFS[j], *coefs, (lo, hi), float(fit_rms[j]),
                                     float(fit_kappa[j]), corr)
        for term, c in zip(TERMS, coefs):
            if c.status != "identified":
                warnings.warn(f"{DOFS[j]} {term}: not identifiable from the log ({c.reason})",
                              FitWarning, stacklevel=2)
    for dof, why in idle.items():
        if why != "not asked for":
            warnings.warn(f"{dof}: not identifiable from the log ({why})", FitWarning,
                          stacklevel=2)
    dt = series[0].dt
    return Identification(results, idle, names, th_ee, theta if opts.output_error else None,
                          cov, cov_ee, cond, int(nu.shape[0]), float(nu.shape[0] * dt),
                          opts.window, {d: float(noise[j]) for j, d in enumerate(DOFS)})


def _coef(value: float, var: float, max_relative: float) -> Coefficient:
    se = float(np.sqrt(max(var, 0.0)))
    half = Z95 * se
    if not np.isfinite(half) or half > max_relative * abs(value):
        return Coefficient(None, None, se, "not-identifiable",
                           f"95 % half-width {half:.3g} exceeds {max_relative:g} x |{value:.3g}|")
    return Coefficient(float(value), (float(value - half), float(value + half)), se,
                       "identified")


def _output_error(wins_all, th_ee, cols, active, noise):
    """Refine θ by output error over the windows of every log (module docstring).

    The residuals are taken at the logged sample times of each velocity (the prediction,
    smooth at the grid rate, is interpolated to them): interpolating a 10 Hz DVL onto the
    grid instead would put its interpolation error — systematic after every thrust step —
    into the residuals and bias the damping."""
    taus, nu0s, picks = [], [], {j: ([], [], [], []) for j in active}
    dt = wins_all[0][0].dt
    w_base = 0
    for s, wins, nu_s in wins_all:
        taus.append(pad_windows(s.tau_step, wins)[0])
        nu0 = nu_s[[a for a, _ in wins]]
        idle = np.ones(6, bool)
        idle[active] = False
        nu0[:, idle] = 0.0
        nu0s.append(nu0)
        for j in active:
            ts, ys = s.samples[j]
            for w, (a, b) in enumerate(wins):
                sel = (ts >= s.t[a]) & (ts <= s.t[b - 1])
                f = (ts[sel] - s.t[a]) / dt
                i = np.minimum(np.floor(f).astype(int), b - a - 2)
                for lst, val in zip(picks[j], (np.full(i.size, w_base + w), i, f - i, ys[sel])):
                    lst.append(val)
        w_base += len(wins)
    n_l = max(t.shape[1] for t in taus)
    tau = np.concatenate([np.concatenate([t, np.repeat(t[:, -1:], n_l - t.shape[1], 1)], 1)
                          for t in taus])
    nu0 = np.concatenate(nu0s)
    pk = {j: tuple(np.concatenate(x) for x in v) for j, v in picks.items()}
    free = np.zeros(6)
    free[active] = 1.0

    def sim(thetas):
        full = np.array([_split(t, cols) for t in thetas])
        with np.errstate(over="ignore", invalid="ignore"):     # a diverging trial step
            return replay(full[:, :6], full[:, 6:12], full[:, 12:], tau, nu0, dt,
                          free=free)

    def errors(pred):
        """Per active DOF, (P, n_j) prediction − logged sample."""
        out = []
        for j in active:
            w, i, fr, y = pk[j]
            out.append(pred[:, w, i, j] * (1 - fr) + pred[:, w, i + 1, j] * fr - y)
        return out

    def res_of(pred):
        return np.concatenate([e / noise[j] for e, j in zip(errors(pred), active)], axis=1)

    def fun(t):
        # a trial step into a mass too small for the grid step diverges: a large finite
        # residual sends the trust region back instead of stopping the fit
        return np.nan_to_num(res_of(sim([t]))[0], nan=1e6, posinf=1e6, neginf=-1e6)

    def jac(t):
        h = 1e-6 * np.maximum(np.abs(t), 1e-3)
        pert = [t] + [t + h[k] * np.eye(t.size)[k] for k in range(t.size)]
        r = np.nan_to_num(res_of(sim(pert)), nan=1e6, posinf=1e6, neginf=-1e6)
        return ((r[1:] - r[0]) / h[:, None]).T

    is_mass = np.array([k < 6 for k in cols])
    # an unexcited inertia can come out of equation error ≤ 0; start it from 1 instead
    x0 = np.where(is_mass & (th_ee <= 1e-6), 1.0, np.maximum(th_ee, 1e-6))
    lower = np.where(is_mass, 1e-9, 0.0)
    sol = least_squares(fun, x0, jac=jac, bounds=(lower, np.inf), x_scale="jac",
                        method="trf", xtol=1e-10, ftol=1e-10, max_nfev=50)
    errs = [e[0] for e in errors(sim([sol.x]))]
    # least_squares' Jacobian is of (ν_sim − ν_log)/noise; rescale each DOF's rows to the
    # measured residual scale and correlation so that (JᵀJ)⁻¹ is the covariance
    rows, rms_full, kap_full, at = [], np.zeros(6), np.ones(6), 0
    for e, j in zip(errs, active):
        ts = wins_all[0][0].samples[j][0]
        lag = int(round(5.0 / float(np.median(np.diff(ts)))))
        sig, kap = float(e.std()), kappa(e, lag)
        rows.append(sol.jac[at:at + e.size] * noise[j] / (sig * np.sqrt(kap)))
        rms_full[j], kap_full[j] = sig, kap
        at += e.size
    j2 = np.concatenate(rows)
    cov = np.linalg.pinv(j2.T @ j2)
    return sol.x, cov, rms_full, kap_full
