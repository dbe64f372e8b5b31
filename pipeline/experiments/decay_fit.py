"""The numerical core of free-decay analysis: the decay equation, its least-squares fit to
θ(t), and the model-free cross-checks (zero-crossing period, logarithmic decrement).

Pendulum (seed 002 §IV, Fig. 14; the issue's form)::

    (I + m_a·l²)·θ̈ + b₁·l²·θ̇ + b₂·l³·|θ̇|θ̇ + K·sin θ = 0

Torsion spring (a rotational DOF, l = 1)::

    (I + A)·ψ̈ + b₁·ψ̇ + b₂·|ψ̇|ψ̇ + k·ψ = 0

I and K come from the rig (only ω_d² is observed, so they cannot both be fitted); the fit
is over (m_a, b₁, b₂, θ₀, θ̇₀, θ_eq): the ODE solution is fitted to θ(t) directly, so no
derivative of quantised data is ever taken.  θ_eq is the equilibrium angle (camera tilt,
torsion rest angle) and the equation acts on θ − θ_eq.  Uncertainty: covariance
s²·(JᵀJ)⁻¹ from the Jacobian at the solution, s² = SSE/(n − p), Student t with n − p
degrees of freedom; it covers the noise of the track, not errors in I, K or l.

Cross-checks (cfd_exports.md §4.3): T_d from zero crossings about θ_eq (linear
interpolation between frames, slope of crossing time against crossing index),
δ = ln(θ_n/θ_{n+1}) from a straight-line fit of ln|peak| against time, ζ = δ/√(4π² + δ²).
"""
from __future__ import annotations

import warnings
from dataclasses import dataclass
from typing import Literal

import numpy as np
from scipy import integrate, optimize, signal, special

from auvmodel.parsers.errors import AuvModelWarning, FitError, FitWarning

Damping = Literal["both", "linear", "quadratic"]
PARAMETERS = ("added_mass", "damping_linear", "damping_quadratic", "theta0", "omega0",
              "offset")
MIN_POINTS = 12                 # finite frames a decay fit needs (6 parameters, 2 per each)
PROMINENCE = 0.02               # an extreme must stand out by this share of the θ range


class DecayWarning(AuvModelWarning):
    """A free-decay result is doubtful: walls or free surface near, non-physical inertia,
    a selection rule that hides an amplitude dependence."""


@dataclass(frozen=True)
class RigTerms:
    """The known part of the decay equation.

    inertia: I about the pivot or spin axis, dry [kg·m²]; restoring: K [N·m/rad];
    length: l, pivot → model [m] (1.0 for a torsion rig); kind: pendulum | torsion
    (restoring K·sin θ or k·ψ).
    """
    inertia: float
    restoring: float
    length: float
    kind: Literal["pendulum", "torsion"]


@dataclass(frozen=True)
class CrossCheck:
    """Model-free estimates from the zero crossings and the peaks of θ(t)."""
    period: float | None                 # T_d [s]
    period_stderr: float | None
    n_crossings: int
    log_decrement: float | None          # δ per period [-]
    zeta: float | None                   # δ/√(4π² + δ²)
    peaks: np.ndarray                    # |θ − θ_eq| at the extremes [rad]
    peak_times: np.ndarray               # [s]
    offset: float                        # θ_eq estimate [rad]


@dataclass(frozen=True, eq=False)
class OdeFit:
    """The least-squares fit of the decay equation to θ(t)."""
    values: np.ndarray                   # in PARAMETERS order, SI
    stderr: np.ndarray                   # NaN for a term held at zero
    ci95: np.ndarray                     # (6, 2)
    state: tuple[str, ...]               # fitted | dropped | excluded, per parameter
    residuals: np.ndarray                # θ_obs − θ_fit [rad]
    rms: float                           # sqrt(SSE/n) [rad]
    rmse: float                          # sqrt(SSE/(n − p)) [rad]
    n_points: int
    p: int
    dof_t: int                           # n − p
    u_max: float                         # max |θ̇|·l of the fitted motion [m/s or rad/s]
    amplitude: float                     # |θ₀ − θ_eq| start amplitude [rad]
    theta_fit: np.ndarray

    def __post_init__(self):
        for name in ("values", "stderr", "ci95", "residuals", "theta_fit"):
            arr = np.array(getattr(self, name), dtype=float, copy=True)
            arr.setflags(write=False)
            object.__setattr__(self, name, arr)


def _rhs(rig: RigTerms, m_a, b1, b2):
    l = rig.length
    j = rig.inertia + m_a * l * l
    restoring = np.sin if rig.kind == "pendulum" else (lambda x: x)

    def f(y, _t):
        phi, w = y
        return (w, -(b1 * l * l * w + b2 * l ** 3 * abs(w) * w + rig.restoring
                     * restoring(phi)) / j)
    return f, j


def simulate(rig: RigTerms, t, added_mass: float, damping_linear: float,
             damping_quadratic: float, theta0: float, omega0: float = 0.0,
             offset: float = 0.0) -> tuple[np.ndarray, np.ndarray]:
    """θ(t) and θ̇(t) of the decay equation from θ(t[0]) = θ0, θ̇(t[0]) = omega0 [rad, rad/s];
    ``offset`` θ_eq [rad] is the equilibrium angle."""
    t = np.asarray(t, float)
    f, j = _rhs(rig, added_mass, damping_linear, damping_quadratic)
    if j <= 0:
        return np.full_like(t, np.nan), np.full_like(t, np.nan)
    sol = integrate.odeint(f, [theta0 - offset, omega0], t, rtol=1e-11, atol=1e-13,
                           mxstep=50000)
    return sol[:, 0] + offset, sol[:, 1]


def _crossings(t, x, h):
    """Times where x goes through zero with hysteresis h (a swing must pass ±h)."""
    out, state, last = [], 0, None
    for k in range(len(x)):
        s = 1 if x[k] > h else (-1 if x[k] < -h else 0)
        if s == 0:
            continue
        if state and s != state:                 # find the last sign change in (last, k]
            j = k
            while j > last + 1 and np.sign(x[j - 1]) == np.sign(x[k]):
                j -= 1
            a, b = x[j - 1], x[j]
            out.append(t[j - 1] + (t[j] - t[j - 1]) * a / (a - b) if a != b else t[j])
        state, last = s, k
    return np.array(out)


def cross_check(t, theta) -> CrossCheck:
    """Zero-crossing period and logarithmic decrement of a decay record θ(t) [s, rad]."""
    t, theta = np.asarray(t, float), np.asarray(theta, float)
    span = float(np.ptp(theta)) if len(theta) else 0.0
    prom = PROMINENCE * span if span > 0 else np.inf
    hi, _ = signal.find_peaks(theta, prominence=prom)
    lo, _ = signal.find_peaks(-theta, prominence=prom)
    ext = np.sort(np.concatenate([hi, lo]))
    if len(ext) and ext[0] > 0 and abs(theta[0] - theta[ext[0]]) > prom and (
            (ext[0] in lo) == (theta[0] > theta[ext[0]])):
        ext = np.concatenate([[0], ext])           # the release: the record starts at rest
    if len(ext) >= 3:
        # (e₋ + 2e + e₊)/4 cancels the decay between neighbouring extremes
        offset = float(np.mean(0.25 * (theta[ext[:-2]] + 2 * theta[ext[1:-1]]
                                       + theta[ext[2:]])))
    elif len(ext) == 2:
        offset = float(0.5 * (theta[ext[0]] + theta[ext[1]]))
    else:
        offset = float(theta[-1]) if len(theta) else 0.0
    x = theta - offset
    crossings = _crossings(t, x, 0.5 * prom) if np.isfinite(prom) else np.array([])
    period = period_se = None
    if len(crossings) >= 3:
        k = np.arange(len(crossings))
        from scipy import stats             # only here: a second of import
        res = stats.linregress(k, crossings)
        period, period_se = 2.0 * res.slope, 2.0 * res.stderr
    elif len(crossings) == 2:
        period = 2.0 * float(crossings[1] - crossings[0])
    peaks, times = np.abs(x[ext]), t[ext]
    delta = zeta = None
    if len(ext) >= 2 and period is not None and np.all(peaks > 0):
        # the slope of ln|peak| over time is −ζω_n; δ = ζω_n·T_d
        slope = np.polyfit(times, np.log(peaks), 1)[0]
        delta = float(-slope * period)
        zeta = float(delta / np.sqrt(4 * np.pi ** 2 + delta ** 2))
    return CrossCheck(period, period_se, len(crossings), delta, zeta, peaks, times, offset)


def fit_ode(t, theta, rig: RigTerms, damping: Damping = "both",
            check: CrossCheck | None = None, path: str | None = None,
            line: int | None = None) -> OdeFit:
    """Fit the decay equation to θ(t) by least squares over (m_a, b₁, b₂, θ₀, θ̇₀, θ_eq).

    ``damping`` chooses the terms; a term whose unconstrained value is negative is held at
    zero and reported as dropped (FitWarning), as in :mod:`auvmodel.pipeline.damping.fit`.
    ``path``/``line`` name the track in errors.
    """
    t = np.asarray(t, float) - float(t[0])
    theta = np.asarray(theta, float)
    if check is None:
        check = cross_check(t, theta)
    if check.period is None:
        raise FitError(f"the record does not oscillate ({check.n_crossings} zero crossing"
                       f"{'' if check.n_crossings == 1 else 's'}); a free-decay fit needs at "
                       "least two", path, line,
                       hint="check the pivot, give a larger release angle or a lighter "
                            "damping, or a longer record")
    wd = 2 * np.pi / check.period
    zeta = check.zeta if check.zeta is not None and 0 <= check.zeta < 0.9 else 0.05
    wn = wd / np.sqrt(1 - zeta ** 2)
    l = rig.length
    j0 = rig.restoring / wn ** 2
    amp = max(float(np.max(np.abs(theta - check.offset))), 1e-6)
    dt = np.diff(t[:3])
    omega_start = float((theta[1] - theta[0]) / dt[0]) if len(dt) else 0.0
    guess = np.array([(j0 - rig.inertia) / l ** 2, 2 * zeta * wn * j0 / l ** 2, 0.0,
                      theta[0], omega_start, check.offset])
    scale = np.array([j0 / l ** 2, j0 * wn / l ** 2, j0 / (l ** 3 * amp), amp, amp * wn, amp])
    active = {"both": [0, 1, 2, 3, 4, 5], "linear": [0, 1, 3, 4, 5],
              "quadratic": [0, 2, 3, 4, 5]}[damping]
    if damping == "quadratic":
        guess[2], guess[1] = guess[1] / (l * amp * wn), 0.0
    state = ["fitted" if k in active else "excluded" for k in range(6)]
    while True:
        sol = _solve(t, theta, rig, guess, scale, active)
        dropped = [k for k in (1, 2) if k in active and sol.x_phys[k] < 0]
        if not dropped:
            break
        k = min(dropped, key=lambda k: sol.x_phys[k] / scale[k])
        warnings.warn(f"{'linear' if k == 1 else 'quadratic'} damping dropped: unconstrained "
                      f"least squares gives {sol.x_phys[k]:.4g}, a negative damping",
                      FitWarning, stacklevel=3)
        active = [a for a in active if a != k]
        state[k] = "dropped"
        guess = sol.x_phys.copy()
        guess[k] = 0.0
    n, p = len(t), len(active)
    resid = sol.resid
    sse = float(resid @ resid)
    dof_t = n - p
    s2 = sse / dof_t
    jac = sol.jac / scale[active]            # d r / d x = (d r / d z) / scale
    try:
        cov = s2 * np.linalg.inv(jac.T @ jac)
    except np.linalg.LinAlgError:
        cov = np.full((p, p), np.nan)
    stderr = np.full(6, np.nan)
    stderr[active] = np.sqrt(np.clip(np.diag(cov), 0, None))
    tq = float(special.stdtrit(dof_t, 0.975))
    ci = np.column_stack([sol.x_phys - tq * stderr, sol.x_phys + tq * stderr])
    for k in range(6):
        if k not in active:
            ci[k] = np.nan
    fit_theta, fit_omega = simulate(rig, t, *sol.x_phys)
    return OdeFit(sol.x_phys, stderr, ci, tuple(state), resid, float(np.sqrt(sse / n)),
                  float(np.sqrt(s2)), n, p, dof_t, float(np.max(np.abs(fit_omega)) * l),
                  float(abs(sol.x_phys[3] - sol.x_phys[5])), fit_theta)


@dataclass
class _Solution:
    x_phys: np.ndarray
    resid: np.ndarray
    jac: np.ndarray


def _solve(t, theta, rig, guess, scale, active) -> _Solution:
    base = guess.copy()

    def phys(z):
        x = base.copy()
        x[active] = z * scale[active]
        return x

    def residual(z):
        model, _ = simulate(rig, t, *phys(z))
        r = theta - model
        return np.where(np.isfinite(r), r, 1e3)

    z0 = guess[active] / scale[active]
    res = optimize.least_squares(residual, z0, method="lm", x_scale=1.0, xtol=1e-12,
                                 ftol=1e-12, gtol=1e-12, max_nfev=4000)
    # the covariance needs an accurate Jacobian: central differences with steps well
    # above the integration tolerance (lm's own forward differences are not)
    jac = np.empty((len(t), len(z0)))
    for k in range(len(z0)):
        h = 1e-5 * max(abs(res.x[k]), 0.1)
        up, down = res.x.copy(), res.x.copy()
        up[k] += h
        down[k] -= h
        jac[:, k] = (residual(up) - residual(down)) / (2 * h)
    return _Solution(phys(res.x), residual(res.x), jac)
